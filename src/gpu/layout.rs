//! Structs shared with WGSL (`shaders/lib/params.wgsl`, `shaders/radix_sort.wgsl`)
//! and the shader sources. A test parses every shader with naga and checks
//! each struct's size and field offsets against these.

use super::compose;
use crate::error::{Error, Result};
use bytemuck::{Pod, Zeroable};

/// `Params` in `shaders/lib/params.wgsl`: the per-run constants of [`crate::params::Params`] in f32,
/// plus the grid and the time step. Written in WGSL's uniform layout by
/// encase ([`GpuParams::bytes`]).
#[derive(Debug, Clone, Copy, Default, encase::ShaderType, serde::Serialize)]
#[allow(missing_docs)]
pub struct GpuParams {
    pub n: u32,
    pub n_membrane: u32,
    pub cells_x: u32,
    pub cells_y: u32,
    pub periodic_x: u32,
    pub periodic_y: u32,
    pub bond_exclusion: u32,
    pub zero: u32,
    pub lo_x: f32,
    pub lo_y: f32,
    pub inv_side_x: f32,
    pub inv_side_y: f32,
    pub period_x: f32,
    pub period_y: f32,
    pub h: f32,
    pub support_sq: f32,
    pub mass: f32,
    pub rho_ref: f32,
    pub c: f32,
    pub background_pressure: f32,
    pub mu_plasma: f32,
    pub mu_cytoplasm: f32,
    pub epsilon: f32,
    pub w_dx: f32,
    pub g_x: f32,
    pub g_y: f32,
    pub c_skalak: f32,
    pub dt: f32,
    pub mass_membrane: f32,
    pub epsilon_positive: f32,
    pub viscosity_central: u32,
    pub shift_rate: f32,
    pub shift_velocity: u32,
    pub sort_every: u32,
    pub transport_pressure: f32,
    pub transport_h: f32,
    pub transport_rest_volume: u32,
    pub pressure_diffusion: f32,
    pub pressure_diffusion_across: u32,
    pub edac: u32,
    pub cand_depth: u32,
    pub cand_rows: u32,
    pub cand_reach_sq: f32,
    pub edac_relaxation_rate: f32,
    pub density_diffusion: f32,
    pub tensile_control: u32,
    pub shift_near_membrane: u32,
}

/// A uniform struct's bytes in WGSL's uniform layout (encase).
fn uniform_bytes<T: encase::ShaderType + encase::internal::WriteInto>(v: &T) -> Vec<u8> {
    let mut b = encase::UniformBuffer::new(Vec::new());
    b.write(v)
        .expect("a uniform struct of scalars fits the uniform layout");
    b.into_inner()
}

impl GpuParams {
    /// The bytes the shaders' `Params` uniform reads.
    pub fn bytes(&self) -> Vec<u8> {
        uniform_bytes(self)
    }
}

impl SortParams {
    /// The bytes the radix sort's `SortParams` uniform reads.
    pub fn bytes(&self) -> Vec<u8> {
        uniform_bytes(self)
    }
}

/// `MemNode` in `shaders/lib/params.wgsl`: one membrane node, its ring neighbours by id and rest geometry.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default)]
#[allow(missing_docs)]
pub struct MemNode {
    pub id: u32,
    pub prev: u32,
    pub next: u32,
    pub prev_second: u32,
    pub next_second: u32,
    pub _pad_a: u32,
    pub _pad_b: u32,
    pub _pad_c: u32,
    pub rest_len: f32,
    pub rest_len_prev: f32,
    pub eb: f32,
    pub rest_kappa_prev: f32,
    pub rest_kappa: f32,
    pub rest_kappa_next: f32,
    pub es: f32,
    pub _pad_d: f32,
}

/// `SortParams` in `shaders/radix_sort.wgsl` (encase, [`SortParams::bytes`]).
#[derive(Debug, Clone, Copy, Default, encase::ShaderType, serde::Serialize)]
#[allow(missing_docs)]
pub struct SortParams {
    pub n: u32,
    pub shift: u32,
    pub num_blocks: u32,
    pub count_next: u32,
}

/// The radix sort's file (its own bindings, no header).
const RADIX_SORT: &str = include_str!("../../shaders/radix_sort.wgsl");

/// The radix sort's WGSL: with `subgroups`, its workgroup scans take the
/// device's subgroup operations (shader def `SUBGROUPS`); without, it has
/// none. Both give the same integers.
pub fn radix_sort(subgroups: bool) -> Result<String> {
    let defs: &[&str] = if subgroups { &["SUBGROUPS"] } else { &[] };
    compose::compose_with(RADIX_SORT, "shaders/radix_sort.wgsl", defs)
}

/// Stage shaders: `(name, file stem, source)`, the entry point named after
/// the stage. One file per stage of the Plan; a stage split into parts
/// ([`SPLIT`]) has an entry point per part in its file.
pub const STAGES: [(&str, &str, &str); 30] = [
    (
        "sort_keys",
        "sort_keys",
        include_str!("../../shaders/sort_keys.wgsl"),
    ),
    (
        "cell_ranges",
        "cell_ranges",
        include_str!("../../shaders/cell_ranges.wgsl"),
    ),
    (
        "candidates",
        "candidates",
        include_str!("../../shaders/candidates.wgsl"),
    ),
    (
        "gather_fields",
        "gather",
        include_str!("../../shaders/gather.wgsl"),
    ),
    (
        "gather_ids",
        "gather",
        include_str!("../../shaders/gather.wgsl"),
    ),
    (
        "gather_rest",
        "gather",
        include_str!("../../shaders/gather.wgsl"),
    ),
    (
        "density",
        "density",
        include_str!("../../shaders/density.wgsl"),
    ),
    (
        "continuity",
        "continuity",
        include_str!("../../shaders/continuity.wgsl"),
    ),
    (
        "continuity_step",
        "continuity",
        include_str!("../../shaders/continuity.wgsl"),
    ),
    (
        "wall_velocity",
        "wall_velocity",
        include_str!("../../shaders/wall_velocity.wgsl"),
    ),
    (
        "viscosity",
        "viscosity",
        include_str!("../../shaders/viscosity.wgsl"),
    ),
    (
        "body_force",
        "body_force",
        include_str!("../../shaders/body_force.wgsl"),
    ),
    (
        "skalak",
        "skalak",
        include_str!("../../shaders/skalak.wgsl"),
    ),
    (
        "bending",
        "bending",
        include_str!("../../shaders/bending.wgsl"),
    ),
    (
        "predict_save",
        "predict",
        include_str!("../../shaders/predict.wgsl"),
    ),
    (
        "predict_velocity",
        "predict",
        include_str!("../../shaders/predict.wgsl"),
    ),
    (
        "predict_position",
        "predict",
        include_str!("../../shaders/predict.wgsl"),
    ),
    ("eos", "eos", include_str!("../../shaders/eos.wgsl")),
    ("edac", "edac", include_str!("../../shaders/edac.wgsl")),
    (
        "wall_pressure",
        "wall_pressure",
        include_str!("../../shaders/wall_pressure.wgsl"),
    ),
    (
        "transport",
        "transport",
        include_str!("../../shaders/transport.wgsl"),
    ),
    (
        "pressure",
        "pressure",
        include_str!("../../shaders/pressure.wgsl"),
    ),
    (
        "pressure_terms",
        "pressure",
        include_str!("../../shaders/pressure.wgsl"),
    ),
    (
        "pressure_bonds",
        "pressure",
        include_str!("../../shaders/pressure.wgsl"),
    ),
    ("shift", "shift", include_str!("../../shaders/shift.wgsl")),
    (
        "correct_velocity",
        "correct",
        include_str!("../../shaders/correct.wgsl"),
    ),
    (
        "correct_position",
        "correct",
        include_str!("../../shaders/correct.wgsl"),
    ),
    (
        "correct_walls",
        "correct",
        include_str!("../../shaders/correct.wgsl"),
    ),
    (
        "guard_skin",
        "guard_skin",
        include_str!("../../shaders/guard_skin.wgsl"),
    ),
    (
        "wall_clock",
        "wall_clock",
        include_str!("../../shaders/wall_clock.wgsl"),
    ),
];

/// The WGSL of stage `stem`'s pipeline: its file, composed with what it
/// imports ([`compose`]); for a part of a file shared by several (its name
/// is not the file's), an entry point that imports the part's `<name>_at`
/// and runs it on each item.
pub fn stage_source(stem: &str) -> Result<String> {
    let (name, file, src) = STAGES
        .iter()
        .find(|s| s.0 == stem)
        .ok_or_else(|| Error::Backend(format!("no stage shader `{stem}`")))?;
    if name == file {
        return compose::compose(src, &format!("shaders/{file}.wgsl"));
    }
    let entry = item_entry(name, &format!("    {name}_at(gid.x);\n"));
    compose::compose(&format!("{}{entry}", import_at(file, name)), name)
}

/// The line that imports stage `stage`'s `<stage>_at` from its file `file`.
fn import_at(file: &str, stage: &str) -> String {
    format!("#import {}::{{{stage}_at}}\n", compose::stage_module(file))
}

/// An entry point `name` over one item per invocation, running `calls`.
fn item_entry(name: &str, calls: &str) -> String {
    format!(
        "\n@compute @workgroup_size(64)\nfn {name}(@builtin(global_invocation_id) gid: vec3<u32>) {{\n{calls}}}\n"
    )
}

/// Stages of the Plan whose shader is split into parts of at most 8
/// storage buffers (WebGPU's default per stage), because together they
/// bind more: `gather` moves each array from one buffer into another, and
/// `predict` and `correct` read the saved state, the rates and the walls'
/// rest positions. Each part reads only what earlier dispatches wrote or
/// what its own item wrote in an earlier part, so the parts run apart give
/// bitwise what the stage gives as one dispatch, which it is ([`composites`])
/// wherever the device has the buffers. `(stage, parts)`.
pub const SPLIT: [(&str, &[&str]); 3] = [
    ("gather", &["gather_fields", "gather_ids"]),
    (
        "predict",
        &[
            "predict_save",
            "predict_velocity",
            "predict_position",
            "guard_skin",
        ],
    ),
    (
        "correct",
        &[
            "correct_velocity",
            "correct_position",
            "correct_walls",
            "guard_skin",
        ],
    ),
];

/// Stages run as one dispatch where the data flow allows: each part reads
/// only what earlier dispatches wrote, or what its own item wrote in an
/// earlier part (`eos` reads the `ρ_i` that `density`, or δ-SPH's
/// `continuity`, just wrote; `bending`
/// adds to the `a_i` that `skalak` just added to, and `body_force` to the
/// `a_i` that `viscosity` just wrote, in the same order as two dispatches;
/// `cell_ranges` and the last part of the gather are independent, and so
/// are `density` and `wall_velocity`, which reads velocities and positions,
/// not densities; `pressure_terms` reads the `a^b_i` that `transport` just
/// wrote, and `pressure_bonds` nothing either writes; the next sort's `sort_keys` reads the position its item's
/// `predict` or `correct` just wrote; not after δ-SPH's `continuity_step`,
/// which reads its neighbours' positions that `sort_keys` wraps). A membrane node's forces join the
/// viscous dispatch over particles in the invocation of the slot that holds
/// the node (`node_at_slot`), after that slot's viscous (and body)
/// acceleration, as the separate dispatches add them; they read ring
/// neighbours' positions, which no part writes. So a fused dispatch gives
/// bitwise the results of its parts run one after the other.
/// `(name, parts)`, a part a stage or an earlier fused dispatch; the stages
/// keep their own entry points for the parity tests and the per-stage timing.
pub const FUSED: [(&str, &[&str]); 12] = [
    ("ranges_gather_rest", &["cell_ranges", "gather_rest"]),
    ("density_eos", &["density", "eos"]),
    ("continuity_eos", &["continuity", "eos"]),
    ("density_wall_velocity", &["density", "wall_velocity"]),
    ("viscosity_body_force", &["viscosity", "body_force"]),
    ("membrane_forces", &["skalak", "bending"]),
    ("predict_keys", &["predict", "sort_keys"]),
    ("correct_keys", &["correct", "sort_keys"]),
    ("viscosity_membrane", &["viscosity", "membrane_forces"]),
    (
        "viscosity_body_force_membrane",
        &["viscosity_body_force", "membrane_forces"],
    ),
    ("transport_terms", &["transport", "pressure_terms"]),
    ("transport_bonds", &["transport_terms", "pressure_bonds"]),
];

/// Every dispatch made of others: the split stages, then the fused ones.
pub fn composites() -> impl Iterator<Item = (&'static str, &'static [&'static str])> {
    SPLIT.into_iter().chain(FUSED)
}

/// The composite dispatch `name`'s parts, if it is one.
pub fn parts_of(name: &str) -> Option<&'static [&'static str]> {
    composites().find(|c| c.0 == name).map(|c| c.1)
}

/// The stages a dispatch runs, in order: the stage itself, or a composite
/// dispatch's parts' stages.
pub fn fused_stages(name: &str) -> Vec<&'static str> {
    match parts_of(name) {
        Some(parts) => parts.iter().flat_map(|p| fused_stages(p)).collect(),
        None => STAGES.iter().filter(|s| s.0 == name).map(|s| s.0).collect(),
    }
}

/// The stage of the Plan a dispatch belongs to in the per-stage timing: a
/// part's split stage (the first, for a part of several: [`ends_several`]),
/// or the stage a scheme's dispatch goes before, else its own name.
pub fn plan_stage_of(part: &'static str) -> &'static str {
    let scheme = SCHEME_ENTRIES.iter().map(|e| (e.0, e.2));
    SPLIT
        .into_iter()
        .chain(scheme)
        .find(|s| s.1.contains(&part))
        .map_or(part, |s| s.0)
}

/// Whether `part` is a part of more than one split stage (the skin guard,
/// the last part of both `predict` and `correct`).
pub fn ends_several(part: &str) -> bool {
    SPLIT.iter().filter(|s| s.1.contains(&part)).count() > 1
}

/// Stages whose items are membrane nodes, not particles.
pub fn per_node(stage: &str) -> bool {
    matches!(stage, "skalak" | "bending")
}

/// Whether a fused dispatch runs over particles with node stages among its
/// parts (valid only where node `m` of the membrane table has id `m`).
pub fn fuses_nodes_into_slots(name: &str) -> bool {
    let st = fused_stages(name);
    st.iter().any(|s| per_node(s)) && st.iter().any(|s| !per_node(s))
}

/// The WGSL of a composite dispatch: an entry point named after it that
/// imports each stage's `<stage>_at` from its file and runs them in turn (a
/// node stage among particle stages on the node its slot holds).
pub fn fused_source(name: &str) -> Result<String> {
    parts_of(name).ok_or_else(|| Error::Backend(format!("no composite dispatch `{name}`")))?;
    let stages = fused_stages(name);
    let by_slot = fuses_nodes_into_slots(name);
    let mut top = String::new();
    let mut calls = String::new();
    for stage in &stages {
        let file = STAGES
            .iter()
            .find(|s| s.0 == *stage)
            .ok_or_else(|| Error::Backend(format!("{name}: no stage shader `{stage}`")))?
            .1;
        let import = import_at(file, stage);
        if !top.contains(&import) {
            top.push_str(&import);
        }
        if by_slot && per_node(stage) {
            calls.push_str(&format!("    {stage}_at(node_at_slot(gid.x));\n"));
        } else {
            calls.push_str(&format!("    {stage}_at(gid.x);\n"));
        }
    }
    if by_slot {
        top.push_str("#import rbc::particles::{node_at_slot}\n");
    }
    top.push_str(&item_entry(name, &calls));
    compose::compose(&top, name)
}

/// Stages whose pipeline, in the transport-velocity and EDAC schemes, is
/// another entry point of the same shader, and the dispatches that go
/// before it there: (stage, entry point, before). Each entry point binds
/// only what its form reads, so the paper's `pressure` fits 8 storage
/// buffers, and the transported form's pair sweep does too, reading each
/// particle's terms that `pressure_terms` and `pressure_bonds` write.
pub const SCHEME_ENTRIES: [(&str, &str, &[&str]); 1] = [(
    "pressure",
    "pressure_transported",
    &["pressure_terms", "pressure_bonds"],
)];

/// The entry point of stage `stem` (its own name) in a scheme that
/// transports the particles or not.
pub fn entry_for(stem: &'static str, transports: bool) -> &'static str {
    SCHEME_ENTRIES
        .iter()
        .find(|e| transports && e.0 == stem)
        .map_or(stem, |e| e.1)
}

/// The dispatches of stage `stem` in a scheme that transports the
/// particles or not: those that go before it there, then its own.
pub fn dispatches_of(stem: &str, transports: bool) -> Vec<&str> {
    let before = SCHEME_ENTRIES
        .iter()
        .find(|e| transports && e.0 == stem)
        .map_or(&[][..], |e| e.2);
    before.iter().copied().chain([stem]).collect()
}

/// shaders/lib/buffers.wgsl's storage buffers by name: binding `k + 1` is `STORAGE[k]`
/// (`tests/shaders.rs` reads the names from the shader). The host finds
/// each buffer by its name ([`storage_index`]), so no binding number is
/// written twice.
pub const STORAGE: [&str; 36] = [
    "pos",
    "vel",
    "rho",
    "prs",
    "kind",
    "pid",
    "pos_t",
    "vel_t",
    "acc",
    "ghost",
    "keys",
    "order",
    "cells",
    "slots",
    "mem",
    "pos_s",
    "vel_s",
    "rho_s",
    "prs_s",
    "kind_s",
    "pid_s",
    "pos_t_s",
    "vel_t_s",
    "home",
    "home_s",
    "first_counts",
    "pos_sorted",
    "skin_guard",
    "edac_p",
    "pterm",
    "prs_terms",
    "stress_terms",
    "bonds",
    "cand",
    "cand_max",
    "cand_more",
];

/// The index in [`STORAGE`] (binding - 1) of the buffer `name`; a name that
/// is not there fails the build where it is a constant.
pub const fn storage_index(name: &str) -> usize {
    let mut k = 0;
    while k < STORAGE.len() {
        let (a, b) = (STORAGE[k].as_bytes(), name.as_bytes());
        if a.len() == b.len() {
            let mut i = 0;
            while i < a.len() && a[i] == b[i] {
                i += 1;
            }
            if i == a.len() {
                return k;
            }
        }
        k += 1;
    }
    panic!("no such storage buffer in shaders/lib/buffers.wgsl")
}

/// The storage buffers bound by shaders/lib/buffers.wgsl's bindings 1.. (each stage
/// binds the ones it uses, [`crate::gpu::reflect`]).
pub const STAGE_STORAGE_BUFFERS: u32 = STORAGE.len() as u32;

/// The largest number of storage buffers a stage binds (what an adapter
/// must offer), and the largest a fused dispatch binds (what the device is
/// asked for where the adapter has it), read from the shaders.
pub fn storage_needs() -> crate::error::Result<(u32, u32)> {
    use crate::gpu::reflect;
    let mut stage = reflect::STORAGE_OF_SORT;
    let entries = STAGES
        .iter()
        .map(|s| (s.0, s.0))
        .chain(SCHEME_ENTRIES.iter().map(|e| (e.0, e.1)));
    for (stem, entry) in entries {
        let src = stage_source(stem)?;
        stage = stage.max(reflect::storage_count(&reflect::bindings(&src, entry)?));
    }
    let mut fused = stage;
    for (name, _) in composites() {
        let src = fused_source(name)?;
        fused = fused.max(reflect::storage_count(&reflect::bindings(&src, name)?));
    }
    Ok((stage, fused))
}
