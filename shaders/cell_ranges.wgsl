// cell_ranges.wgsl: stage `cell_ranges`: where each cell's run of sorted keys
// starts and ends; an empty cell's run is empty, at the slot where the next
// cell's starts (each run's first slot writes the empty cells before it,
// the last slot those after it, so the buffer needs no clearing), so that
// the cells of a row together are one run (`neighbor_run`). Twin of
// cpu::grid::cell_ranges.
#define_import_path rbc::stage::cell_ranges
#import rbc::params::{prm}
#import rbc::buffers::{keys, cells}

@compute @workgroup_size(64)
fn cell_ranges(@builtin(global_invocation_id) gid: vec3<u32>) {
    cell_ranges_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn cell_ranges_at(s: u32) {
    if (s >= prm.n) { return; }
    let k = keys[s];
    if (s == 0u || keys[s - 1u] != k) {
        var empty = 0u;
        if (s > 0u) { empty = keys[s - 1u] + 1u; }
        for (var e = empty; e < k; e++) { cells[e] = vec2<u32>(s, s); }
        cells[k].x = s;
    }
    if (s + 1u == prm.n || keys[s + 1u] != k) {
        cells[k].y = s + 1u;
        if (s + 1u == prm.n) {
            for (var e = k + 1u; e < prm.cells_x * prm.cells_y; e++) { cells[e] = vec2<u32>(prm.n, prm.n); }
        }
    }
}
