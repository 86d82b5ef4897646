// viscosity.wgsl: stage `viscosity`: Morris et al. (1997) viscous
// acceleration (eq. 2.15), or the central form (fluid.viscosity_form), with
// walls at their ghost velocity. Writes acc,
// which body_force, skalak and bending then add to. Twin of
// cpu::viscosity::viscosity.
#define_import_path rbc::stage::viscosity
#import rbc::params::{KIND_WALL, ETA_SQ_OVER_H_SQ, prm}
#import rbc::buffers::{pos, rho, kind, acc, ghost}
#import rbc::kernel::{kernel_dwdr}
#import rbc::particles::{neighbors_of, next_neighbor, mass_of, mu_of}

@compute @workgroup_size(64)
fn viscosity(@builtin(global_invocation_id) gid: vec3<u32>) {
    viscosity_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn viscosity_at(i: u32) {
    if (i >= prm.n) { return; }
    if (kind[i] == KIND_WALL) {
        acc[i] = vec2<f32>(0.0, 0.0);
        return;
    }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    let mu_i = mu_of(kind[i]);
    let vi = ghost[i];
    let eta2 = ETA_SQ_OVER_H_SQ * prm.h * prm.h;
    var s = vec2<f32>(0.0, 0.0);
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq && q.r_sq > 0.0) {
            let rr = sqrt(q.r_sq);
            let vij = vi - ghost[q.j];
            let base = mass_of(kind[q.j]) * (mu_i + mu_of(kind[q.j])) / (rho[i] * rho[q.j] * (q.r_sq + eta2));
            if (prm.viscosity_central != 0u) {
                // Central form: along r_ij, no torque (fluid.viscosity_form).
                s += 4.0 * base * dot(vij, q.r) * kernel_dwdr(rr, prm.h) / rr * q.r;
            } else {
                s += base * rr * kernel_dwdr(rr, prm.h) * vij;
            }
        }
    }
    acc[i] = s;
}
