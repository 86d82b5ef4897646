//! Every shader parses and validates with naga (no GPU needed), and each
//! struct shared with Rust has the same size and field offsets on both sides.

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
    for (stem, entry, _) in layout::STAGES {
        let src = layout::stage_source(stem).unwrap();
        let m = module(&src, stem);
        assert!(
            m.entry_points.iter().any(|e| e.name == entry),
            "{stem}: no entry point `{entry}`"
        );
        assert!(std::path::Path::new(&format!("shaders/{stem}.wgsl")).exists());
    }
    for (name, parts) in layout::FUSED {
        let m = module(&layout::fused_source(name).unwrap(), name);
        assert!(
            m.entry_points.iter().any(|e| e.name == name),
            "{name}: no entry point"
        );
        for part in parts {
            assert!(
                layout::STAGES.iter().any(|s| s.0 == part)
                    || layout::FUSED.iter().any(|f| f.0 == part),
                "{name}: {part} is no stage and no fused dispatch"
            );
        }
    }
    let m = module(layout::RADIX_SORT, "radix_sort");
    for e in ["sort_scan", "sort_scatter"] {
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
        u32_constant(&keys, "SORT_BLOCK"),
        u32_constant(&m, "BLOCK"),
        "sort_keys and radix_sort block sizes"
    );
    assert_eq!(
        u32_constant(&m, "BLOCK"),
        rbc_sph::gpu::SORT_BLOCK,
        "radix_sort's block and the host's (count buffer sizes, dispatches)"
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
    let common = module(&layout::stage_source("density").unwrap(), "common");
    let sort = module(layout::RADIX_SORT, "radix_sort");
    let cases = [
        (
            wgsl_layout(&common, "Params"),
            rust_offsets!(GpuParams; n, n_membrane, cells_x, cells_y, periodic_x, periodic_y, bond_exclusion, zero, lo_x, lo_y,
                inv_side_x, inv_side_y, period_x, period_y, h, support2, mass, rho0, c, background_pressure, mu_plasma,
                mu_cytoplasm, epsilon, w_dx, g_x, g_y, es, c_skalak, dt, mass_membrane, epsilon_positive, viscosity_central,
                shift_rate, shift_velocity, sort_every, _pad_c),
            size_of::<GpuParams>() as u32,
        ),
        (
            wgsl_layout(&common, "MemNode"),
            rust_offsets!(MemNode; id, prev, next, prev2, next2, _pad0, _pad1, _pad2, l0, l0_prev, eb, kappa0_prev,
                kappa0, kappa0_next, _pad3, _pad4),
            size_of::<MemNode>() as u32,
        ),
        (
            wgsl_layout(&sort, "SortParams"),
            rust_offsets!(SortParams; n, shift, num_blocks, count_next),
            size_of::<SortParams>() as u32,
        ),
    ];
    for ((wgsl, wsize), rust, rsize) in cases {
        assert_eq!(wgsl, rust, "field names and offsets differ");
        assert_eq!(wsize, rsize, "sizes differ");
    }
}

/// Each pipeline binds only the buffers its entry point uses (its layout is
/// read from the shader, `gpu::reflect`): every stage then fits Mesa's GL
/// adapter (16 storage buffers per stage), where one group of all 31 did not.
/// A fused dispatch above a device's limit runs as its parts, so only the
/// stages are held to it. `wgpu::Limits::default()`'s 8 is not met yet: the
/// counts are printed.
#[test]
fn every_stage_binds_only_what_it_uses_and_fits_gl() {
    use rbc_sph::gpu::reflect;
    const GL_STORAGE_BUFFERS: u32 = 16;
    let mut over = Vec::new();
    for (stem, entry, _) in layout::STAGES {
        let src = layout::stage_source(stem).unwrap();
        let used = reflect::bindings(&src, entry).unwrap();
        let n = reflect::storage_count(&used);
        eprintln!(
            "{stem:>14}: {n:>2} storage buffers, {} of them only read",
            reflect::read_only_uses(&used)
        );
        // The uniform is binding 0 and every stage reads it.
        assert!(
            used.first().is_some_and(|b| b.binding == 0 && b.uniform),
            "{stem}: no Params"
        );
        assert!(
            used.iter()
                .all(|b| b.binding <= layout::STAGE_STORAGE_BUFFERS),
            "{stem}: a binding beyond common.wgsl's"
        );
        if n > GL_STORAGE_BUFFERS {
            over.push(format!("{stem}: {n}"));
        }
    }
    assert!(
        over.is_empty(),
        "stages above GL's 16 storage buffers: {over:?}"
    );
    let (stage, fused) = layout::storage_needs().unwrap();
    eprintln!("an adapter needs {stage}; the fused dispatches use up to {fused}");
    assert!(stage <= GL_STORAGE_BUFFERS);
}
