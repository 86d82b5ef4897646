// sort_keys.wgsl: stage `sort`, step 1: every position wrapped into the
// periodic box, its grid-cell key, and the identity order; twin of
// cpu::grid::wrap_all and cpu::grid::sort (keys). It also counts the first
// radix pass's digit of each key into its block (integer atomics, exact in
// any order, so the sort stays deterministic), the histogram the sort would
// otherwise dispatch. In a step it runs fused into `predict` and `correct`,
// the dispatches that move the particles (`gpu::layout::FUSED`), so the
// sorts after them start at the radix passes.
#define_import_path rbc::stage::sort_keys
#import rbc::params::{SORT_BLOCK, prm}
#import rbc::buffers::{pos, keys, order, first_counts}
#import rbc::grid::{cell_coords, wrap}

@compute @workgroup_size(64)
fn sort_keys(@builtin(global_invocation_id) gid: vec3<u32>) {
    sort_keys_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn sort_keys_at(i: u32) {
    if (i >= prm.n) { return; }
    // The stages since the last sort left the positions unwrapped. Wrapping
    // shifts hi alone by a period: one rounding (≤ 5e-7 a) per crossing of
    // the seam, not one per step.
    let r = pos[i];
    let p = wrap(r.xy);
    pos[i] = vec4<f32>(p, r.zw);
    let c = cell_coords(p);
    let key = u32(c.y) * prm.cells_x + u32(c.x);
    keys[i] = key;
    order[i] = i;
    let blocks = (prm.n + SORT_BLOCK - 1u) / SORT_BLOCK;
    atomicAdd(&first_counts[(key & 15u) * blocks + i / SORT_BLOCK], 1u);
}
