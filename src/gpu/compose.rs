//! The shaders composed from their modules by naga_oil. The library in
//! `shaders/lib/` (the parameters, the buffers, the kernel, the EOS, the
//! grid and its neighbour runs, particle geometry) and every stage file are
//! modules (`#define_import_path`); each file `#import`s the items it uses
//! by name, so what a stage reads is written at its top. A pipeline's shader
//! is a stage file itself, or a short entry point made here that imports
//! the parts it runs ([`super::layout::stage_source`],
//! [`super::layout::fused_source`]). The result is written back as WGSL,
//! which the pipelines' reflection ([`super::reflect`]) and wgpu read.
//! naga_oil renames imported items (`pos` becomes `pos` plus the module's
//! encoded path); [`item`] gives an item's name in the composed shader.

use crate::error::{Error, Result};
use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, NagaModuleDescriptor, ShaderDefValue, ShaderLanguage,
    ShaderType,
};
use std::collections::HashMap;
use std::sync::{LazyLock, Mutex};

/// The library modules, each after those it imports: `(module, source)`,
/// imported as `rbc::<module>`.
pub const LIBRARY: [(&str, &str); 6] = [
    ("params", include_str!("../../shaders/lib/params.wgsl")),
    ("buffers", include_str!("../../shaders/lib/buffers.wgsl")),
    ("kernel", include_str!("../../shaders/lib/kernel.wgsl")),
    ("eos", include_str!("../../shaders/lib/eos.wgsl")),
    ("grid", include_str!("../../shaders/lib/grid.wgsl")),
    (
        "particles",
        include_str!("../../shaders/lib/particles.wgsl"),
    ),
];

/// The module path of stage file `file` (`rbc::stage::<file>`).
pub fn stage_module(file: &str) -> String {
    format!("rbc::stage::{file}")
}

/// The name item `name` of module `module` (`rbc::params`, ...) has in a
/// composed shader.
pub fn item(module: &str, name: &str) -> String {
    Composer::decorated_name(Some(module), name)
}

/// The composer, with the library and every stage file added (once a process).
static COMPOSER: LazyLock<Mutex<std::result::Result<Composer, String>>> =
    LazyLock::new(|| Mutex::new(composer()));

/// Composed shaders by their top-level source (once a process).
static COMPOSED: LazyLock<Mutex<HashMap<String, String>>> = LazyLock::new(Default::default);

fn composer() -> std::result::Result<Composer, String> {
    // Capabilities beyond WebGPU's base (subgroups) are the device's to
    // refuse; the composer accepts every one.
    let mut c = Composer::default().with_capabilities(naga::valid::Capabilities::all());
    let mut files: Vec<(&str, &str)> = Vec::new();
    for (_, file, src) in super::layout::STAGES {
        if !files.iter().any(|f| f.0 == file) {
            files.push((file, src));
        }
    }
    let library = LIBRARY
        .iter()
        .map(|(m, s)| (format!("shaders/lib/{m}.wgsl"), *s));
    let stages = files.iter().map(|(f, s)| (format!("shaders/{f}.wgsl"), *s));
    for (path, source) in library.chain(stages) {
        let added = c.add_composable_module(ComposableModuleDescriptor {
            source,
            file_path: &path,
            language: ShaderLanguage::Wgsl,
            ..Default::default()
        });
        if let Err(e) = added {
            return Err(e.emit_to_string(&c));
        }
    }
    Ok(c)
}

/// The WGSL of the shader whose top-level source is `top` (a stage file, or
/// an entry point that imports its parts), `path` naming it in errors.
pub fn compose(top: &str, path: &str) -> Result<String> {
    compose_with(top, path, &[])
}

/// As [`compose`], with the shader defs `defs` set (`#ifdef NAME` in the
/// sources).
pub fn compose_with(top: &str, path: &str, defs: &[&str]) -> Result<String> {
    let key = format!("{defs:?}\n{top}");
    if let Some(done) = COMPOSED.lock().expect("cache").get(&key) {
        return Ok(done.clone());
    }
    let bad = |e: String| Error::Backend(format!("composing {path}: {e}"));
    let module = {
        let mut guard = COMPOSER.lock().expect("composer");
        let c = guard.as_mut().map_err(|e| bad(e.clone()))?;
        let made = c.make_naga_module(NagaModuleDescriptor {
            source: top,
            file_path: path,
            shader_type: ShaderType::Wgsl,
            shader_defs: defs
                .iter()
                .map(|d| (d.to_string(), ShaderDefValue::Bool(true)))
                .collect(),
            ..Default::default()
        });
        made.map_err(|e| bad(e.emit_to_string(c)))?
    };
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| bad(format!("{e:?}")))?;
    let wgsl =
        naga::back::wgsl::write_string(&module, &info, naga::back::wgsl::WriterFlags::empty())
            .map_err(|e| bad(e.to_string()))?;
    COMPOSED.lock().expect("cache").insert(key, wgsl.clone());
    Ok(wgsl)
}

/// The library as one plain WGSL source, its directives taken out (what
/// one file would be): for tests that read its declarations by their own
/// names (the structs shared with Rust, the buffers' names).
pub fn library_alone() -> String {
    LIBRARY
        .iter()
        .flat_map(|(_, src)| src.lines())
        .filter(|l| !l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n")
}
