// transport.wgsl: stage `transport`: the transport velocity's background
// acceleration (Adami, Hu & Adams 2013; not in the paper's scheme),
// a^b_i = -(p_b/m_i) Σ_j (V_i² + V_j²) ∇_i W(r_ij, h_b), over every
// neighbour, for plasma and cytoplasm; membrane nodes and walls get 0.
// V = m/ρ (Adami's, the transport-velocity scheme's) or the rest volume
// m/ρ0 where prm.transport_rest_volume is 1 (fluid.transport_volume; EDAC's
// default), which pushes down smooth gradients of the number density too.
// h_b = prm.transport_h (fluid.transport_kernel × h: 0.75 h in EDAC, a
// narrower kernel after Zhang, Hu & Adams 2017; h in the transport-velocity
// scheme).
// Written into `ghost`, which holds wall ghost velocities only between
// `wall_velocity` and `viscosity`, and read by `pressure` (v̂ - v = Δt/2 a^b)
// and `correct` (or, in the EDAC scheme, `predict` and `correct`). Twin of
// cpu::transport::transport.
#define_import_path rbc::stage::transport
#import rbc::params::{KIND_PLASMA, KIND_CYTOPLASM, prm}
#import rbc::buffers::{pos, rho, kind, ghost}
#import rbc::kernel::{kernel_dwdr}
#import rbc::particles::{neighbors_of, next_neighbor, mass_of}

@compute @workgroup_size(64)
fn transport(@builtin(global_invocation_id) gid: vec3<u32>) {
    transport_at(gid.x);
}

// The volume that weighs particle `i` in the push: m/ρ0 or m/ρ.
fn push_volume(i: u32) -> f32 {
    let rest = prm.transport_rest_volume == 1u;
    return mass_of(kind[i]) / select(rho[i], prm.rho_ref, rest);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn transport_at(i: u32) {
    if (i >= prm.n) { return; }
    if (kind[i] != KIND_PLASMA && kind[i] != KIND_CYTOPLASM) {
        ghost[i] = vec2<f32>(0.0, 0.0);
        return;
    }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    let vi = push_volume(i);
    let vi2 = vi * vi;
    var s = vec2<f32>(0.0, 0.0);
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq && q.r_sq > 0.0) {
            let d = sqrt(q.r_sq);
            let vj = push_volume(q.j);
            s += (vi2 + vj * vj) * kernel_dwdr(d, prm.transport_h) / d * q.r;
        }
    }
    ghost[i] = -(prm.transport_pressure / mass_of(kind[i])) * s;
}
