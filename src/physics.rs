//! Pure formulas shared by every path: kernel, equation of state, Skalak law,
//! bending curvature, the Evans-Fung rest shape and the time-step limits.
//!
//! Equation numbers refer to the paper (*A particle model of erythrocytes*); corrections follow
//! `docs/physics.md`.

use crate::state::{dvec2, DVec2};
use std::f64::consts::PI;

/// Normalisation of the 2D cubic spline, `σ = 10 / (7π)` (eq. 2.13).
pub const SIGMA_2D: f64 = 10.0 / (7.0 * PI);

/// Softening of the Morris viscosity denominator, `r² + η²` with `η² = 0.01 h²` (eq. 2.15).
pub const ETA2_OVER_H2: f64 = 0.01;

/// Tait exponent of the equation of state (eq. 2.9).
pub const TAIT_GAMMA: i32 = 7;

/// Cubic-spline kernel `W(r, h)` in 2D, support `2h` (eq. 2.13).
#[inline]
pub fn kernel_w(r: f64, h: f64) -> f64 {
    let s = r / h;
    let f = if s < 1.0 {
        1.0 - 1.5 * s * s + 0.75 * s * s * s
    } else if s < 2.0 {
        let t = 2.0 - s;
        0.25 * t * t * t
    } else {
        0.0
    };
    SIGMA_2D / (h * h) * f
}

/// `dW/dr` of the cubic spline; `∇_i W_ij = dW/dr · r_ij / r`.
#[inline]
pub fn kernel_dwdr(r: f64, h: f64) -> f64 {
    let s = r / h;
    let f = if s < 1.0 {
        -3.0 * s + 2.25 * s * s
    } else if s < 2.0 {
        let t = 2.0 - s;
        -0.75 * t * t
    } else {
        0.0
    };
    SIGMA_2D / (h * h * h) * f
}

/// Tait equation of state `p = p0 [(ρ/ρ0)^7 - 1] + p_b`, `p0 = ρ0 c² / 7`
/// (eq. 2.9; the background pressure `p_b` is 0 in the paper's scheme).
#[inline]
pub fn eos_pressure(rho: f64, rho0: f64, c: f64, pb: f64) -> f64 {
    let p0 = rho0 * c * c / TAIT_GAMMA as f64;
    // (1+d)^7 - 1 expanded in d = ρ/ρ0 - 1: no cancellation (the shader's f32 needs it).
    let d = (rho - rho0) / rho0;
    let poly = d * (7.0 + d * (21.0 + d * (35.0 + d * (35.0 + d * (21.0 + d * (7.0 + d))))));
    p0 * poly + pb
}

/// Inverse of [`eos_pressure`]: the density at which the EOS gives `p`.
/// Used by the wall model (Adami et al. 2012) to give wall particles a density.
#[inline]
pub fn eos_density(p: f64, rho0: f64, c: f64, pb: f64) -> f64 {
    let p0 = rho0 * c * c / TAIT_GAMMA as f64;
    let base = ((p - pb) / p0 + 1.0).max(1e-6);
    rho0 * base.powf(1.0 / TAIT_GAMMA as f64)
}

/// Sound speed by the rule of Morris et al. (1997): density varies by at most `δ`.
/// `c² = max(U²/δ, μ U/(ρ0 L δ), |g| L/δ)`.
pub fn sound_speed(u_max: f64, mu: f64, rho0: f64, length: f64, g: f64, delta: f64) -> f64 {
    let c2 = (u_max * u_max / delta)
        .max(mu * u_max / (rho0 * length * delta))
        .max(g.abs() * length / delta);
    c2.sqrt()
}

/// Skalak membrane tension per unit depth, eq. 2.4, with `λ = l / l0`:
/// `T(λ) = (E_S/2) λ (λ²-1) √((1+Cλ⁴)/(1+Cλ²)) [1 + C(1+Cλ²)/(1+Cλ⁴)²]`.
#[inline]
pub fn skalak_tension(lambda: f64, es: f64, c: f64) -> f64 {
    let l2 = lambda * lambda;
    let l4 = l2 * l2;
    let a = 1.0 + c * l4;
    let b = 1.0 + c * l2;
    0.5 * es * lambda * (l2 - 1.0) * (a / b).sqrt() * (1.0 + c * b / (a * a))
}

/// `dT/dλ` of [`skalak_tension`] by central difference; used for the spring Δt limit.
pub fn skalak_stiffness(lambda: f64, es: f64, c: f64) -> f64 {
    let d = 1e-6;
    (skalak_tension(lambda + d, es, c) - skalak_tension(lambda - d, es, c)) / (2.0 * d)
}

/// Signed curvature of the circle through three consecutive membrane nodes
/// (paper §2.5). Nodes run counter-clockwise; the sign follows docs/physics.md §5:
/// `κ > 0` where the membrane is concave (the dimple), `κ < 0` where convex.
#[inline]
pub fn three_point_curvature(p0: DVec2, p1: DVec2, p2: DVec2) -> f64 {
    let a = [p1[0] - p0[0], p1[1] - p0[1]];
    let b = [p2[0] - p1[0], p2[1] - p1[1]];
    let c = [p2[0] - p0[0], p2[1] - p0[1]];
    let cross = a[0] * b[1] - a[1] * b[0];
    let la = (a[0] * a[0] + a[1] * a[1]).sqrt();
    let lb = (b[0] * b[0] + b[1] * b[1]).sqrt();
    let lc = (c[0] * c[0] + c[1] * c[1]).sqrt();
    -2.0 * cross / (la * lb * lc)
}

/// Evans-Fung (1972) coefficients (eq. 2.5) with the sign of `c2` corrected
/// (docs/physics.md §5: the paper's text drops the minus).
pub const EVANS_FUNG: [f64; 3] = [0.207, 2.002, -1.122];

/// A point of the Evans-Fung contour for parameter `φ ∈ [0, 2π)`, radius 1,
/// counter-clockwise: `x = cos φ`, `y = 0.5 sin φ (c0 + c1 x² + c2 x⁴)`.
/// With `x = cos φ`, `√(1 - x²) = |sin φ|`, so this covers both halves of eq. 2.5.
#[inline]
pub fn evans_fung_point(phi: f64) -> DVec2 {
    let x = phi.cos();
    let [c0, c1, c2] = EVANS_FUNG;
    let x2 = x * x;
    dvec2(x, 0.5 * phi.sin() * (c0 + c1 * x2 + c2 * x2 * x2))
}

/// Bending stiffness factor `c_b` for the Δt limit `0.2 √(m l0³ / (c_b E_B))`:
/// a zig-zag displacement `±δ` changes each three-point curvature by `4δ/l0²`;
/// each node then carries the couples of its own group (`2 × 4 E_B δ/l0³`) and
/// of its two neighbours' groups (`2 × 4 E_B δ/l0³` again, same sign), so the
/// discrete stiffness of the worst mode is `16 E_B / l0³`.
pub const BENDING_STIFFNESS_FACTOR: f64 = 16.0;

/// The time-step limits of docs/physics.md §3, each a function of the effect it limits.
pub mod dt_limit {
    /// Viscous limit `0.125 ρ0 h² / μ` (eq. 2.19).
    pub fn viscous(rho0: f64, h: f64, mu_max: f64) -> f64 {
        0.125 * rho0 * h * h / mu_max
    }
    /// EDAC's pressure diffusion, the viscous limit's form for `ν_p`:
    /// `0.125 h² / ν_p` (`fluid.scheme = "edac"`).
    /// (EDAC's `ν_p`; δ-SPH's density diffusion too, `ν = δ h c`).
    pub fn pressure_diffusion(h: f64, nu_p: f64) -> f64 {
        0.125 * h * h / nu_p
    }
    /// EDAC's pull of the cytoplasm's pressure to its EOS over `τ`
    /// (`fluid.edac_relaxation`): `0.25 τ`, well inside the midpoint
    /// step's bound of `2 τ` for `ṗ = -p/τ`.
    pub fn edac_relaxation(tau: f64) -> f64 {
        0.25 * tau
    }
    /// Acoustic (CFL) limit `0.25 h / (c + |v|max)`.
    pub fn acoustic(h: f64, c: f64, v_max: f64) -> f64 {
        0.25 * h / (c + v_max)
    }
    /// Body-force limit `0.25 √(h / |g|)`.
    pub fn body_force(h: f64, g: f64) -> f64 {
        0.25 * (h / g).sqrt()
    }
    /// Spring limit `0.2 √(m l0 / (2 dT/dλ))` at the stiffness of the current strain.
    pub fn springs(mass: f64, l0: f64, dtdl: f64) -> f64 {
        0.2 * (mass * l0 / (2.0 * dtdl)).sqrt()
    }
    /// Bending limit `0.2 √(m l0³ / (c_b E_B))`.
    pub fn bending(mass: f64, l0: f64, eb: f64) -> f64 {
        0.2 * (mass * l0 * l0 * l0 / (super::BENDING_STIFFNESS_FACTOR * eb)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_integrates_to_one() {
        // ∫W dA = 1 on a fine lattice: quadrature error of a smooth compact
        // function at spacing h/20 is far below 1e-4.
        let h = 1.0;
        let d = h / 20.0;
        let mut sum = 0.0;
        for i in -60..=60 {
            for j in -60..=60 {
                let r = ((i as f64 * d).powi(2) + (j as f64 * d).powi(2)).sqrt();
                sum += kernel_w(r, h) * d * d;
            }
        }
        assert!((sum - 1.0).abs() < 1e-4, "∫W = {sum}");
    }

    #[test]
    fn kernel_derivative_matches_difference() {
        let h = 0.7;
        for k in 1..40 {
            let r = k as f64 * 0.05 * h;
            let fd = (kernel_w(r + 1e-7, h) - kernel_w(r - 1e-7, h)) / 2e-7;
            assert!((fd - kernel_dwdr(r, h)).abs() < 1e-5, "r={r}");
        }
        assert_eq!(kernel_w(2.0 * h, h), 0.0);
        assert_eq!(kernel_dwdr(2.0 * h, h), 0.0);
    }

    #[test]
    fn eos_round_trip() {
        for rho in [0.98, 1.0, 1.013] {
            let p = eos_pressure(rho, 1.0, 10.0, 0.5);
            assert!((eos_density(p, 1.0, 10.0, 0.5) - rho).abs() < 1e-12);
        }
        assert_eq!(eos_pressure(1.0, 1.0, 10.0, 0.0), 0.0);
    }

    #[test]
    fn skalak_law_matches_eq_2_4() {
        // dT/dλ(1) = E_S (1 + C/(1+C)) ≈ 2 E_S (docs/physics.md §5).
        let c = 2e4;
        let k = skalak_stiffness(1.0, 1.0, c);
        assert!((k - (1.0 + c / (1.0 + c))).abs() < 1e-6, "dT/dλ(1) = {k}");
        assert!((k - 2.0).abs() < 1e-3);
        // Hardening at large strain, softer in compression (values of docs/physics.md §5).
        assert!((skalak_tension(1.5, 1.0, c) - 1.53).abs() < 0.01);
        assert!((skalak_tension(0.9, 1.0, c) + 0.222).abs() < 0.002);
        assert_eq!(skalak_tension(1.0, 1.0, c), 0.0);
    }

    #[test]
    fn curvature_of_circle_is_minus_one_over_r() {
        // CCW circle of radius 2 is convex everywhere: κ = -1/R.
        let r = 2.0;
        let p = |t: f64| dvec2(r * t.cos(), r * t.sin());
        let k = three_point_curvature(p(0.0), p(0.1), p(0.2));
        assert!((k + 1.0 / r).abs() < 1e-12, "κ = {k}");
    }

    #[test]
    fn evans_fung_geometry() {
        // Perimeter 4.9285 a and area 0.8910 a² to 0.1 % (docs/physics.md §5).
        let n = 200_000;
        let pts: Vec<DVec2> = (0..n)
            .map(|i| evans_fung_point(2.0 * PI * i as f64 / n as f64))
            .collect();
        let (mut per, mut area) = (0.0, 0.0);
        for i in 0..n {
            let a = pts[i];
            let b = pts[(i + 1) % n];
            per += ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
            area += 0.5 * (a[0] * b[1] - b[0] * a[1]);
        }
        assert!((per / 4.9285 - 1.0).abs() < 1e-3, "perimeter {per}");
        assert!((area / 0.8910 - 1.0).abs() < 1e-3, "area {area}");
        assert!((evans_fung_point(PI / 2.0)[1] - 0.1035).abs() < 1e-4);
    }
}
