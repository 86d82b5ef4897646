// predict.wgsl: stage `predict` (§2.4 step 1): keep r(t), v(t); then
// ṽ = v + Δt a and r̃ = r + Δt ṽ (walls move rigidly, r̃ = r + Δt v_w). Twin of
// cpu::integrate::predict. r is kept in two words, pos.xy + pos.zw (common.wgsl).
// Between sorts (prm.sort_every > 1) it raises the skin guard. In the EDAC
// scheme (prm.edac) it is the midpoint step's first half instead, `midpoint`
// with τ = Δt/2 from r(t), v(t), p(t) (cpu::integrate::midpoint).
@compute @workgroup_size(64)
fn predict(@builtin(global_invocation_id) gid: vec3<u32>) {
    predict_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn predict_at(i: u32) {
    if (i >= prm.n) { return; }
    pos0[i] = pos[i];
    vel0[i] = vec4<f32>(vel[i], prs[i], 0.0);
    if (prm.edac != 0u) {
        midpoint(i, 0.5 * prm.dt);
        return;
    }
    var v = vel[i];
    if (kind[i] != KIND_WALL) {
        v = v + prm.dt * acc[i];
        vel[i] = v;
        let r = pos[i];
        let q = add_ds(r.xy, r.zw, prm.dt * v);
        // Not wrapped here but by the next sort (`sort_keys`): between sorts
        // a particle stays next to the cell it was sorted into.
        pos[i] = q;
        if (prm.sort_every > 1u) { guard_skin(i); }
        return;
    }
    move_wall(i, 1.0);
}
