// particles.wgsl: a particle's position in two f32 words, pair and ring
// geometry, per-kind constants, and the wall and midpoint moves.
#define_import_path rbc::particles
#import rbc::params::{KIND_CYTOPLASM, KIND_MEMBRANE, prm}
#import rbc::buffers::{pos, vel, prs, pid, pos_t, vel_t, acc, ghost, home, pos_sorted, edac_p}
#import rbc::grid::{nearest_image, min_image, wrap, candidate, candidate_count}

// x, hidden from the compiler's algebra (prm.zero is 0 at run time but not
// known to it), so that `add_ds`'s error term is not simplified away (on
// lavapipe it is without this: tests/gpu_parity.rs then fails).
fn opaque(x: vec2<f32>) -> vec2<f32> {
    return bitcast<vec2<f32>>(bitcast<vec2<u32>>(x) | vec2<u32>(prm.zero));
}

// (hi, lo) + d as a new (hi, lo): Fast2Sum, exact while |hi| >= |lo + d|.
fn add_ds(hi: vec2<f32>, lo: vec2<f32>, d: vec2<f32>) -> vec4<f32> {
    let s = lo + d;
    let t = opaque(hi + s);
    return vec4<f32>(t, s - (t - hi));
}

// r_ij = r_i - (r_j + shift) of particle i (hi p, lo pl) and slot j: the hi
// difference is exact for neighbours (Sterbenz), the lo words add the rest.
fn pair_r(p: vec2<f32>, pl: vec2<f32>, j: u32, shift: vec2<f32>) -> vec2<f32> {
    let q = pos[j];
    return ((p - shift) - q.xy) + (pl - q.zw);
}

// The pair loop of every pair stage, written once:
//     var it = neighbors_of(i, p, pl);
//     while (next_neighbor(&it)) { let q = it.q; ... }
// visits slot i's neighbour candidates (i at p, pl) in their order, each as
// a pair: the neighbour's slot j, r_ij and |r_ij|²; each stage then tests
// q.r_sq against its support.
struct Neighbor {
    j: u32,
    r: vec2<f32>,
    r_sq: f32,
}

struct Neighbors {
    i: u32,
    k: u32,
    count: u32,
    p: vec2<f32>,
    pl: vec2<f32>,
    q: Neighbor,
}

fn neighbors_of(i: u32, p: vec2<f32>, pl: vec2<f32>) -> Neighbors {
    return Neighbors(i, 0u, candidate_count(i), p, pl, Neighbor(0u, vec2<f32>(0.0, 0.0), 0.0));
}

// The next candidate into it.q; false after the last.
fn next_neighbor(it: ptr<function, Neighbors>) -> bool {
    if ((*it).k >= (*it).count) { return false; }
    let c = candidate((*it).i, (*it).k);
    let r = pair_r((*it).p, (*it).pl, c.j, c.shift);
    (*it).q = Neighbor(c.j, r, dot(r, r));
    (*it).k += 1u;
    return true;
}

// Minimum-image r_j - r_i of ring neighbours by slot, with the lo words.
fn ring_delta(j: u32, i: u32) -> vec2<f32> {
    let a = pos[j];
    let b = pos[i];
    return min_image(a.xy, b.xy) + (a.zw - b.zw);
}

// The membrane node slot i holds, else n_membrane (which the node stages
// pass over): membrane nodes have ids 0..n_membrane, rings first, and node
// m of the table has id m (checked on the host), so a dispatch over
// particles can run the node stages in the invocation of the node's slot.
fn node_at_slot(i: u32) -> u32 {
    if (i < prm.n && pid[i] < prm.n_membrane) { return pid[i]; }
    return prm.n_membrane;
}

fn mass_of(k: u32) -> f32 {
    if (k == KIND_MEMBRANE) { return prm.mass_membrane; }
    return prm.mass;
}

fn mu_of(k: u32) -> f32 {
    if (k == KIND_CYTOPLASM) { return prm.mu_cytoplasm; }
    return prm.mu_plasma;
}

// Walls move rigidly: home + (steps since the rebase) Δt v_w, see `home`;
// `steps` of them now (a half in each part of the EDAC scheme's step).
fn move_wall(i: u32, steps: f32) {
    var hm = home[i];
    hm.z = hm.z + steps;
    home[i] = hm;
    var w = wrap(hm.xy + (hm.z * prm.dt) * vel[i]);
    if (prm.sort_every > 1u) { w = nearest_image(w, pos_sorted[i].xy); }
    pos[i] = vec4<f32>(w, 0.0, 0.0);
}

// A stretch τ of the EDAC scheme's midpoint step from r(t), v(t), p(t) in
// pos_t, vel_t with the rates in acc, ghost (a^b) and edac_p.x: v = v(t) + τ a,
// p = p(t) + τ ṗ (this part), then r = r(t) + τ (v + τ a^b)
// (`midpoint_position`); walls move in `predict` and `correct`. Twin of
// cpu::integrate::midpoint.
fn midpoint_velocity(i: u32, tau: f32) {
    let s0 = vel_t[i];
    vel[i] = s0.xy + tau * acc[i];
    prs[i] = s0.z + tau * edac_p[i].x;
}

fn midpoint_position(i: u32, tau: f32) {
    let r0 = pos_t[i];
    pos[i] = add_ds(r0.xy, r0.zw, tau * (vel[i] + tau * ghost[i]));
}
