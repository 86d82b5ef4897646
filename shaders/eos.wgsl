// eos.wgsl: stage `eos`: Tait pressure of fluid and membrane particles
// (eq. 2.9); twin of cpu::eos::eos.
@compute @workgroup_size(64)
fn eos(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= prm.n || kind[i] == KIND_WALL) { return; }
    prs[i] = eos_pressure(rho[i]);
}
