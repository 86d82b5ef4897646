// shift.wgsl: stage `shift`: particle shifting (not in the paper's scheme;
// fluid.shifting): δr_i = -A h U Δt ∇C_i, ∇C_i = Σ_j (m_j/ρ_j) ∇_i W_ij, for
// plasma and cytoplasm; membrane nodes and walls get 0, and with
// fluid.shift_near_membrane = false so does fluid with a membrane node within
// 2h. Written into `ghost`,
// which holds wall ghost velocities only between `wall_velocity` and
// `viscosity` at r(t), and read by `correct`. With fluid.shift_velocity the
// velocity is carried to the new place, δv_i = G_i M_i⁻¹ δr_i over the fluid
// and membrane neighbours (G = Σ V_j (v_j - v_i) ⊗ ∇W, M = Σ V_j (r_j - r_i)
// ⊗ ∇W), added to a_i as δv_i/Δt. Twin of cpu::shift::shift.
#define_import_path rbc::stage::shift
#import rbc::params::{KIND_PLASMA, KIND_CYTOPLASM, KIND_MEMBRANE, KIND_WALL, prm}
#import rbc::buffers::{pos, vel, rho, kind, acc, ghost}
#import rbc::kernel::{kernel_dwdr}
#import rbc::particles::{neighbors_of, next_neighbor, mass_of}

@compute @workgroup_size(64)
fn shift(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= prm.n) { return; }
    if (kind[i] != KIND_PLASMA && kind[i] != KIND_CYTOPLASM) {
        ghost[i] = vec2<f32>(0.0, 0.0);
        return;
    }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    let vi = vel[i];
    var g = vec2<f32>(0.0, 0.0);
    var gv = vec4<f32>(0.0); // G_xx, G_xy, G_yx, G_yy
    var m = vec3<f32>(0.0);  // M_xx, M_xy, M_yy
    var membrane = false;
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq && q.r_sq > 0.0) {
            let d = sqrt(q.r_sq);
            membrane = membrane || kind[q.j] == KIND_MEMBRANE;
            let w = mass_of(kind[q.j]) / rho[q.j] * kernel_dwdr(d, prm.h) / d * q.r;
            g += w;
            if (prm.shift_velocity != 0u && kind[q.j] != KIND_WALL) {
                let dv = vel[q.j] - vi;
                gv += vec4<f32>(dv.x * w.x, dv.x * w.y, dv.y * w.x, dv.y * w.y);
                m -= vec3<f32>(q.r.x * w.x, q.r.x * w.y, q.r.y * w.y);
            }
        }
    }
    if (membrane && prm.shift_near_membrane == 0u) {
        ghost[i] = vec2<f32>(0.0, 0.0);
        return;
    }
    let dr = -prm.shift_rate * prm.dt * g;
    ghost[i] = dr;
    if (prm.shift_velocity != 0u) {
        acc[i] += velocity_correction(gv, m, dr) / prm.dt;
    }
}

// δv = G M⁻¹ δr; zero where M is singular. Twin of cpu::shift::velocity_correction.
fn velocity_correction(gv: vec4<f32>, m: vec3<f32>, dr: vec2<f32>) -> vec2<f32> {
    let det = m.x * m.z - m.y * m.y;
    if (!(det > 1e-6 * (m.x * m.x + m.z * m.z))) { return vec2<f32>(0.0, 0.0); }
    let inv = vec3<f32>(m.z, -m.y, m.x) / det;
    let jxx = gv.x * inv.x + gv.y * inv.y;
    let jxy = gv.x * inv.y + gv.y * inv.z;
    let jyx = gv.z * inv.x + gv.w * inv.y;
    let jyy = gv.z * inv.y + gv.w * inv.z;
    return vec2<f32>(jxx * dr.x + jxy * dr.y, jyx * dr.x + jyy * dr.y);
}
