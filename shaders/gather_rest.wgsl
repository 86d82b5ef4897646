// gather_rest.wgsl: stage `sort`, last step, second part (after `gather`):
// the predictor's saved r(t) and v(t) and the wall particles' rest
// positions into sorted order.
@compute @workgroup_size(64)
fn gather_rest(@builtin(global_invocation_id) gid: vec3<u32>) {
    gather_rest_at(gid.x);
}

fn gather_rest_at(s: u32) {
    if (s >= prm.n) { return; }
    let o = order[s];
    pos0_s[s] = pos0[o];
    vel0_s[s] = vel0[o];
    home_s[s] = home[o];
}
