// guard_skin.wgsl: the last part of `predict` and of `correct` between
// sorts (prm.sort_every > 1): the displacements d since the last sort, kept
// as the test of src/skin.rs needs them in `skin_guard`: word 0 the largest
// |d|², then per row of cells at the sort the range of w = d/τ (τ: steps
// since the sort, from the count of checks each slot keeps in
// pos_sorted.z) in x and in y (minima as atomicMax of !ordered, maxima as
// atomicMax of ordered, all from 0). The host reads it after each `advance`: pairs that may have left
// the sort's cells have the call done again sorting before every
// evaluation. Each workgroup gathers the rows of its first slot and the
// three after it (its slots are in the sort's cell order, so they lie in
// one row or two) and raises them once; a particle beyond those raises its
// row itself. Twin of cpu::CpuBackend::check_skin.
#define_import_path rbc::stage::guard_skin
#import rbc::params::{prm}
#import rbc::buffers::{pos, pos_sorted, skin_guard}
#import rbc::grid::{cell_coords}

const GUARD_WG: u32 = 64u;
const GUARD_ROWS: u32 = 4u;

var<workgroup> guard_max: atomic<u32>;
var<workgroup> guard_rows: array<atomic<u32>, 16>;   // GUARD_ROWS × 4 words

@compute @workgroup_size(64)
fn guard_skin(@builtin(global_invocation_id) gid: vec3<u32>) {
    guard_skin_at(gid.x);
}

// An f32 as a u32 in the same order (twin of skin::ordered).
fn ordered(x: f32) -> u32 {
    let b = bitcast<u32>(x);
    return select(b | 0x80000000u, ~b, (b >> 31u) == 1u);
}

fn row_at(i: u32) -> u32 {
    return u32(cell_coords(pos_sorted[i].xy).y);
}

// Twin of skin::steps_since_sort.
fn steps_since_sort(checks: f32) -> f32 {
    if (prm.edac != 0u) { return 0.5 * checks; }
    return ceil(0.5 * checks);
}

// Every invocation of the workgroup calls it (no early return: the
// barrier must be reached by all); workgroup memory starts at zero.
fn guard_skin_at(i: u32) {
    let on = prm.sort_every > 1u && i < prm.n;
    let first = i - i % GUARD_WG;
    var r0 = 0u;
    if (prm.sort_every > 1u && first < prm.n) {
        r0 = row_at(first);
    }
    if (on) {
        let at_sort = pos_sorted[i];
        let checks = at_sort.z + 1.0;
        pos_sorted[i] = vec4<f32>(at_sort.xy, checks, 0.0);
        let d = pos[i].xy - at_sort.xy;
        atomicMax(&guard_max, bitcast<u32>(dot(d, d)));
        let v = d / steps_since_sort(checks);
        var w = array<u32, 4>(~ordered(v.x), ordered(v.x), ~ordered(v.y), ordered(v.y));
        let row = row_at(i);
        if (row >= r0 && row < r0 + GUARD_ROWS) {
            for (var q = 0u; q < 4u; q++) {
                atomicMax(&guard_rows[4u * (row - r0) + q], w[q]);
            }
        } else {
            for (var q = 0u; q < 4u; q++) {
                atomicMax(&skin_guard[1u + 4u * row + q], w[q]);
            }
        }
    }
    workgroupBarrier();
    let t = i % GUARD_WG;
    if (t == 0u) {
        atomicMax(&skin_guard[0], atomicLoad(&guard_max));
    }
    if (t < 4u * GUARD_ROWS) {
        let w = atomicLoad(&guard_rows[t]);
        let row = r0 + t / 4u;
        if (w != 0u && row < prm.cells_y) {
            atomicMax(&skin_guard[1u + 4u * row + t % 4u], w);
        }
    }
}
