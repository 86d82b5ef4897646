// continuity.wgsl: stages `continuity` and `continuity_step`: δ-SPH's
// density (Antuono et al. 2010; Marrone et al. 2011; not in the paper's
// scheme), evolved by the continuity equation in place of the summation,
// ρ_i = ρ_i(t) + Δt [Σ_j m_j v_ij·∇_i W_ij
//                    + 2 δ h c Σ_j (ρ_j(t) - ρ_i(t)) F_ij m_j/ρ_j(t)],
// F_ij = -(dW/dr)/|r_ij|, the diffusion (Molteni & Colagrossi 2009) between
// particles of one kind only, never walls. ρ(t) is vel_t.w, which
// `predict_save` keeps. `continuity`: at r̃ with ṽ, for the pressure;
// `continuity_step`: after `correct`, at r(t + Δt) with each particle's mean
// velocity over the step, (v(t) + v)/2 plus the shift's δr/Δt (left in
// `ghost`), for ρ(t + Δt). Walls keep the density `wall_pressure` gave them.
// Twin of cpu::continuity::continuity.
#define_import_path rbc::stage::continuity
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{pos, vel, rho, kind, vel_t, ghost}
#import rbc::kernel::{kernel_dwdr}
#import rbc::particles::{neighbors_of, next_neighbor, mass_of}

@compute @workgroup_size(64)
fn continuity(@builtin(global_invocation_id) gid: vec3<u32>) {
    continuity_at(gid.x);
}

// ρ̃ at r̃ with ṽ.
fn continuity_at(i: u32) {
    evolve(i, false);
}

// ρ(t + Δt) at r(t + Δt) with the mean velocities.
fn continuity_step_at(i: u32) {
    evolve(i, true);
}

// Particle j's velocity in the rate: ṽ, or its mean over the step.
fn velocity_of(j: u32, mean: bool) -> vec2<f32> {
    if (!mean) { return vel[j]; }
    var v = 0.5 * (vel_t[j].xy + vel[j]);
    if (prm.shift_rate > 0.0) { v += ghost[j] / prm.dt; }
    return v;
}

fn evolve(i: u32, mean: bool) {
    if (i >= prm.n || kind[i] == KIND_WALL) { return; }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    let k_i = kind[i];
    let rho_i = vel_t[i].w;
    let v_i = velocity_of(i, mean);
    let diffusion = 2.0 * prm.density_diffusion * prm.h * prm.c;
    var rate = 0.0;
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq && q.r_sq > 0.0) {
            let d = sqrt(q.r_sq);
            let f = -kernel_dwdr(d, prm.h) / d;
            let k_j = kind[q.j];
            let m_j = mass_of(k_j);
            // v_ij · ∇_i W_ij, ∇_i W_ij = -F r_ij.
            rate += m_j * (-f * dot(v_i - velocity_of(q.j, mean), q.r));
            if (k_j == k_i) {
                let rho_j = vel_t[q.j].w;
                rate += diffusion * (rho_j - rho_i) * f * m_j / rho_j;
            }
        }
    }
    rho[i] = rho_i + prm.dt * rate;
}
