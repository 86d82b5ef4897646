// body_force.wgsl: stage `body_force`: add g to fluid and membrane
// accelerations; twin of cpu::body_force::body_force.
#define_import_path rbc::stage::body_force
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{kind, acc}

@compute @workgroup_size(64)
fn body_force(@builtin(global_invocation_id) gid: vec3<u32>) {
    body_force_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn body_force_at(i: u32) {
    if (i >= prm.n || kind[i] == KIND_WALL) { return; }
    acc[i] += vec2<f32>(prm.g_x, prm.g_y);
}
