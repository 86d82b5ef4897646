// sort_keys.wgsl: stage `sort`, step 1: the grid-cell key of every particle
// and the identity order; twin of cpu::grid::sort (keys).
@compute @workgroup_size(64)
fn sort_keys(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= prm.n) { return; }
    let c = cell_coords(pos[i]);
    keys[i] = u32(c.y) * prm.cells_x + u32(c.x);
    order[i] = i;
}
