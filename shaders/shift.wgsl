// shift.wgsl: stage `shift`: particle shifting (not in the paper's scheme;
// fluid.shifting): δr_i = -A h U Δt ∇C_i, ∇C_i = Σ_j (m_j/ρ_j) ∇_i W_ij, for
// plasma and cytoplasm; membrane nodes and walls get 0. Written into `ghost`,
// which holds wall ghost velocities only between `wall_velocity` and
// `viscosity` at r(t), and read by `correct`. Twin of cpu::shift::shift.
@compute @workgroup_size(64)
fn shift(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= prm.n) { return; }
    if (kind[i] != KIND_PLASMA && kind[i] != KIND_CYTOPLASM) {
        ghost[i] = vec2<f32>(0.0, 0.0);
        return;
    }
    let p = pos[i];
    let pl = pos_lo[i];
    let c = cell_coords(p);
    var g = vec2<f32>(0.0, 0.0);
    for (var b = 0u; b < 9u; b++) {
        let nc = neighbor_block(c, b);
        for (var j = nc.start; j < nc.end; j++) {
            let r = pair_r(p, pl, j, nc.shift);
            let r2 = dot(r, r);
            if (r2 < prm.support2 && r2 > 0.0) {
                let d = sqrt(r2);
                g += mass_of(kind[j]) / rho[j] * kernel_dwdr(d, prm.h) / d * r;
            }
        }
    }
    ghost[i] = -prm.shift_rate * prm.dt * g;
}
