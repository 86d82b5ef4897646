// slots.wgsl: stage `sort`, after the gather: the id → slot table that
// membrane kernels use to find ring neighbours (runs on the sorted ids).
@compute @workgroup_size(64)
fn slots_table(@builtin(global_invocation_id) gid: vec3<u32>) {
    let s = gid.x;
    if (s >= prm.n) { return; }
    slots[pid[s]] = s;
}
