// wall_velocity.wgsl: stage `wall_velocity`: ghost velocity of wall particles
// 2 v_w - Σ v_f W / Σ W (Adami et al. 2012, no slip); other particles copy
// their own. Twin of cpu::wall::wall_velocity.
#define_import_path rbc::stage::wall_velocity
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{pos, vel, kind, ghost}
#import rbc::kernel::{kernel_w}
#import rbc::particles::{neighbors_of, next_neighbor}

@compute @workgroup_size(64)
fn wall_velocity(@builtin(global_invocation_id) gid: vec3<u32>) {
    wall_velocity_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn wall_velocity_at(i: u32) {
    if (i >= prm.n) { return; }
    if (kind[i] != KIND_WALL) {
        ghost[i] = vel[i];
        return;
    }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    var sw = 0.0;
    var sv = vec2<f32>(0.0, 0.0);
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq && kind[q.j] != KIND_WALL) {
            let w = kernel_w(sqrt(q.r_sq), prm.h);
            sw += w;
            sv += vel[q.j] * w;
        }
    }
    if (sw > 0.0) {
        ghost[i] = 2.0 * vel[i] - sv / sw;
    } else {
        ghost[i] = vel[i];
    }
}
