// predict.wgsl: stage `predict` (§2.4 step 1): keep r(t), v(t); then
// ṽ = v + Δt a and r̃ = r + Δt ṽ (walls move rigidly, r̃ = r + Δt v_w). Twin of
// cpu::integrate::predict. r is kept in two words, pos.xy + pos.zw (shaders/lib/buffers.wgsl).
// Between sorts (prm.sort_every > 1) its last part raises the skin guard
// (guard_skin.wgsl). In the EDAC
// scheme (prm.edac) it is the midpoint step's first half instead, with
// τ = Δt/2 from r(t), v(t), p(t) (cpu::integrate::midpoint).
// Four parts of at most 8 storage buffers each (WebGPU's default per
// stage), each reading only what its own item wrote in the part before:
// `predict_save`, `predict_velocity`, `predict_position`, `guard_skin`, run as one
// dispatch (`predict`, gpu::layout::SPLIT) where the device has 12. Each
// part's entry point runs its `<part>_at` (gpu::layout::stage_source).
#define_import_path rbc::stage::predict
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{pos, vel, rho, prs, kind, pos_t, vel_t, acc}
#import rbc::particles::{add_ds, move_wall, midpoint_velocity, midpoint_position}


// r(t), v(t), p(t) and ρ(t), from which the corrector (or the midpoint
// step, or δ-SPH's density) starts.
fn predict_save_at(i: u32) {
    if (i >= prm.n) { return; }
    pos_t[i] = pos[i];
    vel_t[i] = vec4<f32>(vel[i], prs[i], rho[i]);
}

// ṽ = v + Δt a; in the EDAC scheme v and p of the midpoint's half step.
fn predict_velocity_at(i: u32) {
    if (i >= prm.n || kind[i] == KIND_WALL) { return; }
    if (prm.edac != 0u) {
        midpoint_velocity(i, 0.5 * prm.dt);
        return;
    }
    vel[i] = vel[i] + prm.dt * acc[i];
}

// r̃ = r + Δt ṽ (walls: their rigid step); in the EDAC scheme r of the
// midpoint's half step.
fn predict_position_at(i: u32) {
    if (i >= prm.n) { return; }
    if (kind[i] == KIND_WALL) {
        // In the EDAC scheme half a step here, half more in `correct`.
        move_wall(i, select(1.0, 0.5, prm.edac != 0u));
        return;
    }
    if (prm.edac != 0u) {
        midpoint_position(i, 0.5 * prm.dt);
        return;
    }
    let r = pos[i];
    // Not wrapped here but by the next sort (`sort_keys`): between sorts
    // a particle stays next to the cell it was sorted into.
    pos[i] = add_ds(r.xy, r.zw, prm.dt * vel[i]);
}
