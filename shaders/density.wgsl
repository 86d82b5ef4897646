// density.wgsl: stage `density`: ρ_i = Σ_j m_j W_ij over every neighbour
// (eq. 2.16); walls keep the density `wall_pressure` gave them. Twin of
// cpu::density::density.
#define_import_path rbc::stage::density
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{pos, rho, kind}
#import rbc::kernel::{kernel_w}
#import rbc::particles::{neighbors_of, next_neighbor, mass_of}

@compute @workgroup_size(64)
fn density(@builtin(global_invocation_id) gid: vec3<u32>) {
    density_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn density_at(i: u32) {
    if (i >= prm.n || kind[i] == KIND_WALL) { return; }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    var sum = 0.0;
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq) {
            sum += mass_of(kind[q.j]) * kernel_w(sqrt(q.r_sq), prm.h);
        }
    }
    rho[i] = sum;
}
