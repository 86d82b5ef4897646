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
    // Walls move rigidly: home + (steps since the rebase) Δt v_w, see `home`.
    var hm = home[i];
    hm.z = hm.z + 1.0;
    home[i] = hm;
    pos[i] = wrap(hm.xy + (hm.z * prm.dt) * v);
}
