// wall_velocity.wgsl: stage `wall_velocity`: ghost velocity of wall particles
// 2 v_w - Σ v_f W / Σ W (Adami et al. 2012, no slip); other particles copy
// their own. Twin of cpu::wall::wall_velocity.
#define_import_path rbc::stage::wall_velocity
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{pos, vel, kind, ghost}
#import rbc::kernel::{kernel_w}
#import rbc::grid::{candidate_count, candidate}
#import rbc::particles::{pair_r}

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
    let nk = candidate_count(i);
    for (var k = 0u; k < nk; k++) {
        let nc = candidate(i, k);
        let j = nc.j;
        let r = pair_r(p, pl, j, nc.shift);
        let r2 = dot(r, r);
        if (r2 < prm.support_sq && kind[j] != KIND_WALL) {
            let w = kernel_w(sqrt(r2), prm.h);
            sw += w;
            sv += vel[j] * w;
        }
    }
    if (sw > 0.0) {
        ghost[i] = 2.0 * vel[i] - sv / sw;
    } else {
        ghost[i] = vel[i];
    }
}
