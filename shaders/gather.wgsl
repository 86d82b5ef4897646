// gather.wgsl: stage `sort`, last step: every per-particle array into sorted
// order (order[s] is the old index of sorted slot s), and the id → slot
// table that membrane kernels use to find ring neighbours. Three parts of
// at most 8 storage buffers each (WebGPU's default per stage), because
// every moved array is bound twice (from, to): `gather_fields` and
// `gather_ids` run as one dispatch, `gather` (gpu::layout::SPLIT), where
// the device has 15, and `gather_rest` joins the cell ranges. Each part's
// entry point runs its `<part>_at` (gpu::layout::stage_source). Together
// the twin of cpu::grid::gather and of the table CpuBackend's sort keeps.
#define_import_path rbc::stage::gather
#import rbc::params::{prm}
#import rbc::buffers::{pos, vel, rho, prs, kind, pid, pos_t, vel_t, order, slots, pos_s, vel_s, rho_s, prs_s, kind_s, pid_s, pos_t_s, vel_t_s, home, home_s, pos_sorted}


// Position, velocity and density, which the pair stages read, and the
// positions at the sort that the skin guard measures from.
fn gather_fields_at(s: u32) {
    if (s >= prm.n) { return; }
    let o = order[s];
    pos_s[s] = pos[o];
    vel_s[s] = vel[o];
    rho_s[s] = rho[o];
    if (prm.sort_every > 1u) { pos_sorted[s] = vec4<f32>(pos[o].xy, 0.0, 0.0); }
}

// Pressure, kind and id, and the id → slot table (pressure rides here to
// keep each part within 8 buffers).
fn gather_ids_at(s: u32) {
    if (s >= prm.n) { return; }
    let o = order[s];
    prs_s[s] = prs[o];
    kind_s[s] = kind[o];
    pid_s[s] = pid[o];
    slots[pid[o]] = s;
}

// The predictor's saved r(t) and v(t) and the wall particles' rest positions.
fn gather_rest_at(s: u32) {
    if (s >= prm.n) { return; }
    let o = order[s];
    pos_t_s[s] = pos_t[o];
    vel_t_s[s] = vel_t[o];
    home_s[s] = home[o];
}
