// eos.wgsl: stage `eos`: Tait pressure of fluid and membrane particles
// (eq. 2.9), and the pressure stage's terms (`pterm`); twin of cpu::eos::eos.
#define_import_path rbc::stage::eos
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{rho, prs, kind}
#import rbc::eos::{eos_pressure, set_pterm}

@compute @workgroup_size(64)
fn eos(@builtin(global_invocation_id) gid: vec3<u32>) {
    eos_at(gid.x);
}

// One item's work; the fused dispatches (`gpu::layout::FUSED`) call it too.
fn eos_at(i: u32) {
    if (i >= prm.n || kind[i] == KIND_WALL) { return; }
    prs[i] = eos_pressure(rho[i]);
    set_pterm(i);
}
