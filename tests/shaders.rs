//! Every shader parses and validates with naga (no GPU needed), and each
//! struct shared with Rust has the same size and field offsets on both sides.

use rbc_sph::gpu::compose;
use rbc_sph::gpu::layout::{self, GpuParams, MemNode, SortParams};
use std::mem::{offset_of, size_of};

fn module(src: &str, name: &str) -> naga::Module {
    let m = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&m)
    .unwrap_or_else(|e| panic!("{name}: {e:?}"));
    m
}

/// `(member name, offset)` of a WGSL struct, and its size.
fn wgsl_layout(m: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
    for (_, ty) in m.types.iter() {
        if ty.name.as_deref() == Some(name) {
            if let naga::TypeInner::Struct { members, span } = &ty.inner {
                return (
                    members
                        .iter()
                        .map(|mm| (mm.name.clone().unwrap_or_default(), mm.offset))
                        .collect(),
                    *span,
                );
            }
        }
    }
    panic!("struct {name} not found");
}

#[test]
fn every_stage_shader_validates_and_names_its_entry_point() {
    for (stem, file, _) in layout::STAGES {
        let src = layout::stage_source(stem).unwrap();
        let m = module(&src, stem);
        assert!(
            m.entry_points.iter().any(|e| e.name == stem),
            "{stem}: no entry point `{stem}`"
        );
        assert!(std::path::Path::new(&format!("shaders/{file}.wgsl")).exists());
    }
    for (name, parts) in layout::composites() {
        let m = module(&layout::fused_source(name).unwrap(), name);
        assert!(
            m.entry_points.iter().any(|e| e.name == name),
            "{name}: no entry point"
        );
        for part in parts {
            assert!(
                layout::STAGES.iter().any(|s| s.0 == *part) || layout::parts_of(part).is_some(),
                "{name}: {part} is no stage and no composite dispatch"
            );
        }
    }
    // The subgroup variant is valid with the capability; it has the same
    // entry points and constants.
    let sg = layout::radix_sort(true).unwrap();
    let sg = naga::front::wgsl::parse_str(&sg).unwrap();
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::SUBGROUP,
    )
    .validate(&sg)
    .unwrap_or_else(|e| panic!("radix_sort with subgroups: {e:?}"));
    let m = module(&layout::radix_sort(false).unwrap(), "radix_sort");
    assert_eq!(
        sg.entry_points.iter().map(|e| &e.name).collect::<Vec<_>>(),
        m.entry_points.iter().map(|e| &e.name).collect::<Vec<_>>(),
        "radix_sort's entry points with and without subgroups"
    );
    assert_eq!(u32_constant(&sg, "BLOCK"), u32_constant(&m, "BLOCK"));
    assert_eq!(u32_constant(&sg, "TILE"), u32_constant(&m, "TILE"));
    for e in [
        "sort_scan",
        "sort_scatter",
        "sort_reduce",
        "sort_scan_tiles",
    ] {
        assert!(
            m.entry_points.iter().any(|p| p.name == e),
            "radix_sort: no `{e}`"
        );
    }
    // `sort_keys` counts the first pass's digits per block of the sort: the
    // two shaders and the host must agree on the block (a mismatch would
    // scatter keys to wrong offsets).
    let keys = module(&layout::stage_source("sort_keys").unwrap(), "sort_keys");
    assert_eq!(
        u32_constant(&keys, &compose::item("rbc::params", "SORT_BLOCK")),
        u32_constant(&m, "BLOCK"),
        "sort_keys and radix_sort block sizes"
    );
    assert_eq!(
        u32_constant(&m, "BLOCK"),
        rbc_sph::gpu::SORT_BLOCK,
        "radix_sort's block and the host's (count buffer sizes, dispatches)"
    );
    assert_eq!(
        u32_constant(&m, "TILE"),
        rbc_sph::gpu::SORT_TILE,
        "radix_sort's scan tile and the host's (which scan, how many workgroups)"
    );
}

/// The host finds each storage buffer by the name shaders/lib/buffers.wgsl gives it at
/// that binding (`gpu::layout::STORAGE`): a buffer renamed, moved or added
/// in one place and not the other fails here, not as a wrong array bound.
#[test]
fn the_hosts_storage_names_are_the_shaders_bindings() {
    let m = naga::front::wgsl::parse_str(&compose::library_alone()).unwrap();
    let mut by_binding: Vec<(u32, String)> = m
        .global_variables
        .iter()
        .filter(|(_, v)| matches!(v.space, naga::AddressSpace::Storage { .. }))
        .map(|(_, v)| {
            let b = v
                .binding
                .as_ref()
                .expect("a storage buffer without a binding");
            assert_eq!(b.group, 0);
            (b.binding, v.name.clone().unwrap_or_default())
        })
        .collect();
    by_binding.sort();
    let host: Vec<(u32, String)> = layout::STORAGE
        .iter()
        .enumerate()
        .map(|(k, n)| (k as u32 + 1, n.to_string()))
        .collect();
    assert_eq!(
        by_binding, host,
        "shaders/lib/buffers.wgsl's storage bindings and gpu::layout::STORAGE"
    );
}

/// A `const NAME: u32` of a module.
fn u32_constant(m: &naga::Module, name: &str) -> u32 {
    let (_, c) = m
        .constants
        .iter()
        .find(|(_, c)| c.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no constant {name}"));
    match m.global_expressions[c.init] {
        naga::Expression::Literal(naga::Literal::U32(v)) => v,
        ref e => panic!("{name} is {e:?}"),
    }
}

macro_rules! rust_offsets {
    ($t:ty; $($f:ident),*) => { vec![$((stringify!($f).to_string(), offset_of!($t, $f) as u32)),*] };
}

#[test]
fn shared_structs_match_rust() {
    let common = module(&compose::library_alone(), "library");
    let (wgsl, wsize) = wgsl_layout(&common, "MemNode");
    let rust = rust_offsets!(MemNode; id, prev, next, prev_second, next_second, _pad_a, _pad_b, _pad_c, rest_len, rest_len_prev, eb,
        rest_kappa_prev, rest_kappa, rest_kappa_next, es, _pad_d);
    assert_eq!(wgsl, rust, "MemNode: field names and offsets differ");
    assert_eq!(wsize, size_of::<MemNode>() as u32, "MemNode: sizes differ");
}

/// The uniform structs are written by encase; each field's value lands at
/// the offset the shader reads it from: every field set to a value of its
/// own, the bytes at each WGSL member's offset read back as that field's.
#[test]
fn uniform_structs_land_where_the_shaders_read_them() {
    let common = module(&compose::library_alone(), "library");
    let sort = module(&layout::radix_sort(false).unwrap(), "radix_sort");
    // Distinct values, each exact in f32 and in u32.
    let mut gp: serde_json::Value = serde_json::to_value(GpuParams::default()).unwrap();
    for (k, (_, v)) in gp.as_object_mut().unwrap().iter_mut().enumerate() {
        *v = serde_json::json!(k + 1);
    }
    let p = params_from(&gp);
    let sp = SortParams {
        n: 1,
        shift: 2,
        num_blocks: 3,
        count_next: 4,
    };
    let cases = [
        (
            wgsl_layout(&common, "Params"),
            p.bytes(),
            serde_json::to_value(p).unwrap(),
        ),
        (
            wgsl_layout(&sort, "SortParams"),
            sp.bytes(),
            serde_json::to_value(sp).unwrap(),
        ),
    ];
    for ((members, size), bytes, values) in cases {
        assert!(
            bytes.len() as u32 >= size,
            "{} bytes for a {size}-byte struct",
            bytes.len()
        );
        let values = values.as_object().unwrap();
        assert_eq!(members.len(), values.len(), "field counts: {members:?}");
        for (name, offset) in members {
            let want = values
                .get(&name)
                .unwrap_or_else(|| panic!("no field {name}"));
            let word: [u8; 4] = bytes[offset as usize..offset as usize + 4]
                .try_into()
                .unwrap();
            let as_u32 = u32::from_le_bytes(word) as f64;
            let as_f32 = f32::from_le_bytes(word) as f64;
            let w = want.as_f64().unwrap();
            assert!(
                as_u32 == w || as_f32 == w,
                "{name} at {offset}: {word:?}, want {w}"
            );
        }
    }
}

/// A `GpuParams` from a JSON object of its fields (numbers: u32 or f32 by field).
fn params_from(v: &serde_json::Value) -> GpuParams {
    let g = |k: &str| v[k].as_f64().unwrap();
    let (u, f) = (|k: &str| g(k) as u32, |k: &str| g(k) as f32);
    GpuParams {
        n: u("n"),
        n_membrane: u("n_membrane"),
        cells_x: u("cells_x"),
        cells_y: u("cells_y"),
        periodic_x: u("periodic_x"),
        periodic_y: u("periodic_y"),
        bond_exclusion: u("bond_exclusion"),
        zero: u("zero"),
        lo_x: f("lo_x"),
        lo_y: f("lo_y"),
        inv_side_x: f("inv_side_x"),
        inv_side_y: f("inv_side_y"),
        period_x: f("period_x"),
        period_y: f("period_y"),
        h: f("h"),
        support_sq: f("support_sq"),
        mass: f("mass"),
        rho_ref: f("rho_ref"),
        c: f("c"),
        background_pressure: f("background_pressure"),
        mu_plasma: f("mu_plasma"),
        mu_cytoplasm: f("mu_cytoplasm"),
        epsilon: f("epsilon"),
        w_dx: f("w_dx"),
        g_x: f("g_x"),
        g_y: f("g_y"),
        c_skalak: f("c_skalak"),
        dt: f("dt"),
        mass_membrane: f("mass_membrane"),
        epsilon_positive: f("epsilon_positive"),
        viscosity_central: u("viscosity_central"),
        shift_rate: f("shift_rate"),
        shift_velocity: u("shift_velocity"),
        sort_every: u("sort_every"),
        transport_pressure: f("transport_pressure"),
        transport_h: f("transport_h"),
        transport_rest_volume: u("transport_rest_volume"),
        pressure_diffusion: f("pressure_diffusion"),
        pressure_diffusion_across: u("pressure_diffusion_across"),
        edac: u("edac"),
        cand_depth: u("cand_depth"),
        cand_rows: u("cand_rows"),
        cand_reach_sq: f("cand_reach_sq"),
        edac_relaxation_rate: f("edac_relaxation_rate"),
        density_diffusion: f("density_diffusion"),
        tensile_control: u("tensile_control"),
        shift_near_membrane: u("shift_near_membrane"),
    }
}

/// Each pipeline binds only the buffers its entry point uses (its layout is
/// read from the shader, `gpu::reflect`): every stage then fits Mesa's GL
/// adapter (16 storage buffers per stage), where one group of all 31 did not.
/// A composite dispatch above a device's limit runs as its parts (the
/// split stages' too), so only the parts are held to it: each must fit
/// `wgpu::Limits::default()`'s 8 (WebGPU's), and so within GL's 16.
#[test]
fn every_stage_binds_only_what_it_uses_within_webgpu_limits() {
    use rbc_sph::gpu::reflect;
    const GL_STORAGE_BUFFERS: u32 = 16;
    let webgpu = wgpu::Limits::default().max_storage_buffers_per_shader_stage;
    let mut over = Vec::new();
    let mut over_webgpu = Vec::new();
    let entries = layout::STAGES
        .iter()
        .map(|s| (s.0, s.0))
        .chain(layout::SCHEME_ENTRIES.iter().map(|e| (e.0, e.1)));
    for (stem, entry) in entries {
        let src = layout::stage_source(stem).unwrap();
        let used = reflect::bindings(&src, entry).unwrap();
        let n = reflect::storage_count(&used);
        eprintln!(
            "{entry:>14}: {n:>2} storage buffers, {} of them only read",
            reflect::read_only_uses(&used)
        );
        // The uniform is binding 0 and every stage reads it.
        assert!(
            used.first().is_some_and(|b| b.binding == 0 && b.uniform),
            "{entry}: no Params"
        );
        assert!(
            used.iter()
                .all(|b| b.binding <= layout::STAGE_STORAGE_BUFFERS),
            "{entry}: a binding beyond shaders/lib/buffers.wgsl's"
        );
        if n > GL_STORAGE_BUFFERS {
            over.push(format!("{entry}: {n}"));
        }
        if n > webgpu {
            over_webgpu.push(format!("{entry}: {n}"));
        }
    }
    assert!(
        over_webgpu.is_empty(),
        "stages above wgpu::Limits::default()'s {webgpu} storage buffers: {over_webgpu:?}"
    );
    assert!(
        over.is_empty(),
        "stages above GL's 16 storage buffers: {over:?}"
    );
    let (stage, fused) = layout::storage_needs().unwrap();
    eprintln!("an adapter needs {stage}; the fused dispatches use up to {fused}");
    assert!(stage <= webgpu, "an adapter needs {stage} storage buffers");
}

/// The buffers, the uniform and the structs shared with Rust are declared
/// once, in the library (`shaders/lib/`): a stage file that declared a
/// binding of its own would give two names to one binding number. Each
/// stage file is a module of its own path, so the composer can import its
/// items into the fused dispatches.
#[test]
fn bindings_live_in_the_library_and_stage_files_are_modules() {
    for (_, file, src) in layout::STAGES {
        assert!(
            !src.contains("@group("),
            "shaders/{file}.wgsl declares a binding; the library holds them"
        );
        let path = format!("#define_import_path {}", compose::stage_module(file));
        assert!(
            src.lines().any(|l| l == path),
            "shaders/{file}.wgsl: no `{path}`"
        );
    }
    for (module, src) in compose::LIBRARY {
        let path = format!("#define_import_path rbc::{module}");
        assert!(
            src.lines().any(|l| l == path),
            "shaders/lib/{module}.wgsl: no `{path}`"
        );
    }
}
