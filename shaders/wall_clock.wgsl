// wall_clock.wgsl: bookkeeping of rigid wall motion (see `home` in
// shaders/lib/buffers.wgsl): when Δt changes, each wall particle's home becomes its
// current position and its step count restarts. The CPU path moves walls in
// f64 and needs no twin.
#define_import_path rbc::stage::wall_clock
#import rbc::params::{prm}
#import rbc::buffers::{pos, home}

@compute @workgroup_size(64)
fn wall_clock(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= prm.n) { return; }
    home[i] = vec4<f32>(pos[i].xy, 0.0, 0.0);
}
