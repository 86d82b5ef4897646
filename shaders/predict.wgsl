// predict.wgsl: stage `predict` (§2.4 step 1): keep r(t), v(t); then
// ṽ = v + Δt a and r̃ = r + Δt ṽ (walls move rigidly, r̃ = r + Δt v_w). Twin of
// cpu::integrate::predict.
@compute @workgroup_size(64)
fn predict(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= prm.n) { return; }
    pos0[i] = pos[i];
    vel0[i] = vel[i];
    var v = vel[i];
    if (kind[i] != KIND_WALL) {
        v = v + prm.dt * acc[i];
        vel[i] = v;
        pos[i] = wrap(pos[i] + prm.dt * v);
        return;
    }
    // Walls move rigidly; compensated sum (see `comp` in common.wgsl). The
    // wrap subtracts the period exactly (Sterbenz), so the compensation holds.
    let y = prm.dt * v - comp[i];
    let t = pos[i] + y;
    comp[i] = (t - pos[i]) - y;
    pos[i] = wrap(t);
}
