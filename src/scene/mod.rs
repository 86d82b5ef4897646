//! Scene files: the TOML schema, `--set` overrides, validation, and the
//! resolved [`Scene`] every backend runs from.
//!
//! All lengths are in `a` (the cell radius), velocities in the scene's
//! velocity scale `U`, densities in `ρ0` (docs/physics.md §1). Membrane moduli may
//! be given as the paper's groups (`[membrane]`) or in SI (`[si]`).

pub mod seed;
pub mod suspension;
pub mod walls;

use crate::error::{Error, Result};
use crate::physics;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The scene file as written: every key named, unknown keys rejected.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Scene name, used in outputs.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The box.
    pub domain: Domain,
    /// Particle spacing and smoothing length.
    pub resolution: Resolution,
    /// Fluid properties.
    pub fluid: Fluid,
    /// What drives the flow, and how it starts.
    pub flow: Flow,
    /// Wall particles.
    #[serde(default)]
    pub walls: Walls,
    /// Membrane groups `G`, `EB`, `C` (paper eqs. 3.1-3.3).
    pub membrane: Option<Membrane>,
    /// Membrane and fluid in SI units, converted to the groups on load.
    pub si: Option<Si>,
    /// Red blood cells.
    #[serde(default)]
    pub cell: Vec<CellSpec>,
    /// Many cells at a hematocrit, placed at random into `cell`
    /// ([`suspension::Suspension`]).
    #[serde(default)]
    pub suspension: Option<suspension::Suspension>,
    /// Run length and time step.
    pub run: Run,
    /// What the run measures beyond the defaults: cross-sections.
    #[serde(default)]
    pub observe: Observe,
}

/// `[observe]`: cross-sections through which the flux, the cells' flux and
/// the cells crossing are measured (`crate::run::sections`).
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Observe {
    /// The sections.
    #[serde(default)]
    pub section: Vec<Section>,
    /// Two sections' names whose shares of the flow and of the cells are
    /// compared (the daughters of a bifurcation), the first the branch
    /// the shares are of.
    pub split: Option<[String; 2]>,
    /// The section across the parent vessel of the split: its open width
    /// and discharge hematocrit set the phase-separation law the split is
    /// compared with (Pries et al. 1990).
    pub parent: Option<String>,
}

/// A cross-section: a line segment, in `a`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Its name (the `section_<name>_*` columns of `metrics.csv`).
    pub name: String,
    /// One end.
    pub from: [f64; 2],
    /// The other end; the flux counts along the direction turned clockwise
    /// (a segment drawn upwards counts flow along `+x`).
    pub to: [f64; 2],
}

/// The box of fluid.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Extent along `x` (flow direction), in `a`.
    pub length: f64,
    /// Extent along `y`: the fluid gap between the walls, in `a`.
    pub height: f64,
    /// Periodic in `x` (else side walls close the box).
    #[serde(default = "yes")]
    pub periodic_x: bool,
    /// Periodic in `y` (no top/bottom walls; Taylor-Green).
    #[serde(default)]
    pub periodic_y: bool,
}

/// Lattice spacing and smoothing length.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    /// Lattice spacing `dx`, in `a`.
    pub dx: f64,
    /// Smoothing length over spacing, `h/dx`.
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
    /// Iterations of relaxing the seeded fluid toward uniform density before
    /// t = 0, membrane nodes and walls held (0: the paper's lattice as seeded).
    #[serde(default)]
    pub relax_steps: u32,
    /// Evaluations (two a step) between neighbour-grid sorts: 1 sorts before
    /// each; an even `K` sorts before the first evaluation of every `K/2`-th
    /// step, on cells widened by a skin the particles do not cross in between
    /// (checked at every evaluation). Unset: each backend's fastest as
    /// measured ([`Scene::sort_every`]).
    #[serde(default)]
    pub sort_every: Option<u32>,
}

/// Fluid properties.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Rest density `ρ0`.
    #[serde(default = "one")]
    pub density: f64,
    /// Plasma dynamic viscosity `μ` (reduced). Give this or `reynolds`.
    pub viscosity: Option<f64>,
    /// Reynolds number `ρ0 U a / μ`; sets `μ`. Give this or `viscosity`.
    pub reynolds: Option<f64>,
    /// Cytoplasm over plasma viscosity.
    #[serde(default = "one")]
    pub viscosity_ratio: f64,
    /// Allowed density variation `δ` for the sound-speed rule.
    #[serde(default = "default_delta")]
    pub delta: f64,
    /// Sound speed; overrides the rule when given.
    pub sound_speed: Option<f64>,
    /// Monaghan's artificial-stress coefficient `ε` (0 switches it off).
    #[serde(default = "default_epsilon")]
    pub artificial_stress: f64,
    /// Artificial-stress coefficient for positive pressures, `R_i = ε₊ p_i/ρ_i²`
    /// where `p_i > 0` (Gray, Monaghan & Swift 2001); 0, the paper's scheme,
    /// applies the correction to tension only. Unset: 0, but
    /// [`DELTA_SPH_EPSILON_POSITIVE`] in δ-SPH with cells, whose diffusion
    /// otherwise lets cytoplasm through the membrane (read it by
    /// [`Scene::epsilon_positive`]).
    pub artificial_stress_positive: Option<f64>,
    /// Background pressure added to the EOS (0: the paper's scheme). Any
    /// sign: a negative one lowers the mean pressure level, which an
    /// incompressible flow does not see but the SPH pair sums do.
    #[serde(default)]
    pub background_pressure: f64,
    /// Particle shifting's coefficient `A`, `δr = -A h U Δt ∇C` (stage
    /// `shift`; Sun et al.'s δ+SPH uses 4). 0, the paper's scheme, is off.
    #[serde(default)]
    pub shifting: f64,
    /// With shifting, also correct each shifted particle's velocity to its
    /// new place, `δv = (δr·∇)v` (the Taylor expansion of Xu et al. 2009 and
    /// Lind et al. 2012), with a gradient exact for linear fields. Off by
    /// default: particles then carry their velocity unchanged.
    #[serde(default)]
    pub shift_velocity: bool,
    /// Sun et al. (2017)'s tensile-instability control: where a particle's
    /// pressure is negative, its side of the pressure pair takes `p_j - p_i`
    /// in place of `p_i + p_j` (a gradient that a uniform tension does not
    /// clump), and Monaghan's artificial stress for tension is off. The
    /// paper's and δ-SPH's pressure form only. Off by default.
    #[serde(default)]
    pub tensile_control: bool,
    /// Whether shifting moves a fluid particle with a membrane node within
    /// `2h` (true, Lind et al.'s shift everywhere, the default); false
    /// leaves those particles where their velocity takes them, as a free
    /// surface's are left by Sun et al., since the concentration the shift
    /// follows is not even across a membrane of nodes.
    #[serde(default = "yes")]
    pub shift_near_membrane: bool,
    /// Ring neighbours on each side of a membrane node that exert no SPH
    /// pressure on it (0, 1 or 2): a spring already sets their spacing, and
    /// their pairwise pressure would pre-stretch the membrane (docs/architecture.md).
    /// 0 is the paper's model taken literally.
    #[serde(default = "default_bond_exclusion")]
    pub bond_exclusion: u32,
    /// Form of the viscous pair force: Morris et al. (1997), the paper's
    /// eq. 2.15, or a central form that conserves angular momentum.
    #[serde(default)]
    pub viscosity_form: ViscosityForm,
    /// The SPH scheme: the paper's, or the transport-velocity formulation
    /// beside it (docs/schemes.md).
    #[serde(default)]
    pub scheme: Scheme,
    /// The transport velocity's background pressure `p_b` (unset: `ρ0 c²`,
    /// Adami, Hu & Adams 2013). Only with the schemes that have one.
    pub transport_pressure: Option<f64>,
    /// The background push's smoothing length over `h` (unset: 0.75 in the
    /// EDAC scheme, a narrower kernel after Zhang, Hu & Adams's 2017
    /// generalised transport velocity; 1 in the transport-velocity scheme,
    /// Adami, Hu & Adams 2013). In (0, 1]. Only with the schemes that have
    /// a transport velocity (docs/schemes.md).
    pub transport_kernel: Option<f64>,
    /// The volumes that weigh the background push's pairs (unset: `rest`,
    /// `m/ρ0`, in the EDAC scheme; `summed`, `m/ρ`, Adami, Hu & Adams's,
    /// in the transport-velocity scheme). Only with the schemes that have a
    /// transport velocity (docs/schemes.md, "The push's volumes").
    pub transport_volume: Option<TransportVolume>,
    /// EDAC's pressure diffusion `α`, `ν_p = α h c / 8` (Ramachandran &
    /// Puri 2019 use 0.5). Only with `scheme = "edac"`.
    pub pressure_diffusion: Option<f64>,
    /// Whether EDAC's pressure diffusion acts between particles of unlike
    /// kinds too (true: Ramachandran & Puri's, over every neighbour);
    /// false (unset) keeps it within plasma, within cytoplasm, within the
    /// membrane and between fluid and walls, so that it does not carry a
    /// cell's pressure excess across its membrane (docs/schemes.md).
    /// Only with `scheme = "edac"`.
    pub pressure_diffusion_across: Option<bool>,
    /// The time `τ` over which EDAC pulls the cytoplasm's pressure to the
    /// linear EOS of its summed density, `ṗ += (c² (ρ - ρ0) - p)/τ`, so
    /// that a cell's area holds (unset: no pull; EDAC's pressure alone
    /// lets a cell's cytoplasm compress, docs/schemes.md). Positive. Only
    /// with `scheme = "edac"`.
    pub edac_relaxation: Option<f64>,
    /// δ-SPH's density diffusion `δ`, `δ h c` its diffusivity (unset: 0.1,
    /// Marrone et al. 2011). Only with `scheme = "delta-sph"`.
    pub density_diffusion: Option<f64>,
}

/// δ-SPH's positive-pressure artificial stress `ε₊` where the scene sets
/// none: its density diffusion drains the compression of a particle pressed
/// against the membrane into its own kind, so without a repulsion of its own
/// cytoplasm leaks (4 particles on the default shear scene, none with it;
/// docs/schemes.md, "δ-SPH"); 0.2, what the paper's contraction scenes set.
/// Only in scenes with cells: a fluid alone has no membrane to hold.
pub const DELTA_SPH_EPSILON_POSITIVE: f64 = 0.2;

/// The volumes `V` in the background push's pair weight `V_i² + V_j²`
/// (`fluid.transport_volume`, stage `transport`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TransportVolume {
    /// `m/ρ0`: the push is then `-(2 p_b V0²/m) Σ_j ∇W_ij`, down the
    /// gradient of the particles' number density, smooth gradients too, as
    /// in the Fickian shifting of Lind et al. (2012), whose concentration
    /// sums fixed volumes.
    Rest,
    /// `m/ρ`, with `ρ` the summed density (Adami, Hu & Adams 2013): it evens
    /// the particles out locally, but a smooth gradient of their number
    /// density cancels out of the push at first order, so a slow
    /// compression stays where nothing else (an EOS) undoes it.
    Summed,
}

/// The SPH scheme (`fluid.scheme`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// The paper's: particles move with their velocity, pressure
    /// `p_i/ρ_i² + p_j/ρ_j²` with Monaghan's artificial stress.
    #[default]
    Paper,
    /// Adami, Hu & Adams (2013): fluid particles move with a transport
    /// velocity that a background pressure keeps the arrangement even with,
    /// and the momentum equation carries the stress of that difference
    /// (stages `transport` and `pressure`). Membrane nodes and walls move
    /// with their own velocity.
    TransportVelocity,
    /// Ramachandran & Puri (2019): the transport velocity above, with the
    /// pressure evolved by the entropically damped artificial
    /// compressibility equation `dp/dt = -ρ c² ∇·v + ν_p ∇²p` (stage `edac`)
    /// instead of the EOS, and the neighbourhood's mean pressure taken out
    /// of the pressure gradient (Basa, Quinlan & Lastiwka 2009).
    Edac,
    /// δ-SPH (Antuono et al. 2010; Marrone et al. 2011): the paper's step
    /// with the density evolved by the continuity equation and a diffusive
    /// term (stage `continuity`) instead of summed; with `fluid.shifting`,
    /// Sun et al. (2017)'s δ+-SPH.
    DeltaSph,
}

impl Scheme {
    /// Whether the fluid moves with a transport velocity.
    pub fn transports(self) -> bool {
        matches!(self, Scheme::TransportVelocity | Scheme::Edac)
    }
}

/// The viscous pair force (stage `viscosity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ViscosityForm {
    /// `∝ (r_ij·∇W) v_ij / r²` (Morris et al. 1997; eq. 2.15): along `v_ij`.
    #[default]
    Morris,
    /// `∝ (d+2) (v_ij·r_ij) ∇W / r²` (Monaghan 1997, Cleary 1998): along
    /// `r_ij`, so pairs exert no torque; the same `∇²v` for incompressible flow.
    Central,
}

/// What drives the flow and its initial state.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Flow {
    /// Walls at `drift ± k H / 2`; starts from the linear profile. `U = k a`.
    Shear {
        /// Shear rate `k`.
        #[serde(default = "one")]
        shear_rate: f64,
        /// A uniform velocity added to the whole flow, walls included: a
        /// Galilean shift, so the physics is unchanged and any change in the
        /// results is the discretisation's (its absolute velocities grow).
        #[serde(default)]
        drift: f64,
    },
    /// Pressure-driven channel: body force for mean velocity `U_m` in plane
    /// Poiseuille flow, starting from the parabolic profile. `U = U_m`.
    Channel {
        /// Mean velocity `U_m`.
        #[serde(default = "one")]
        mean_velocity: f64,
    },
    /// Poiseuille start-up from rest under body force `F` (Morris et al. 1997).
    Poiseuille {
        /// Body force per unit mass along `x`.
        body_force: f64,
    },
    /// Couette start-up: the top wall moves at `V0` from `t = 0`.
    Couette {
        /// Top-wall speed `V0`.
        wall_velocity: f64,
    },
    /// Taylor-Green vortex in the periodic unit square.
    TaylorGreen {
        /// Initial velocity amplitude `U`.
        #[serde(default = "one")]
        amplitude: f64,
    },
    /// Fluid at rest in a box under gravity `g` along `-y` (closed unless
    /// `periodic_x`); `velocity_scale` is the `U` that sets `E_S = μU/G` for cells.
    Rest {
        /// Gravity magnitude.
        #[serde(default)]
        gravity: f64,
        /// Velocity scale `U` for the membrane groups.
        #[serde(default = "one")]
        velocity_scale: f64,
    },
}

/// Wall particles.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Walls {
    /// Layers of wall particles; default `ceil(2h/dx)`.
    pub layers: Option<u32>,
    /// Extra solid rectangles inside the box, e.g. a contraction.
    #[serde(default)]
    pub block: Vec<Block>,
    /// Solid polygons inside the box ([`walls::Polygon`]).
    #[serde(default)]
    pub polygon: Vec<walls::Polygon>,
    /// A PNG laid over the fluid box, dark pixels solid (the path relative
    /// to the scene file); its pixels `pixel` a wide, so that it covers
    /// `domain.length × domain.height` exactly.
    pub mask: Option<String>,
    /// The mask's pixel size, in `a`.
    pub pixel: Option<f64>,
}

/// An axis-aligned solid rectangle `[x0, x1] × [y0, y1]` in `a`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// Left edge.
    pub x0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y0: f64,
    /// Top edge.
    pub y1: f64,
}

/// The paper's membrane groups (eqs. 3.1-3.3).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Membrane {
    /// `G = μ U / E_S`.
    #[serde(rename = "G")]
    pub g: f64,
    /// `Ê_B = E_B / (a² E_S)`.
    #[serde(rename = "EB")]
    pub eb: f64,
    /// `C = E_D / E_S`.
    #[serde(rename = "C")]
    pub c: f64,
}

/// Physiological values in SI, converted to `G`, `Ê_B`, `C` on load.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Si {
    /// Cell radius `a` (m).
    pub radius: f64,
    /// Plasma viscosity (Pa·s).
    pub viscosity: f64,
    /// Membrane shear modulus `E_S` (N/m).
    pub shear_modulus: f64,
    /// Dilatation modulus `E_D` (N/m).
    pub dilatation_modulus: f64,
    /// Bending modulus `E_B` (N·m).
    pub bending_modulus: f64,
    /// Velocity scale `U` (m/s): `k a` in shear, `U_m` in a channel.
    pub velocity: f64,
}

/// Rest shape of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// Evans-Fung biconcave contour (eq. 2.5).
    Biconcave,
    /// Circle of radius `radius`.
    Circle,
    /// Ellipse with semi-axes `radius` and `radius · aspect`.
    Ellipse,
}

/// One red blood cell.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    /// Centre position `[x, y]` in `a`.
    pub center: [f64; 2],
    /// Orientation of the long axis from `x`, degrees.
    #[serde(default)]
    pub angle_deg: f64,
    /// Number of membrane nodes `N`.
    #[serde(default = "default_nodes")]
    pub nodes: u32,
    /// Rest shape.
    #[serde(default = "default_shape")]
    pub shape: Shape,
    /// Semi-major axis in `a`.
    #[serde(default = "one")]
    pub radius: f64,
    /// Minor over major semi-axis for `shape = "ellipse"`.
    #[serde(default = "default_aspect")]
    pub aspect: f64,
    /// Multiplies the bending modulus of this cell (stiff-cell studies).
    #[serde(default = "one")]
    pub stiffness_scale: f64,
    /// Multiplies the shear modulus `E_S` of this cell (stiff-cell studies).
    #[serde(default = "one")]
    pub shear_scale: f64,
}

/// Run control.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// End time, in `a/U`.
    pub until: f64,
    /// Fixed time step; default is the smallest active limit times `dt_safety`.
    pub dt: Option<f64>,
    /// Factor on the smallest Δt limit.
    #[serde(default = "one")]
    pub dt_safety: f64,
    /// Observation interval (metrics rows), in `a/U`; default `until / 200`.
    pub observe_every: Option<f64>,
}

/// The most lattice sites a scene may have (about 3 GB of state on the GPU).
pub const MAX_SITES: f64 = 1e8;

fn yes() -> bool {
    true
}

pub(crate) fn one() -> f64 {
    1.0
}

fn default_h_over_dx() -> f64 {
    1.2
}
fn default_delta() -> f64 {
    0.01
}
fn default_epsilon() -> f64 {
    0.2
}
fn default_bond_exclusion() -> u32 {
    1
}
fn default_nodes() -> u32 {
    96
}
fn default_shape() -> Shape {
    Shape::Biconcave
}
fn default_aspect() -> f64 {
    0.5
}

/// A validated scene with every derived quantity resolved.
#[derive(Debug, Clone, Serialize)]
pub struct Scene {
    /// Where it came from (for messages).
    pub source: String,
    /// The file's text, as read (checkpoints carry it).
    #[serde(skip)]
    pub text: String,
    /// The `--set` overrides applied to it.
    pub overrides: Vec<String>,
    /// The file as parsed (after overrides).
    pub file: SceneFile,
    /// Smoothing length `h`.
    pub h: f64,
    /// Particle mass `ρ0 dx²` (per unit depth).
    pub mass: f64,
    /// Membrane node mass `ρ0 dx l0` (`l0` the mean node spacing): the ring
    /// then carries the line density of one lattice row whatever `l0/dx` is.
    pub membrane_mass: f64,
    /// Plasma viscosity `μ`.
    pub mu_plasma: f64,
    /// Cytoplasm viscosity.
    pub mu_cytoplasm: f64,
    /// Sound speed `c`.
    pub sound_speed: f64,
    /// Body force per unit mass.
    pub body_force: [f64; 2],
    /// Bottom and top wall velocities along `x`.
    pub wall_velocity: [f64; 2],
    /// Velocity scale `U` of the scene.
    pub velocity_scale: f64,
    /// Largest speed expected (sound-speed rule, acoustic limit).
    pub velocity_max: f64,
    /// Wall layers.
    pub wall_layers: u32,
    /// Membrane moduli `(E_S, E_D, E_B)` in reduced units, when there are cells.
    pub moduli: Option<Moduli>,
    /// Where the solid is inside the box (blocks, polygons, the mask).
    #[serde(skip)]
    pub solid: walls::Solid,
    /// The box's lattice sites open or solid, where the walls are drawn (a
    /// mask or polygons).
    #[serde(skip)]
    pub raster: Option<walls::Raster>,
    /// The channel's walls `[y0, y1]` that the exact flows are taken
    /// between: `[0, height]`, or a drawn straight channel's; `None` where
    /// drawn walls make no straight channel.
    pub gap: Option<[f64; 2]>,
}

/// Membrane moduli in reduced units (docs/physics.md §1).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Moduli {
    /// `G`.
    pub g: f64,
    /// `Ê_B`.
    pub eb_hat: f64,
    /// `C`.
    pub c: f64,
    /// Shear modulus `E_S = μ U / G`.
    pub es: f64,
    /// Bending modulus `E_B = Ê_B a² E_S`.
    pub eb: f64,
}

impl Scene {
    /// `resolution.sort_every` where the scene gives it.
    pub fn sort_every_set(&self) -> Option<u32> {
        self.file.resolution.sort_every
    }

    /// Read, override and validate a scene file.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Scene> {
        let source = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: source.clone(),
            reason: e.to_string(),
        })?;
        Scene::from_str(&text, &source, overrides)
    }

    /// Parse from text; `source` names the file in messages.
    pub fn from_str(text: &str, source: &str, overrides: &[String]) -> Result<Scene> {
        let mut value: toml::Value = toml::from_str(text).map_err(|e| Error::Scene {
            file: source.to_string(),
            key: String::from("(syntax)"),
            reason: one_line(&toml_syntax_message(&e)),
        })?;
        for ov in overrides {
            apply_override(&mut value, ov).map_err(|(key, reason)| Error::Scene {
                file: source.to_string(),
                key,
                reason,
            })?;
        }
        let flow = value.get("flow").cloned();
        let file: SceneFile = serde_path_to_error::deserialize(value).map_err(|e| {
            let reason = e.inner().message().to_string();
            let key = match e.path().to_string() {
                k if k == "." => "(top level)".into(),
                k if k == "flow" => flow_key(flow.as_ref(), &reason).unwrap_or(k),
                k => k,
            };
            Error::Scene {
                file: source.to_string(),
                key,
                reason: one_line(&reason),
            }
        })?;
        let mut scene = Scene::resolve(file, source)?;
        scene.text = text.to_string();
        scene.overrides = overrides.to_vec();
        Ok(scene)
    }

    fn resolve(file: SceneFile, source: &str) -> Result<Scene> {
        let bad = |key: &str, reason: String| Error::Scene {
            file: source.to_string(),
            key: key.to_string(),
            reason,
        };
        check_resolution(&file, &bad)?;
        let h = file.resolution.h_over_dx * file.resolution.dx;
        let solid = walls::Solid::new(&file, source)?;
        let raster = solid.drawn().then(|| walls::Raster::new(&file, &solid));
        if let Some(r) = &raster {
            walls::check(r, h, &bad)?;
        }
        let gap = match &raster {
            None => Some([0.0, file.domain.height]),
            Some(r) => r.straight_gap(),
        };
        let file = suspension::place(file, source, &solid, raster.as_ref())?;
        let (r, f) = (&file.resolution, &file.fluid);
        check_fluid(f, &bad)?;
        let walls_needed = !file.domain.periodic_x || !file.domain.periodic_y;
        let wall_layers = check_walls(&file, h, walls_needed, &bad)?;
        let rho0 = f.density;
        let velocity_scale = flow_scale(&file, solid.drawn(), &bad)?;
        let mu_plasma = plasma_viscosity(f, velocity_scale, &bad)?;
        let (body_force, wall_velocity, velocity_max) =
            drive(&file, raster.as_ref(), mu_plasma / rho0, &bad)?;
        let velocity_scale = if velocity_scale == 0.0 {
            velocity_max
        } else {
            velocity_scale
        };
        let velocity_max = if matches!(file.flow, Flow::Rest { .. }) {
            0.0
        } else {
            velocity_max
        };
        let moduli = moduli(&file, mu_plasma, velocity_scale, &bad)?;
        let sound_speed = sound_speed(&file, (velocity_max, mu_plasma), body_force, &moduli, &bad)?;
        check_run(&file, &bad)?;
        check_observe(&file.observe, &bad)?;
        let scene = Scene {
            source: source.to_string(),
            text: String::new(),
            overrides: Vec::new(),
            h,
            mass: rho0 * r.dx * r.dx,
            membrane_mass: rho0 * r.dx * r.dx,
            mu_plasma,
            mu_cytoplasm: mu_plasma * f.viscosity_ratio,
            sound_speed,
            body_force,
            wall_velocity,
            velocity_scale,
            velocity_max,
            wall_layers: if walls_needed { wall_layers } else { 0 },
            moduli,
            file,
            solid,
            raster,
            gap,
        };
        seed::check_cells(&scene)?;
        let mut scene = scene;
        let (per, nodes) = scene.file.cell.iter().fold((0.0, 0.0), |(p, n), c| {
            (
                p + seed::perimeter_area(&seed::ring_nodes(c)).0,
                n + c.nodes as f64,
            )
        });
        if nodes > 0.0 {
            scene.membrane_mass = rho0 * scene.dx() * per / nodes;
        }
        Ok(scene)
    }

    /// `ε₊`: the scene's, else the scheme's default where the scene has
    /// cells ([`DELTA_SPH_EPSILON_POSITIVE`] in δ-SPH), else 0.
    pub fn epsilon_positive(&self) -> f64 {
        let f = &self.file.fluid;
        let cells = !self.file.cell.is_empty() || self.file.suspension.is_some();
        let default = if f.scheme == Scheme::DeltaSph && cells {
            DELTA_SPH_EPSILON_POSITIVE
        } else {
            0.0
        };
        f.artificial_stress_positive.unwrap_or(default)
    }

    /// Whether the scene has wall particles: the channel's own layers, or
    /// drawn walls.
    pub fn has_walls(&self) -> bool {
        self.wall_layers > 0 || self.solid.drawn()
    }

    /// Mass of a particle of kind `k`.
    pub fn mass_of(&self, k: u32) -> f64 {
        if k == crate::state::Kind::Membrane as u32 {
            self.membrane_mass
        } else {
            self.mass
        }
    }

    /// Total mass of a state.
    pub fn total_mass(&self, s: &crate::state::State) -> f64 {
        s.kind.iter().map(|&k| self.mass_of(k)).sum()
    }

    /// Kinematic plasma viscosity.
    pub fn nu(&self) -> f64 {
        self.mu_plasma / self.file.fluid.density
    }

    /// Lattice spacing.
    pub fn dx(&self) -> f64 {
        self.file.resolution.dx
    }

    /// Observation interval.
    pub fn observe_every(&self) -> f64 {
        self.file
            .run
            .observe_every
            .unwrap_or(self.file.run.until / 200.0)
    }

    /// An error about this scene's key.
    pub fn error(&self, key: &str, reason: String) -> Error {
        Error::Scene {
            file: self.source.clone(),
            key: key.to_string(),
            reason,
        }
    }
}

fn finite_positive(v: f64) -> std::result::Result<(), String> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(format!("{v} must be a positive number"))
    }
}

/// The key inside `[flow]` that an error there is about. serde reads a
/// `type`-tagged table whole before it picks the variant, so its path stops
/// at `flow`; read each field alone beside the tag, and the one that gives
/// the same error is it.
fn flow_key(flow: Option<&toml::Value>, reason: &str) -> Option<String> {
    let table = flow?.as_table()?;
    let tag = table.get("type")?;
    table
        .iter()
        .filter(|(k, _)| *k != "type")
        .find_map(|(k, v)| {
            let mut one = toml::value::Table::new();
            one.insert("type".into(), tag.clone());
            one.insert(k.clone(), v.clone());
            match toml::Value::Table(one).try_into::<Flow>() {
                Err(e) if e.message() == reason => Some(format!("flow.{k}")),
                _ => None,
            }
        })
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn toml_syntax_message(e: &toml::de::Error) -> String {
    // toml's Display shows a multi-line snippet; keep the message and line.
    match e.span() {
        Some(_) => {
            let full = e.to_string();
            let line = full
                .lines()
                .next()
                .unwrap_or("")
                .trim_start_matches("TOML parse error at ")
                .to_string();
            format!("{} ({line})", e.message())
        }
        None => e.message().to_string(),
    }
}

/// Apply `key=value` to the parsed TOML. Dotted keys reach into tables;
/// a number segment indexes an array (`cell.0.center=[4,2]`). The value is
/// read as TOML (`1e-3`, `true`, `[1,2]`, `"text"`), else taken as a string.
fn apply_override(root: &mut toml::Value, ov: &str) -> std::result::Result<(), (String, String)> {
    let (key, raw) = ov.split_once('=').ok_or_else(|| {
        (
            ov.to_string(),
            "an override must read key=value".to_string(),
        )
    })?;
    let key = key.trim();
    let raw = raw.trim();
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(raw.into())),
        Err(_) => toml::Value::String(raw.to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err((key.to_string(), "empty key segment".into()));
    }
    let mut cur = root;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let idx: usize = part.parse().map_err(|_| {
                    (
                        key.to_string(),
                        format!("`{part}` indexes an array; use a number"),
                    )
                })?;
                let len = a.len();
                let slot = a.get_mut(idx).ok_or_else(|| {
                    (
                        key.to_string(),
                        format!("index {idx} is past the {len} entries"),
                    )
                })?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => {
                return Err((
                    key.to_string(),
                    "reaches into a value that is not a table".into(),
                ))
            }
        };
    }
    Ok(())
}

/// How `resolve` names a bad key: the error for the scene's file.
type Bad<'a> = &'a dyn Fn(&str, String) -> Error;

/// `resolution.sort_every` where a scene gives it (unset, each backend's
/// Plan chooses it: `plan::cpu_sort_every`, `plan::gpu_sort_every`).
fn check_sort_every(k: u32) -> std::result::Result<(), String> {
    if !(1..=1000).contains(&k) {
        return Err(format!("{k} is outside 1-1000 evaluations"));
    }
    if k > 1 && k % 2 == 1 {
        return Err(format!(
            "{k} is odd: the grid is sorted before a step's first evaluation, so it is 1 or even"
        ));
    }
    Ok(())
}

/// `[resolution]` and `[domain]`: spacing, kernel, sorting, and a box a
/// whole number of spacings long that the neighbour grid can cover.
fn check_resolution(file: &SceneFile, bad: Bad) -> Result<()> {
    let (d, r) = (&file.domain, &file.resolution);
    finite_positive(r.dx).map_err(|m| bad("resolution.dx", m))?;
    if !(0.8..=2.0).contains(&r.h_over_dx) {
        return Err(bad(
            "resolution.h_over_dx",
            format!("{} is outside the sane range 0.8-2.0", r.h_over_dx),
        ));
    }
    if let Some(k) = r.sort_every {
        check_sort_every(k).map_err(|m| bad("resolution.sort_every", m))?;
    }
    if r.relax_steps > 100_000 {
        return Err(bad(
            "resolution.relax_steps",
            format!("{} is more than 100000 iterations", r.relax_steps),
        ));
    }
    finite_positive(d.length).map_err(|m| bad("domain.length", m))?;
    finite_positive(d.height).map_err(|m| bad("domain.height", m))?;
    let h = r.h_over_dx * r.dx;
    let sites = (d.length / r.dx) * (d.height / r.dx);
    if sites > MAX_SITES {
        return Err(bad(
            "resolution.dx",
            format!("{} gives {sites:.3e} lattice sites, more than the {MAX_SITES:.0e} this tool handles", r.dx),
        ));
    }
    for (key, len, periodic) in [
        ("domain.length", d.length, d.periodic_x),
        ("domain.height", d.height, d.periodic_y),
    ] {
        let n = len / r.dx;
        if (n - n.round()).abs() > 1e-6 * n.max(1.0) {
            return Err(bad(
                key,
                format!("{len} is not a whole number of dx = {} ({n:.4} dx)", r.dx),
            ));
        }
        // The neighbour grid needs at least 3 cells of side 2h across a
        // periodic direction for minimum-image distances to be unique.
        if periodic && len < 3.0 * 2.0 * h {
            return Err(bad(
                key,
                format!(
                    "{len} is smaller than 3 kernel supports (6h = {:.4})",
                    6.0 * h
                ),
            ));
        }
        if len < 2.0 * h {
            return Err(bad(
                key,
                format!("{len} is smaller than the kernel support 2h"),
            ));
        }
    }
    Ok(())
}

/// `[fluid]`: each knob in its range.
fn check_fluid(f: &Fluid, bad: Bad) -> Result<()> {
    finite_positive(f.density).map_err(|m| bad("fluid.density", m))?;
    if !(f.delta > 0.0 && f.delta <= 0.1) {
        return Err(bad(
            "fluid.delta",
            format!("{} is outside (0, 0.1]", f.delta),
        ));
    }
    if f.bond_exclusion > 2 {
        return Err(bad(
            "fluid.bond_exclusion",
            format!("{} is not 0, 1 or 2", f.bond_exclusion),
        ));
    }
    if !(f.artificial_stress >= 0.0 && f.artificial_stress < 1.0) {
        return Err(bad(
            "fluid.artificial_stress",
            format!("{} is outside [0, 1)", f.artificial_stress),
        ));
    }
    if let Some(eps) = f.artificial_stress_positive {
        if !(0.0..1.0).contains(&eps) {
            return Err(bad(
                "fluid.artificial_stress_positive",
                format!("{eps} is outside [0, 1)"),
            ));
        }
    }
    if !(f.shifting.is_finite() && f.shifting >= 0.0) {
        return Err(bad(
            "fluid.shifting",
            format!("{} must be >= 0", f.shifting),
        ));
    }
    if f.shift_velocity && f.shifting == 0.0 {
        return Err(bad(
            "fluid.shift_velocity",
            "corrects shifted velocities, so it needs fluid.shifting > 0".to_string(),
        ));
    }
    if !f.background_pressure.is_finite() {
        return Err(bad(
            "fluid.background_pressure",
            format!("{} must be a finite number", f.background_pressure),
        ));
    }
    finite_positive(f.viscosity_ratio).map_err(|m| bad("fluid.viscosity_ratio", m))?;
    check_scheme(f, bad)
}

/// `fluid.scheme` and the keys that go with it.
/// What a key of the transport velocity's says without one.
const NEEDS_TRANSPORT: &str =
    "needs a transport velocity; set fluid.scheme = \"transport-velocity\" or \"edac\"";
/// What a key of EDAC's says in another scheme.
const EDAC_ONLY: &str = "is EDAC's; set fluid.scheme = \"edac\"";

fn check_scheme(f: &Fluid, bad: Bad) -> Result<()> {
    let tvf = f.scheme.transports();
    if let Some(pb) = f.transport_pressure {
        if !tvf {
            return Err(bad("fluid.transport_pressure", NEEDS_TRANSPORT.to_string()));
        }
        finite_positive(pb).map_err(|m| bad("fluid.transport_pressure", m))?;
    }
    if let Some(k) = f.transport_kernel {
        if !tvf {
            return Err(bad("fluid.transport_kernel", NEEDS_TRANSPORT.to_string()));
        }
        if !(k.is_finite() && k > 0.0 && k <= 1.0) {
            return Err(bad(
                "fluid.transport_kernel",
                format!("{k} must be in (0, 1]"),
            ));
        }
    }
    if f.transport_volume.is_some() && !tvf {
        return Err(bad("fluid.transport_volume", NEEDS_TRANSPORT.to_string()));
    }
    if f.pressure_diffusion_across.is_some() && f.scheme != Scheme::Edac {
        return Err(bad(
            "fluid.pressure_diffusion_across",
            EDAC_ONLY.to_string(),
        ));
    }
    if let Some(a) = f.pressure_diffusion {
        if f.scheme != Scheme::Edac {
            return Err(bad("fluid.pressure_diffusion", EDAC_ONLY.to_string()));
        }
        if !(a.is_finite() && a >= 0.0) {
            return Err(bad("fluid.pressure_diffusion", format!("{a} must be >= 0")));
        }
    }
    if let Some(tau) = f.edac_relaxation {
        if f.scheme != Scheme::Edac {
            return Err(bad("fluid.edac_relaxation", EDAC_ONLY.to_string()));
        }
        finite_positive(tau).map_err(|m| bad("fluid.edac_relaxation", m))?;
    }
    if let Some(d) = f.density_diffusion {
        if f.scheme != Scheme::DeltaSph {
            return Err(bad(
                "fluid.density_diffusion",
                "is δ-SPH's; set fluid.scheme = \"delta-sph\"".to_string(),
            ));
        }
        if !(d.is_finite() && d >= 0.0) {
            return Err(bad("fluid.density_diffusion", format!("{d} must be >= 0")));
        }
    }
    if !f.shift_near_membrane && f.shifting == 0.0 {
        return Err(bad(
            "fluid.shift_near_membrane",
            "says where shifting acts, so it needs fluid.shifting > 0".to_string(),
        ));
    }
    if f.tensile_control && f.scheme.transports() {
        return Err(bad(
            "fluid.tensile_control",
            "is for the paper's and δ-SPH's pressure form; the transport-velocity schemes have their own".to_string(),
        ));
    }
    if tvf && f.shifting > 0.0 {
        return Err(bad(
            "fluid.shifting",
            "the transport-velocity scheme already moves the fluid off its velocity; set fluid.shifting = 0".to_string(),
        ));
    }
    Ok(())
}

/// Sections named once each (letters, digits, `-` and `_`), of positive
/// length, and a split that names two of them.
fn check_observe(o: &Observe, bad: Bad) -> Result<()> {
    for (k, s) in o.section.iter().enumerate() {
        let key = |f: &str| format!("observe.section[{k}].{f}");
        let named = !s.name.is_empty()
            && s.name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
        if !named {
            return Err(bad(
                &key("name"),
                format!("{:?} must be letters, digits, '-' or '_'", s.name),
            ));
        }
        if o.section[..k].iter().any(|t| t.name == s.name) {
            return Err(bad(&key("name"), format!("{:?} is used twice", s.name)));
        }
        let d = [s.to[0] - s.from[0], s.to[1] - s.from[1]];
        let finite = s.from.iter().chain(&s.to).all(|v| v.is_finite());
        if !(finite && d[0].hypot(d[1]) > 0.0) {
            return Err(bad(
                &key("to"),
                "the section needs two distinct finite ends".into(),
            ));
        }
    }
    if let Some(split) = &o.split {
        for name in split {
            if !o.section.iter().any(|s| &s.name == name) {
                return Err(bad(
                    "observe.split",
                    format!("no section is named {name:?}"),
                ));
            }
        }
        if split[0] == split[1] {
            return Err(bad("observe.split", "needs two different sections".into()));
        }
    }
    if let Some(name) = &o.parent {
        if !o.section.iter().any(|s| &s.name == name) || o.split.is_none() {
            return Err(bad(
                "observe.parent",
                format!("needs observe.split and a section named {name:?}"),
            ));
        }
    }
    Ok(())
}

/// The wall layers (enough to cover the kernel support where there are walls).
fn check_walls(file: &SceneFile, h: f64, walls_needed: bool, bad: Bad) -> Result<u32> {
    let r = &file.resolution;
    let wall_layers = match file.walls.layers {
        Some(n) => n,
        None => (2.0 * h / r.dx - 1e-9).ceil() as u32,
    };
    if walls_needed && (wall_layers as f64) * r.dx < 2.0 * h - 1e-12 {
        return Err(bad(
            "walls.layers",
            format!(
                "{wall_layers} layers ({:.4}) are thinner than the kernel support 2h = {:.4}",
                wall_layers as f64 * r.dx,
                2.0 * h
            ),
        ));
    }
    for (i, b) in file.walls.block.iter().enumerate() {
        if !(b.x1 > b.x0 && b.y1 > b.y0) {
            return Err(bad(
                &format!("walls.block[{i}]"),
                "needs x1 > x0 and y1 > y0".into(),
            ));
        }
    }
    Ok(wall_layers)
}

/// The flow's velocity scale `U` (0 where only the viscosity sets it:
/// Poiseuille), with the walls its flow needs.
fn flow_scale(file: &SceneFile, drawn: bool, bad: Bad) -> Result<f64> {
    let d = &file.domain;
    let (velocity_scale, needs_walls) = match &file.flow {
        Flow::Shear { shear_rate, drift } => {
            finite_positive(*shear_rate).map_err(|m| bad("flow.shear_rate", m))?;
            if !drift.is_finite() {
                return Err(bad("flow.drift", format!("must be finite, got {drift}")));
            }
            (*shear_rate, true)
        }
        Flow::Channel { mean_velocity } => {
            finite_positive(*mean_velocity).map_err(|m| bad("flow.mean_velocity", m))?;
            (*mean_velocity, true)
        }
        Flow::Poiseuille { body_force } => {
            finite_positive(*body_force).map_err(|m| bad("flow.body_force", m))?;
            (0.0, true)
        }
        Flow::Couette { wall_velocity } => {
            finite_positive(*wall_velocity).map_err(|m| bad("flow.wall_velocity", m))?;
            (*wall_velocity, true)
        }
        Flow::TaylorGreen { amplitude } => {
            finite_positive(*amplitude).map_err(|m| bad("flow.amplitude", m))?;
            (*amplitude, false)
        }
        Flow::Rest {
            gravity,
            velocity_scale,
        } => {
            if !(gravity.is_finite() && *gravity >= 0.0) {
                return Err(bad("flow.gravity", format!("{gravity} must be >= 0")));
            }
            finite_positive(*velocity_scale).map_err(|m| bad("flow.velocity_scale", m))?;
            (*velocity_scale, true)
        }
    };
    if needs_walls && d.periodic_y && !drawn {
        return Err(bad(
            "domain.periodic_y",
            "this flow needs top and bottom walls; set periodic_y = false or draw them (walls.mask, walls.polygon)".into(),
        ));
    }
    if !(needs_walls || d.periodic_x && d.periodic_y) {
        return Err(bad(
            "domain.periodic_y",
            "taylor-green needs a doubly periodic box".into(),
        ));
    }
    Ok(velocity_scale)
}

/// The plasma viscosity, given or from `Re = ρ0 U a / μ`.
fn plasma_viscosity(f: &Fluid, velocity_scale: f64, bad: Bad) -> Result<f64> {
    let rho0 = f.density;
    let mu = match (f.viscosity, f.reynolds) {
        (Some(_), Some(_)) => {
            return Err(bad(
                "fluid.reynolds",
                "give viscosity or reynolds, not both".into(),
            ))
        }
        (None, None) => {
            return Err(bad(
                "fluid.viscosity",
                "missing: give viscosity or reynolds".into(),
            ))
        }
        (Some(mu), None) => {
            finite_positive(mu).map_err(|m| bad("fluid.viscosity", m))?;
            mu
        }
        (None, Some(re)) => {
            finite_positive(re).map_err(|m| bad("fluid.reynolds", m))?;
            if velocity_scale == 0.0 {
                return Err(bad(
                    "fluid.reynolds",
                    "this flow has no velocity scale before the viscosity is known; give viscosity"
                        .into(),
                ));
            }
            rho0 * velocity_scale * 1.0 / re
        }
    };
    Ok(mu)
}

/// The flow's drive: body force, the walls' velocities (bottom, top) and
/// the largest speed the flow reaches.
fn drive(
    file: &SceneFile,
    raster: Option<&walls::Raster>,
    nu: f64,
    bad: Bad,
) -> Result<([f64; 2], [f64; 2], f64)> {
    let (d, r) = (&file.domain, &file.resolution);
    let hgap = d.height;
    if let (Some(raster), Flow::Channel { mean_velocity }) = (raster, &file.flow) {
        return drawn_channel(raster, *mean_velocity, nu, bad);
    }
    // Poiseuille's peak speed: in the widest open run where walls are drawn.
    let open = raster.map_or(hgap, |r| r.widest_run());
    Ok(match &file.flow {
        Flow::Shear { shear_rate, drift } => {
            // U is the walls' speed relative to the flow's mean: the
            // scheme sees relative velocities only, so a drift changes
            // neither c nor the shifting rate. (The acoustic Δt limit
            // reads the particles' largest absolute speed, so it does
            // tighten.)
            let uw = shear_rate * hgap / 2.0;
            ([0.0, 0.0], [drift - uw, drift + uw], uw)
        }
        Flow::Channel { mean_velocity } => {
            // Lubrication estimate of the body force for mean velocity U_m in the
            // full-width part: g = 12 ν U_m H ⟨1/h(x)³⟩ over the open width h(x)
            // (= 12 ν U_m / H² without blocks).
            let nxs = (d.length / r.dx).round().max(1.0) as usize;
            let mut inv3 = 0.0;
            for i in 0..nxs {
                let x = (i as f64 + 0.5) * r.dx;
                let blocked: f64 = file
                    .walls
                    .block
                    .iter()
                    .filter(|b| x > b.x0 && x < b.x1)
                    .map(|b| (b.y1.min(hgap) - b.y0.max(0.0)).max(0.0))
                    .sum();
                let open = hgap - blocked;
                if open <= 2.0 * r.dx {
                    return Err(bad(
                        "walls.block",
                        format!("the channel is closed near x = {x:.3}"),
                    ));
                }
                inv3 += 1.0 / (open * open * open);
            }
            inv3 /= nxs as f64;
            let hmin = (1.0 / (inv3 * hgap.powi(3))).cbrt() * hgap;
            let g = 12.0 * nu * mean_velocity * hgap * inv3;
            (
                [g, 0.0],
                [0.0, 0.0],
                1.5 * mean_velocity * (hgap / hmin.min(hgap)).max(1.0),
            )
        }
        Flow::Poiseuille { body_force } => (
            [*body_force, 0.0],
            [0.0, 0.0],
            body_force * open * open / (8.0 * nu),
        ),
        Flow::Couette { wall_velocity } => ([0.0, 0.0], [0.0, *wall_velocity], *wall_velocity),
        Flow::TaylorGreen { amplitude } => ([0.0, 0.0], [0.0, 0.0], *amplitude),
        Flow::Rest { gravity, .. } => ([0.0, -gravity], [0.0, 0.0], 0.0),
    })
}

/// The drive of a channel flow through drawn walls, by lubrication: each
/// column's open runs carry `Q = g Σ w³ / (12 ν)` together, so
/// `g = 12 ν Q ⟨1 / Σ w³⟩` over the columns, with `Q = U_m W` (`U_m` the
/// mean velocity where the columns are most open, `W` that open width); the
/// largest speed `g w² / (8 ν)` in the widest run.
fn drawn_channel(
    raster: &walls::Raster,
    mean_velocity: f64,
    nu: f64,
    bad: Bad,
) -> Result<([f64; 2], [f64; 2], f64)> {
    let dx = raster.dx;
    let mut inv3 = 0.0;
    let mut widest: f64 = 0.0;
    for i in 0..raster.n[0] {
        let widths: Vec<f64> = raster
            .column_runs(i)
            .iter()
            .map(|&(a, b)| (b - a) as f64 * dx)
            .collect();
        let cubes: f64 = widths.iter().map(|w| w.powi(3)).sum();
        if widths.iter().all(|&w| w <= 2.0 * dx) {
            let x = (i as f64 + 0.5) * dx;
            return Err(bad(
                "walls",
                format!("the channel is closed near x = {x:.3}"),
            ));
        }
        inv3 += 1.0 / cubes;
        widest = widest.max(widths.iter().sum());
    }
    inv3 /= raster.n[0] as f64;
    let g = 12.0 * nu * mean_velocity * widest * inv3;
    let run = raster.widest_run();
    Ok(([g, 0.0], [0.0, 0.0], g * run * run / (8.0 * nu)))
}

/// The membrane groups, from `[membrane]` or `[si]`, and the moduli they give.
fn moduli(
    file: &SceneFile,
    mu_plasma: f64,
    velocity_scale: f64,
    bad: Bad,
) -> Result<Option<Moduli>> {
    let moduli = match (&file.membrane, &file.si) {
        (Some(_), Some(_)) => return Err(bad("si", "give [membrane] or [si], not both".into())),
        (None, None) => None,
        (Some(m), None) => Some((m.g, m.eb, m.c, "membrane")),
        (None, Some(s)) => {
            for (k, v) in [
                ("si.radius", s.radius),
                ("si.viscosity", s.viscosity),
                ("si.shear_modulus", s.shear_modulus),
                ("si.dilatation_modulus", s.dilatation_modulus),
                ("si.velocity", s.velocity),
            ] {
                finite_positive(v).map_err(|m| bad(k, m))?;
            }
            Some((
                s.viscosity * s.velocity / s.shear_modulus,
                s.bending_modulus / (s.radius * s.radius * s.shear_modulus),
                s.dilatation_modulus / s.shear_modulus,
                "si",
            ))
        }
    };
    let moduli = match moduli {
        None => None,
        Some((g, eb_hat, c, table)) => {
            finite_positive(g).map_err(|m| bad(&format!("{table}.G"), m))?;
            finite_positive(c).map_err(|m| bad(&format!("{table}.C"), m))?;
            if !(eb_hat.is_finite() && eb_hat >= 0.0) {
                return Err(bad(
                    &format!("{table}.EB"),
                    format!("{eb_hat} must be >= 0"),
                ));
            }
            if velocity_scale == 0.0 {
                return Err(bad(
                    "flow.type",
                    "cells need a shear or channel flow".into(),
                ));
            }
            let es = mu_plasma * velocity_scale / g;
            Some(Moduli {
                g,
                eb_hat,
                c,
                es,
                eb: eb_hat * es,
            })
        }
    };
    if !file.cell.is_empty() && moduli.is_none() {
        return Err(bad("membrane", "cells need [membrane] or [si]".into()));
    }

    Ok(moduli)
}

/// The sound speed: given, or Morris et al.'s rule with the membrane term.
fn sound_speed(
    file: &SceneFile,
    (velocity_max, mu_plasma): (f64, f64),
    body_force: [f64; 2],
    moduli: &Option<Moduli>,
    bad: Bad,
) -> Result<f64> {
    let (f, hgap, rho0) = (&file.fluid, file.domain.height, file.fluid.density);
    let length_for_c = if file.cell.is_empty() {
        match file.flow {
            Flow::TaylorGreen { .. } => 1.0,
            _ => hgap / 2.0,
        }
    } else {
        1.0
    };
    let g_mag = (body_force[0].powi(2) + body_force[1].powi(2)).sqrt();
    let sound_speed = match f.sound_speed {
        Some(c) => {
            finite_positive(c).map_err(|m| bad("fluid.sound_speed", m))?;
            c
        }
        None => {
            // Morris et al.'s rule, plus a membrane term: the pressure jump a
            // stretched membrane carries scales with its stiffness dT/dλ = 2E_S over
            // the cell radius, so c² ≥ 2 E_S / (ρ0 a δ) keeps it within δ too.
            let c =
                physics::sound_speed(velocity_max, mu_plasma, rho0, length_for_c, g_mag, f.delta);
            match (&moduli, file.cell.is_empty()) {
                (Some(m), false) => c.max((2.0 * m.es / (rho0 * 1.0 * f.delta)).sqrt()),
                _ => c,
            }
        }
    };
    if sound_speed == 0.0 {
        return Err(bad(
            "fluid.sound_speed",
            "the flow has no speed or force to set it from; give sound_speed".into(),
        ));
    }

    Ok(sound_speed)
}

/// `[run]`: times and the time step.
fn check_run(file: &SceneFile, bad: Bad) -> Result<()> {
    let run = &file.run;
    finite_positive(run.until).map_err(|m| bad("run.until", m))?;
    finite_positive(run.dt_safety).map_err(|m| bad("run.dt_safety", m))?;
    if let Some(dt) = run.dt {
        finite_positive(dt).map_err(|m| bad("run.dt", m))?;
    }
    if let Some(o) = run.observe_every {
        finite_positive(o).map_err(|m| bad("run.observe_every", m))?;
    }

    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINI: &str = r#"
name = "mini"
[domain]
length = 0.5
height = 1.0
[resolution]
dx = 0.05
[fluid]
viscosity = 1.0
[flow]
type = "poiseuille"
body_force = 1.0
[run]
until = 0.1
"#;

    #[test]
    fn override_reaches_nested_keys() {
        let s = Scene::from_str(MINI, "mini.toml", &["resolution.dx=0.025".into()]).unwrap();
        assert_eq!(s.dx(), 0.025);
        assert!((s.h - 0.03).abs() < 1e-15);
    }

    #[test]
    fn unknown_key_is_named() {
        let e = Scene::from_str(MINI, "mini.toml", &["resolution.dxx=0.1".into()]).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("mini.toml") && msg.contains("dxx"), "{msg}");
        assert!(!msg.contains('\n'));
    }
}
