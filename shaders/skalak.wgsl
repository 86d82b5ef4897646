// skalak.wgsl: stage `skalak`: Skalak tension T(λ) (eq. 2.4) of the two
// segments at each membrane node, gathered per node; twin of
// cpu::skalak::skalak and physics::skalak_tension.
#define_import_path rbc::stage::skalak
#import rbc::params::{prm}
#import rbc::buffers::{acc, slots, mem}
#import rbc::particles::{ring_delta}

fn skalak_tension(lambda: f32, es: f32) -> f32 {
    let c = prm.c_skalak;
    let l2 = lambda * lambda;
    let l4 = l2 * l2;
    let a = 1.0 + c * l4;
    let b = 1.0 + c * l2;
    return 0.5 * es * lambda * (l2 - 1.0) * sqrt(a / b) * (1.0 + c * b / (a * a));
}

@compute @workgroup_size(64)
fn skalak(@builtin(global_invocation_id) gid: vec3<u32>) {
    skalak_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn skalak_at(m: u32) {
    if (m >= prm.n_membrane) { return; }
    let node = mem[m];
    let i = slots[node.id];
    var f = vec2<f32>(0.0, 0.0);
    let dn = ring_delta(slots[node.next], i);
    let ln = length(dn);
    f += skalak_tension(ln / node.rest_len, node.es) * dn / ln;
    let dp = ring_delta(slots[node.prev], i);
    let lp = length(dp);
    f += skalak_tension(lp / node.rest_len_prev, node.es) * dp / lp;
    acc[i] += f / prm.mass_membrane;
}
