// wall_pressure.wgsl: stage `wall_pressure`: wall pressure
// (Σ p_f W + g · Σ ρ_f r_wf W) / Σ W and the density the EOS gives for it
// (Adami et al. 2012, no penetration); in the EDAC scheme ρ0. Twin of
// cpu::wall::wall_pressure.
// Reads fluid rho/prs and writes only wall entries, so there is no race.
#define_import_path rbc::stage::wall_pressure
#import rbc::params::{KIND_WALL, prm}
#import rbc::buffers::{pos, rho, prs, kind}
#import rbc::kernel::{kernel_w}
#import rbc::eos::{set_pterm}
#import rbc::particles::{neighbors_of, next_neighbor}

@compute @workgroup_size(64)
fn wall_pressure(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= prm.n || kind[i] != KIND_WALL) { return; }
    let p = pos[i].xy;
    let pl = pos[i].zw;
    var sw = 0.0;
    var sp = 0.0;
    var srr = vec2<f32>(0.0, 0.0);
    var it = neighbors_of(i, p, pl);
    while (next_neighbor(&it)) {
        let q = it.q;
        if (q.r_sq < prm.support_sq && kind[q.j] != KIND_WALL) {
            let w = kernel_w(sqrt(q.r_sq), prm.h);
            sw += w;
            sp += prs[q.j] * w;
            srr += rho[q.j] * q.r * w;
        }
    }
    if (sw > 0.0) {
        let pw = (sp + prm.g_x * srr.x + prm.g_y * srr.y) / sw;
        let p0 = prm.rho_ref * prm.c * prm.c / 7.0;
        prs[i] = pw;
        rho[i] = prm.rho_ref * pow(max((pw - prm.background_pressure) / p0 + 1.0, 1e-6), 1.0 / 7.0);
        // EDAC: the pressure is not the density's; a wall keeps ρ0.
        if (prm.edac != 0u) { rho[i] = prm.rho_ref; }
    } else {
        prs[i] = prm.background_pressure;
        rho[i] = prm.rho_ref;
    }
    set_pterm(i);
}
