//! Each pipeline's bindings, read from its shader by naga: the buffers its
//! entry point uses, with the access the shader declares. The pipeline's
//! bind group layout is made from this, so a stage binds only what it uses
//! and no binding number is written in two places. (Every array in
//! `shaders/lib/buffers.wgsl` is declared `read_write`, so the layouts are too; a stage
//! that only reads a buffer is counted by [`read_only_uses`].)

use crate::error::{Error, Result};

/// Storage buffers the radix sort's passes bind (`radix_sort.wgsl`).
pub const STORAGE_OF_SORT: u32 = 6;

/// One binding of group 0 that an entry point uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Binding {
    /// `@binding(n)`.
    pub binding: u32,
    /// A uniform (else a storage buffer).
    pub uniform: bool,
    /// Declared read-only in the shader (storage buffers).
    pub read_only: bool,
    /// Written by this entry point.
    pub written: bool,
}

/// The bindings `entry` of the WGSL `source` uses, by binding number.
pub fn bindings(source: &str, entry: &str) -> Result<Vec<Binding>> {
    let bad = |e: String| Error::Backend(format!("shader for {entry}: {e}"));
    let module = naga::front::wgsl::parse_str(source).map_err(|e| bad(e.emit_to_string(source)))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| bad(format!("{e:?}")))?;
    let index = module
        .entry_points
        .iter()
        .position(|e| e.name == entry)
        .ok_or_else(|| bad("no such entry point".into()))?;
    let uses = info.get_entry_point(index);
    let mut out: Vec<Binding> = module
        .global_variables
        .iter()
        .filter(|(h, _)| !uses[*h].is_empty())
        .filter_map(|(h, var)| {
            let rb = var.binding.as_ref()?;
            let (uniform, read_only) = match var.space {
                naga::AddressSpace::Uniform => (true, true),
                naga::AddressSpace::Storage { access } => {
                    (false, !access.contains(naga::StorageAccess::STORE))
                }
                _ => return None,
            };
            Some(Binding {
                binding: rb.binding,
                uniform,
                read_only,
                written: uses[h].contains(naga::valid::GlobalUse::WRITE),
            })
        })
        .collect();
    out.sort_by_key(|b| b.binding);
    Ok(out)
}

/// The bindings any of `entries` uses (one layout shared by several entry
/// points of a module): by binding number, written where any writes it.
pub fn union_of(source: &str, entries: &[&str]) -> Result<Vec<Binding>> {
    let mut out: Vec<Binding> = Vec::new();
    for entry in entries {
        for b in bindings(source, entry)? {
            match out.iter_mut().find(|o| o.binding == b.binding) {
                Some(o) => o.written |= b.written,
                None => out.push(b),
            }
        }
    }
    out.sort_by_key(|b| b.binding);
    Ok(out)
}

/// Storage buffers the entry point only reads.
pub fn read_only_uses(bindings: &[Binding]) -> u32 {
    bindings.iter().filter(|b| !b.uniform && !b.written).count() as u32
}

/// Storage buffers among `bindings`.
pub fn storage_count(bindings: &[Binding]) -> u32 {
    bindings.iter().filter(|b| !b.uniform).count() as u32
}

/// The layout entries of `bindings`.
pub fn layout_entries(bindings: &[Binding]) -> Vec<wgpu::BindGroupLayoutEntry> {
    bindings
        .iter()
        .map(|b| wgpu::BindGroupLayoutEntry {
            binding: b.binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: if b.uniform {
                    wgpu::BufferBindingType::Uniform
                } else {
                    wgpu::BufferBindingType::Storage {
                        read_only: b.read_only,
                    }
                },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect()
}
