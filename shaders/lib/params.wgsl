// params.wgsl: the per-run constants (`Params`, the uniform `prm`), the
// membrane table's `MemNode` and the particle kinds. Rust twins in
// src/gpu/layout.rs, checked field by field by tests/shaders.rs.
#define_import_path rbc::params

struct Params {
    n: u32,              // particles
    n_membrane: u32,     // membrane nodes over all rings
    cells_x: u32,
    cells_y: u32,
    periodic_x: u32,
    periodic_y: u32,
    bond_exclusion: u32, // ring neighbours each side with no pressure pair (0-2)
    zero: u32,           // always 0; see `opaque`
    lo_x: f32,
    lo_y: f32,
    inv_side_x: f32,
    inv_side_y: f32,
    period_x: f32,
    period_y: f32,
    h: f32,
    support_sq: f32,
    mass: f32,
    rho_ref: f32,
    c: f32,
    background_pressure: f32,
    mu_plasma: f32,
    mu_cytoplasm: f32,
    epsilon: f32,
    w_dx: f32,
    g_x: f32,
    g_y: f32,
    c_skalak: f32,
    dt: f32,
    mass_membrane: f32,
    epsilon_positive: f32,  // artificial stress for p > 0 (0 in the paper)
    viscosity_central: u32, // 1: central viscous pair force (fluid.viscosity_form)
    shift_rate: f32,        // particle shifting's A h U (0: off; stage `shift`)
    shift_velocity: u32,    // 1: correct shifted velocities, δv = (∇v) δr (fluid.shift_velocity)
    sort_every: u32,        // evaluations per sort of the grid (resolution.sort_every)
    transport_pressure: f32, // the transport velocity's p_b (0: the paper's scheme; stage `transport`)
    transport_h: f32,        // the background push's smoothing length h_b (fluid.transport_kernel × h)
    transport_rest_volume: u32, // 1: the push weighs its pairs by m/ρ0, not m/ρ (fluid.transport_volume)
    pressure_diffusion: f32, // EDAC's ν_p = α h c / 8 (stage `edac`)
    pressure_diffusion_across: u32, // 0: that diffusion only between like kinds and with walls
    edac: u32,               // 1: the EDAC scheme (evolved pressure, midpoint step)
    cand_depth: u32,         // candidates a slot's list holds (`candidates`)
    cand_rows: u32,          // rows of the lists in `cand` (the rest in `cand_more`)
    cand_reach_sq: f32,      // their reach²: the cells' side² beyond a skin, else (2h)²
    edac_relaxation_rate: f32, // 1/τ of EDAC's pull of the cytoplasm's p to c²(ρ - ρ0) (0: none)
    density_diffusion: f32,  // δ-SPH's δ (stages `continuity`, `continuity_step`; 0 in other schemes)
    tensile_control: u32,    // 1: Sun et al.'s tensile-instability control in stage `pressure` (fluid.tensile_control)
    shift_near_membrane: u32, // 0: no shift for a fluid particle with a membrane node within 2h (fluid.shift_near_membrane)
}

// One membrane node: its ring neighbours by id and its rest geometry.
struct MemNode {
    id: u32,
    prev: u32,
    next: u32,
    prev_second: u32,
    next_second: u32,
    _pad_a: u32,
    _pad_b: u32,
    _pad_c: u32,
    rest_len: f32,          // rest length of segment self → next
    rest_len_prev: f32,     // rest length of segment prev → self
    eb: f32,          // bending modulus of this ring
    rest_kappa_prev: f32, // rest curvature at prev, self, next
    rest_kappa: f32,
    rest_kappa_next: f32,
    es: f32,          // shear modulus E_S of this ring
    _pad_d: f32,
}

const KIND_PLASMA: u32 = 0u;

const KIND_CYTOPLASM: u32 = 1u;

const KIND_MEMBRANE: u32 = 2u;

const KIND_WALL: u32 = 3u;

const ETA_SQ_OVER_H_SQ: f32 = 0.01;

const SORT_BLOCK: u32 = 1024u; // keys per radix-sort block (radix_sort.wgsl BLOCK)

@group(0) @binding(0) var<uniform> prm: Params;
