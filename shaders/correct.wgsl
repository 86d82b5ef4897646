// correct.wgsl: stage `correct`: v = ṽ + Δt a^p (eq. 2.17 with its Δt) and
// r = r(t) + Δt/2 (v(t) + v) (eq. 2.18), in two words as in `predict`, plus
// the particle shift `shift` left in `ghost` when the scene has one (or
// Δt²/2 times the transport's a^b there). In the EDAC scheme the midpoint
// step's whole step instead (`midpoint`, τ = Δt, predict.wgsl). Twin of
// cpu::integrate::correct and midpoint.
@compute @workgroup_size(64)
fn correct(@builtin(global_invocation_id) gid: vec3<u32>) {
    correct_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn correct_at(i: u32) {
    if (i >= prm.n) { return; }
    if (prm.edac != 0u) {
        midpoint(i, prm.dt);
        return;
    }
    if (kind[i] == KIND_WALL) {
        // r0 + Δt/2 (v_w + v_w) is where `predict` already put the wall.
        return;
    }
    let v = vel[i] + prm.dt * acc[i];
    vel[i] = v;
    let r0 = pos0[i];
    var d = 0.5 * prm.dt * (vel0[i].xy + v);
    if (prm.shift_rate > 0.0) { d += ghost[i]; }
    if (prm.transport_pressure > 0.0) { d += (0.5 * prm.dt * prm.dt) * ghost[i]; }
    let q = add_ds(r0.xy, r0.zw, d);
    // Wrapped by the next sort, as in `predict`.
    pos[i] = q;
    if (prm.sort_every > 1u) { guard_skin(i); }
}
