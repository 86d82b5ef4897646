//! Two properties of the bending stage (element bending groups, §2.5),
//! measured on the stage itself:
//!
//! - its scale: a 96-node circle about its own rest curvature, pushed out by
//!   `ε cos(mφ)`, is pushed back by a load per length, printed over
//!   `E_B m²(m² - 1) ε / R⁴` (`tests/membrane.rs` bounds it at 2 %);
//! - how far it is from a conservative force: its work round a closed loop
//!   of ring shapes, `rest + α A + β B` round the unit square in (α, β) with
//!   A and B two smooth displacement fields of up to 0.03 a, against the sum
//!   of the work's magnitudes (0 for any force with an energy), by the
//!   midpoint rule at 50, 100 and 200 steps a side.
//!
//! `cargo run --release --example bending_work` (docs/cell.md, "The
//! membrane's laws and the seeding").

use rbc_sph::cpu::bending::bending;
use rbc_sph::scene::seed::{rest_ring, ring_nodes};
use rbc_sph::scene::{CellSpec, Shape};
use rbc_sph::state::{dvec2, DVec2};
use rbc_sph::state::{Geometry, Ring};
use std::f64::consts::TAU;

/// Bending forces (E_B as the ring has it) at `pos`.
fn forces(ring: &Ring, pos: &[DVec2]) -> Vec<DVec2> {
    let free = Geometry::unbounded();
    let slots: Vec<u32> = (0..pos.len() as u32).collect();
    let mut f = vec![DVec2::ZERO; pos.len()];
    // Unit mass: the accelerations are the forces.
    bending(&free, std::slice::from_ref(ring), &slots, pos, 1.0, &mut f);
    f
}

fn main() {
    let n = 96;
    let phi = |k: usize| TAU * k as f64 / n as f64;
    let circle = |m: f64, e: f64| -> Vec<DVec2> {
        (0..n)
            .map(|k| {
                let r = 1.0 + e * (m * phi(k)).cos();
                dvec2(r * phi(k).cos(), r * phi(k).sin())
            })
            .collect()
    };
    let ring = rest_ring(&circle(0.0, 0.0), 1.0, 0);
    let eps = 1e-6;
    println!("{n} nodes, mode m: load over E_B m²(m² - 1) ε / R⁴");
    for m in [2.0f64, 3.0, 4.0] {
        let f = forces(&ring, &circle(m, eps));
        let amp = (0..n)
            .map(|k| (f[k][0] * phi(k).cos() + f[k][1] * phi(k).sin()) * (m * phi(k)).cos())
            .sum::<f64>()
            * 2.0
            / n as f64
            / (TAU / n as f64);
        println!("  {m}: {:.4}", -amp / (m * m * (m * m - 1.0) * eps));
    }

    let rest = ring_nodes(&CellSpec {
        center: [0.0, 0.0],
        angle_deg: 0.0,
        nodes: n as u32,
        shape: Shape::Biconcave,
        radius: 1.0,
        aspect: 0.5,
        stiffness_scale: 1.0,
        shear_scale: 1.0,
    });
    let ring = rest_ring(&rest, 1.0, 0);
    let field = |k: usize| {
        let t = k as f64;
        (
            [
                0.03 * (0.3 * t).sin() + 0.01 * (1.7 * t).cos(),
                0.02 * (0.2 * t).cos(),
            ],
            [
                0.02 * (0.5 * t).cos(),
                0.03 * (0.4 * t).sin() + 0.005 * (2.3 * t).sin(),
            ],
        )
    };
    let at = |al: f64, be: f64| -> Vec<DVec2> {
        (0..n)
            .map(|k| {
                let (a, b) = field(k);
                dvec2(
                    rest[k][0] + al * a[0] + be * b[0],
                    rest[k][1] + al * a[1] + be * b[1],
                )
            })
            .collect()
    };
    let corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.0, 0.0)];
    println!("steps a side, work, sum of |work|, ratio (E_B = 1)");
    for steps in [50usize, 100, 200] {
        let (mut work, mut total) = (0.0, 0.0);
        for c in corners.windows(2) {
            let ((a0, b0), (a1, b1)) = (c[0], c[1]);
            let on = |u: f64| at(a0 + (a1 - a0) * u, b0 + (b1 - b0) * u);
            for i in 0..steps {
                let (u0, u1) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
                let (p0, p1) = (on(u0), on(u1));
                let f = forces(&ring, &on(0.5 * (u0 + u1)));
                let w: f64 = (0..n)
                    .map(|k| f[k][0] * (p1[k][0] - p0[k][0]) + f[k][1] * (p1[k][1] - p0[k][1]))
                    .sum();
                work += w;
                total += w.abs();
            }
        }
        println!("{steps}, {work:.6}, {total:.4}, {:+.5}", work / total);
    }
}
