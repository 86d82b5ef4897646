// cell_ranges.wgsl: stage `cell_ranges`: where each cell's run of sorted keys
// starts and ends (the buffers are cleared to 0 first, so empty cells are
// 0..0); twin of cpu::grid::cell_ranges.
@compute @workgroup_size(64)
fn cell_ranges(@builtin(global_invocation_id) gid: vec3<u32>) {
    cell_ranges_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn cell_ranges_at(s: u32) {
    if (s >= prm.n) { return; }
    let k = keys[s];
    if (s == 0u || keys[s - 1u] != k) { cells[k].x = s; }
    if (s + 1u == prm.n || keys[s + 1u] != k) { cells[k].y = s + 1u; }
}
