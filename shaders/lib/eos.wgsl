// eos.wgsl: the Tait equation of state (eq. 2.9) and Monaghan's artificial
// stress, with each particle's pressure terms; twins in src/physics.rs.
#define_import_path rbc::eos
#import rbc::params::{prm}
#import rbc::buffers::{rho, prs, pterm}

// Tait EOS with background pressure (eq. 2.9); twin of physics::eos_pressure.
// (1+d)^7 - 1 is expanded in d = ρ/ρ0 - 1 so that f32 does not lose the
// small difference to cancellation (d is ~1e-3).
fn eos_pressure(r: f32) -> f32 {
    let p0 = prm.rho_ref * prm.c * prm.c / 7.0;
    let d = (r - prm.rho_ref) / prm.rho_ref;
    let poly = d * (7.0 + d * (21.0 + d * (35.0 + d * (35.0 + d * (21.0 + d * (7.0 + d))))));
    return p0 * poly + prm.background_pressure;
}

// Monaghan's (2000) artificial stress R_i = ε|p_i|/ρ_i² where p_i < 0, ε₊
// p_i/ρ_i² where p_i > 0 (0 in the paper's scheme); eq. 2.17.
fn artificial_r(p: f32, r: f32) -> f32 {
    if (p < 0.0) { return prm.epsilon * (-p) / (r * r); }
    return prm.epsilon_positive * p / (r * r);
}

// Particle i's pressure terms into `pterm`, from its pressure and density:
// (p/ρ², R), or with the tensile-instability control (p/ρ, 1/ρ), from which
// stage `pressure` makes p/ρ², R (ε is 0 there) and (p_j - p_i)/(ρ_i ρ_j).
fn set_pterm(i: u32) {
    let p = prs[i];
    let r = rho[i];
    if (prm.tensile_control != 0u) {
        pterm[i] = vec2<f32>(p / r, 1.0 / r);
        return;
    }
    pterm[i] = vec2<f32>(p / (r * r), artificial_r(p, r));
}
