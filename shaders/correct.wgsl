// correct.wgsl: stage `correct`: v = ṽ + Δt a^p (eq. 2.17 with its Δt) and
// r = r(t) + Δt/2 (v(t) + v) (eq. 2.18), in two words as in `predict`, plus
// the particle shift `shift` left in `ghost` when the scene has one (or
// Δt²/2 times the transport's a^b there). In the EDAC scheme the midpoint
// step's whole step instead (τ = Δt, predict.wgsl). Twin of
// cpu::integrate::correct and midpoint.
// Four parts of at most 8 storage buffers each (WebGPU's default per
// stage), each reading only what its own item wrote in the part before:
// `correct_velocity`, `correct_position`, `correct_walls` (the walls'
// second half step in the EDAC scheme; in the paper's scheme `predict`
// moved them a whole step) and `guard_skin`, run as one dispatch (`correct`,
// gpu::layout::SPLIT) where the device has 12. Each part's entry point
// runs its `<part>_at` (gpu::layout::stage_source).
#define_import_path rbc::stage::correct
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{pos, vel, kind, pos_t, vel_t, acc, ghost}
#import rbc::particles::{add_ds, move_wall, midpoint_velocity, midpoint_position}


// v = ṽ + Δt a^p; in the EDAC scheme v and p of the midpoint's whole step.
fn correct_velocity_at(i: u32) {
    if (i >= prm.n || kind[i] == KIND_WALL) { return; }
    if (prm.edac != 0u) {
        midpoint_velocity(i, prm.dt);
        return;
    }
    vel[i] = vel[i] + prm.dt * acc[i];
}

// r = r(t) + Δt/2 (v(t) + v) (+ the shift); in the EDAC scheme r of the
// midpoint's whole step.
fn correct_position_at(i: u32) {
    if (i >= prm.n || kind[i] == KIND_WALL) { return; }
    if (prm.edac != 0u) {
        midpoint_position(i, prm.dt);
        return;
    }
    let v = vel[i];
    let r0 = pos_t[i];
    var d = 0.5 * prm.dt * (vel_t[i].xy + v);
    if (prm.shift_rate > 0.0) { d += ghost[i]; }
    if (prm.transport_pressure > 0.0) { d += (0.5 * prm.dt * prm.dt) * ghost[i]; }
    // Wrapped by the next sort, as in `predict`.
    pos[i] = add_ds(r0.xy, r0.zw, d);
}

// The walls' second half step in the EDAC scheme (r0 + Δt/2 (v_w + v_w) is
// where the paper's `predict` already put them).
fn correct_walls_at(i: u32) {
    if (i >= prm.n || kind[i] != KIND_WALL || prm.edac == 0u) { return; }
    move_wall(i, 0.5);
}
