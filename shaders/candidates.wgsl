// candidates.wgsl: the second half of stage `cell_ranges`, after the
// gather: each slot's neighbour candidates, the particles within the
// grid's reach of it at the sort (the cells' side when sorting less than
// every evaluation, which holds every pair within 2h while the skin does;
// else 2h), walking the 3 × 3 cells round its cell in the order the pair
// stages summed in before, wall pairs of walls left out (no stage reads
// them). The pair stages then loop over these instead of the cells: the
// same pairs in the same order, a third as many tested. Twin of
// cpu::grid::Neighbors::rebuild_at_cells (which also puts the later
// neighbours first, for its sweep of each pair once).
#define_import_path rbc::stage::candidates
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{pos, kind, cand_max}
#import rbc::grid::{sorted_cell, neighbor_runs, neighbor_run, shift_code, set_candidate_word}
#import rbc::particles::{pair_r}

var<workgroup> most: atomic<u32>;

@compute @workgroup_size(64)
fn candidates(
    @builtin(global_invocation_id) gid: vec3<u32>,
    @builtin(local_invocation_index) li: u32,
) {
    atomicMax(&most, candidates_at(gid.x));
    workgroupBarrier();
    if (li == 0u) {
        atomicMax(&cand_max[0], atomicLoad(&most));
    }
}

// Slot i's candidates (as many as the list holds); returns their count.
fn candidates_at(i: u32) -> u32 {
    if (i >= prm.n) { return 0u; }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    let c = sorted_cell(i);
    let wall_i = kind[i] == KIND_WALL;
    var count = 0u;
    let runs = neighbor_runs(c);
    for (var b = 0u; b < runs; b++) {
        let nc = neighbor_run(c, b, runs);
        let code = shift_code(nc.shift) << 28u;
        for (var j = nc.start; j < nc.end; j++) {
            let r = pair_r(p, pl, j, nc.shift);
            if (dot(r, r) < prm.cand_reach_sq && !(wall_i && kind[j] == KIND_WALL)) {
                if (count < prm.cand_depth) {
                    set_candidate_word(i, count + 1u, j | code);
                }
                count++;
            }
        }
    }
    set_candidate_word(i, 0u, count);
    return count;
}
