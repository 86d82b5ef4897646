// guard_skin.wgsl: the last part of `predict` and of `correct` between
// sorts (prm.sort_every > 1): the largest squared displacement since the
// last sort, reduced in each workgroup and raised once a workgroup into
// `skin_guard` (the host reads it after each `advance`: a particle that
// outran the skin has the call done again sorting before every
// evaluation). Twin of the displacement check in cpu::CpuBackend::advance.
#define_import_path rbc::stage::guard_skin
#import rbc::params::{prm}
#import rbc::buffers::{pos, pos_sorted, skin_guard}

var<workgroup> guard_max: atomic<u32>;

@compute @workgroup_size(64)
fn guard_skin(@builtin(global_invocation_id) gid: vec3<u32>) {
    guard_skin_at(gid.x);
}

// Every invocation of the workgroup calls it (no early return: the
// barrier must be reached by all); workgroup memory starts at zero.
fn guard_skin_at(i: u32) {
    var d2 = 0u;
    if (prm.sort_every > 1u && i < prm.n) {
        let d = pos[i].xy - pos_sorted[i];
        d2 = bitcast<u32>(dot(d, d));
    }
    atomicMax(&guard_max, d2);
    workgroupBarrier();
    if (i % 64u == 0u) {
        atomicMax(&skin_guard[0], atomicLoad(&guard_max));
    }
}
