//! Per-run constants every stage reads, derived once from the Scene.

use crate::physics::kernel_w;
use crate::scene::Scene;
use crate::state::Kind;

/// EDAC's default pressure diffusion `α` (Ramachandran & Puri 2019).
pub const EDAC_ALPHA: f64 = 0.5;

/// δ-SPH's default density diffusion `δ` (Marrone et al. 2011; Antuono et
/// al. 2010 take 0.1 too).
pub const DELTA_SPH_DELTA: f64 = 0.1;

/// The EDAC scheme's default background-push kernel, `h_b / h`: narrower
/// than the pairs' `h`, after Zhang, Hu & Adams (2017), who take `h/2`;
/// chosen among 0.5-1 by the channel flows at three resolutions and
/// Taylor-Green (docs/schemes.md).
pub const EDAC_TRANSPORT_KERNEL: f64 = 0.75;

/// `h_b / h` of a scene's transport velocity: its `fluid.transport_kernel`,
/// else [`EDAC_TRANSPORT_KERNEL`] in EDAC and 1 elsewhere.
pub fn transport_kernel(f: &crate::scene::Fluid) -> f64 {
    let default = if f.scheme == crate::scene::Scheme::Edac {
        EDAC_TRANSPORT_KERNEL
    } else {
        1.0
    };
    f.transport_kernel.unwrap_or(default)
}

/// The volumes of a scene's background push: its `fluid.transport_volume`,
/// else the rest volumes `m/ρ0` in EDAC (without an EOS nothing else undoes
/// a smooth compression, docs/schemes.md) and the summed `m/ρ` elsewhere.
pub fn transport_volume(f: &crate::scene::Fluid) -> crate::scene::TransportVolume {
    use crate::scene::{Scheme, TransportVolume};
    let default = if f.scheme == Scheme::Edac {
        TransportVolume::Rest
    } else {
        TransportVolume::Summed
    };
    f.transport_volume.unwrap_or(default)
}

/// Constants of the step (reduced units).
#[derive(Debug, Clone, Copy)]
pub struct Params {
    /// Smoothing length `h`.
    pub h: f64,
    /// `(2h)²`, the neighbour cut-off squared.
    pub support2: f64,
    /// Particle mass `m = ρ0 dx²`.
    pub mass: f64,
    /// Membrane node mass `ρ0 dx l0`.
    pub mass_membrane: f64,
    /// Ring neighbours each side excluded from a node's pressure pairs.
    pub bond_exclusion: u32,
    /// Central (angular-momentum-conserving) viscous pair force instead of Morris'.
    pub viscosity_central: bool,
    /// Rest density `ρ0`.
    pub rho0: f64,
    /// Sound speed `c`.
    pub c: f64,
    /// Plasma viscosity (also membrane nodes and walls).
    pub mu_plasma: f64,
    /// Cytoplasm viscosity.
    pub mu_cytoplasm: f64,
    /// Artificial-stress coefficient `ε` for negative pressures (0 = off).
    pub epsilon: f64,
    /// Sun et al. (2017)'s tensile-instability control (`fluid.tensile_control`):
    /// a particle with `p_i < 0` takes `(p_j - p_i)/(ρ_i ρ_j)` for its side
    /// of the pressure pair term.
    pub tensile_control: bool,
    /// Artificial-stress coefficient `ε₊` for positive pressures (0 = off).
    pub epsilon_positive: f64,
    /// Particle shifting's `A h U` (0 = off): `δr = -A h U Δt ∇C` (stage `shift`).
    pub shift_rate: f64,
    /// Correct shifted particles' velocities, `δv = (δr·∇)v` (`fluid.shift_velocity`).
    pub shift_velocity: bool,
    /// Shift fluid particles with a membrane neighbour too (`fluid.shift_near_membrane`).
    pub shift_near_membrane: bool,
    /// Background pressure `p_b` added to the EOS (0 in the paper's scheme).
    pub background_pressure: f64,
    /// The transport velocity's background pressure `p_b`; 0: the paper's
    /// scheme (particles move with their velocity). Stages `transport` and
    /// `pressure` (`fluid.scheme = "transport-velocity"`).
    pub transport_pressure: f64,
    /// The background push's smoothing length `h_b` (stage `transport`):
    /// `fluid.transport_kernel` times `h`; `h` outside the transporting schemes.
    pub transport_h: f64,
    /// The background push weighs its pairs by the rest volumes `m/ρ0`
    /// (`fluid.transport_volume = "rest"`), not the summed `m/ρ`.
    pub transport_rest_volume: bool,
    /// The EDAC scheme: the pressure evolved (stage `edac`), not the density's.
    pub edac: bool,
    /// EDAC's pressure diffusivity `ν_p = α h c / 8`; 0 outside the EDAC scheme.
    pub pressure_diffusion: f64,
    /// EDAC's pressure diffusion between particles of unlike kinds (walls
    /// excepted) too (`fluid.pressure_diffusion_across`, false unless set).
    pub pressure_diffusion_across: bool,
    /// `1/τ` of EDAC's pull of the cytoplasm's pressure to `c² (ρ - ρ0)`
    /// (`fluid.edac_relaxation`; 0: none).
    pub edac_relaxation_rate: f64,
    /// δ-SPH's density diffusion `δ` (stage `continuity`; 0 outside that scheme).
    pub density_diffusion: f64,
    /// `W(dx)`, the denominator of Monaghan's `f_ij` (eq. 2.17).
    pub w_dx: f64,
    /// `1/W(dx)`: the CPU path multiplies by it (a division per pair would
    /// queue on the divider with the pair's square root and `1/|r|`).
    pub inv_w_dx: f64,
    /// Body force per unit mass.
    pub g: [f64; 2],
    /// Membrane shear modulus `E_S`.
    pub es: f64,
    /// Skalak `C`.
    pub c_skalak: f64,
}

impl Params {
    /// From a resolved scene.
    pub fn new(scene: &Scene) -> Params {
        let h = scene.h;
        let m = scene.moduli;
        let scheme = scene.file.fluid.scheme;
        let paper = if scheme.transports() { 0.0 } else { 1.0 };
        Params {
            h,
            support2: 4.0 * h * h,
            mass: scene.mass,
            mass_membrane: scene.membrane_mass,
            rho0: scene.file.fluid.density,
            c: scene.sound_speed,
            mu_plasma: scene.mu_plasma,
            mu_cytoplasm: scene.mu_cytoplasm,
            // The schemes with a transport velocity have no artificial stress
            // for tension: their background pressure keeps the arrangement
            // even instead. The positive-pressure term, which a scene sets to
            // hold the cytoplasm in, every scheme takes.
            // Sun et al.'s tensile-instability control replaces the
            // artificial stress for tension.
            epsilon: if scene.file.fluid.tensile_control {
                0.0
            } else {
                paper * scene.file.fluid.artificial_stress
            },
            tensile_control: scene.file.fluid.tensile_control,
            epsilon_positive: scene.epsilon_positive(),
            bond_exclusion: scene.file.fluid.bond_exclusion,
            viscosity_central: scene.file.fluid.viscosity_form
                == crate::scene::ViscosityForm::Central,
            background_pressure: scene.file.fluid.background_pressure,
            shift_rate: scene.file.fluid.shifting * h * scene.velocity_max,
            shift_velocity: scene.file.fluid.shift_velocity,
            shift_near_membrane: scene.file.fluid.shift_near_membrane,
            transport_pressure: if scheme.transports() {
                let f = &scene.file.fluid;
                let c = scene.sound_speed;
                f.transport_pressure.unwrap_or(f.density * c * c)
            } else {
                0.0
            },
            transport_h: h * transport_kernel(&scene.file.fluid),
            transport_rest_volume: transport_volume(&scene.file.fluid)
                == crate::scene::TransportVolume::Rest,
            edac: scheme == crate::scene::Scheme::Edac,
            pressure_diffusion_across: scene.file.fluid.pressure_diffusion_across.unwrap_or(false),
            edac_relaxation_rate: scene
                .file
                .fluid
                .edac_relaxation
                .map_or(0.0, |tau| 1.0 / tau),
            pressure_diffusion: if scheme == crate::scene::Scheme::Edac {
                let alpha = scene.file.fluid.pressure_diffusion.unwrap_or(EDAC_ALPHA);
                alpha * h * scene.sound_speed / 8.0
            } else {
                0.0
            },
            density_diffusion: if scheme == crate::scene::Scheme::DeltaSph {
                scene
                    .file
                    .fluid
                    .density_diffusion
                    .unwrap_or(DELTA_SPH_DELTA)
            } else {
                0.0
            },
            w_dx: kernel_w(scene.dx(), h),
            inv_w_dx: 1.0 / kernel_w(scene.dx(), h),
            g: scene.body_force,
            es: m.map(|m| m.es).unwrap_or(0.0),
            c_skalak: m.map(|m| m.c).unwrap_or(0.0),
        }
    }

    /// Whether the fluid moves with a transport velocity (Adami et al. 2013).
    #[inline]
    pub fn transport(&self) -> bool {
        self.transport_pressure > 0.0
    }

    /// Mass of a particle of kind `k`.
    #[inline]
    pub fn mass_of(&self, k: u32) -> f64 {
        if k == Kind::Membrane as u32 {
            self.mass_membrane
        } else {
            self.mass
        }
    }

    /// Dynamic viscosity of a particle of kind `k`.
    #[inline]
    pub fn mu(&self, k: u32) -> f64 {
        if k == Kind::Cytoplasm as u32 {
            self.mu_cytoplasm
        } else {
            self.mu_plasma
        }
    }
}
