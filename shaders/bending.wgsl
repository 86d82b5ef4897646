// bending.wgsl: stage `bending`: element bending groups (§2.5). With
// M_j = E_B (κ_j - κ0_j) (eq. 2.6) and n_k the left normal of segment
// k → k+1, node i gathers
// F_i = (M_{i+1} - M_i) n_i / l_i + (M_{i-1} - M_i) n_{i-1} / l_{i-1}.
// Twin of cpu::bending::bending.
#define_import_path rbc::stage::bending
#import rbc::params::{prm}
#import rbc::buffers::{acc, slots, mem}
#import rbc::particles::{ring_delta}


// Signed three-point curvature (κ > 0 concave); twin of physics::three_point_curvature.
fn three_point_curvature(p0: vec2<f32>, p1: vec2<f32>, p2: vec2<f32>) -> f32 {
    let a = p1 - p0;
    let b = p2 - p1;
    let c = p2 - p0;
    let cr = a.x * b.y - a.y * b.x;
    return -2.0 * cr / (length(a) * length(b) * length(c));
}

@compute @workgroup_size(64)
fn bending(@builtin(global_invocation_id) gid: vec3<u32>) {
    bending_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn bending_at(m: u32) {
    if (m >= prm.n_membrane) { return; }
    let node = mem[m];
    if (node.eb == 0.0) { return; }
    let i = slots[node.id];
    // Positions i-2..i+2 unwrapped around node i.
    // (Relative to node i, so the lo words enter through `ring_delta`.)
    let c0 = vec2<f32>(0.0, 0.0);
    let pm2 = ring_delta(slots[node.prev_second], i);
    let pm1 = ring_delta(slots[node.prev], i);
    let pp1 = ring_delta(slots[node.next], i);
    let pp2 = ring_delta(slots[node.next_second], i);
    let mm = node.eb * (three_point_curvature(pm2, pm1, c0) - node.rest_kappa_prev);
    let m0 = node.eb * (three_point_curvature(pm1, c0, pp1) - node.rest_kappa);
    let mp = node.eb * (three_point_curvature(c0, pp1, pp2) - node.rest_kappa_next);
    let di = pp1 - c0;
    let dim = c0 - pm1;
    let ni = vec2<f32>(-di.y, di.x) / dot(di, di);
    let nim = vec2<f32>(-dim.y, dim.x) / dot(dim, dim);
    acc[i] += ((mp - m0) * ni + (mm - m0) * nim) / prm.mass_membrane;
}
