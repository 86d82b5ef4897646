// gather.wgsl: stage `sort`, last step: the particle arrays into sorted
// order (order[s] is the old index of sorted slot s), and the id → slot
// table that membrane kernels use to find ring neighbours (one dispatch for
// both); twin of cpu::grid::gather and of the table CpuBackend's sort keeps.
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
    pos0_s[s] = pos0[o];
    vel0_s[s] = vel0[o];
    home_s[s] = home[o];
    pos_lo_s[s] = pos_lo[o];
    slots[pid[o]] = s;
    if (prm.sort_every > 1u) { pos_sorted[s] = pos[o]; }
}
