// gather.wgsl: stage `sort`, last step, first part: the arrays every stage
// reads into sorted order (order[s] is the old index of sorted slot s), and
// the id → slot table that membrane kernels use to find ring neighbours;
// `gather_rest.wgsl` moves the others. Two dispatches so that each binds at
// most 16 storage buffers (GL's limit per stage); together the twin of
// cpu::grid::gather and of the table CpuBackend's sort keeps.
@compute @workgroup_size(64)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>) {
    gather_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn gather_at(s: u32) {
    if (s >= prm.n) { return; }
    let o = order[s];
    pos_s[s] = pos[o];
    vel_s[s] = vel[o];
    rho_s[s] = rho[o];
    prs_s[s] = prs[o];
    kind_s[s] = kind[o];
    pid_s[s] = pid[o];
    slots[pid[o]] = s;
    if (prm.sort_every > 1u) { pos_sorted[s] = pos[o].xy; }
}
