//! The cell metrics on shapes moved by known kinematics: a tank-treading
//! ellipse (Keller-Skalak: material points at `(L/2 cos φ, B/2 sin φ)` with
//! `φ̇` constant in the frame of a fixed axis) and a tumbling rigid ellipse
//! (Jeffery's orbit). Each must give back the rate it was made with.

use rbc_sph::analysis::{cell_shape, CellTracker};
use rbc_sph::state::{dvec2, DVec2};
use rbc_sph::state::{Geometry, Ring};
use std::f64::consts::PI;

const N: usize = 96;

fn geo() -> Geometry {
    Geometry {
        length: 100.0,
        height: 100.0,
        periodic_x: true,
        periodic_y: false,
        lo: [0.0, 0.0],
        hi: [100.0, 100.0],
    }
}

/// Node k of an ellipse with semi-axes (a, b), material phase shifted by `phi`,
/// axis at angle `theta`, centred at (50, 50). Node 0 is the marker.
fn ellipse(a: f64, b: f64, phi: f64, theta: f64) -> Vec<DVec2> {
    (0..N)
        .map(|k| {
            let s = phi + 2.0 * PI * k as f64 / N as f64;
            let (u, w) = (a * s.cos(), b * s.sin());
            let (st, ct) = theta.sin_cos();
            dvec2(50.0 + u * ct - w * st, 50.0 + u * st + w * ct)
        })
        .collect()
}

fn ring() -> Ring {
    Ring {
        first_id: 0,
        l0: vec![0.05; N],
        kappa0: vec![0.0; N],
        eb: 0.0,
        shear_scale: 1.0,
        perimeter0: 1.0,
        area0: 1.0,
    }
}

#[test]
fn tank_treading_rate_of_an_elongated_ellipse() {
    // L/B = 6 at θ = 13°, treading at φ̇ = 0.16 (Keller-Skalak's rate for that
    // shape) for kt = 10: a quarter of a turn, the case where the marker's polar
    // angle about the centroid misreads the rate.
    let (omega, theta) = (0.16, 13f64.to_radians());
    let mut tr = CellTracker::default();
    let r = ring();
    let mut polar = Vec::new();
    for k in 0..=200 {
        let t = 0.05 * k as f64;
        // Clockwise treading, as in shear with u = k y.
        let poly = ellipse(1.2, 0.2, -omega * t, theta);
        let s = cell_shape(&r, &poly);
        polar.push((t, s.marker_angle));
        tr.observe(t, &s, &geo());
    }
    let rate = tr.tank_treading_rate();
    // Node extents of a 96-gon are within 0.1 % of the axes: the rate to 1 %.
    assert!(
        (rate / omega - 1.0).abs() < 0.01,
        "elliptic-phase rate {rate} for {omega}"
    );
    assert_eq!(tr.motion(), "tank-treading");
    // The polar angle over the later half reads a different rate (why it is not used).
    let h = &polar[100..];
    let slope = (h[h.len() - 1].1 - h[0].1) / (h[h.len() - 1].0 - h[0].0);
    assert!(
        (slope.abs() / omega - 1.0).abs() > 0.5,
        "the polar angle happened to agree ({slope})"
    );
}

/// `N` nodes at equal arc length round an ellipse with semi-axes (a, b) at
/// angle `theta`, node 0 at arc length `s0` from the tip (centred at 50, 50):
/// an inextensible membrane treading round a fixed shape, every node at one
/// tangential speed. Returns the nodes and the perimeter.
fn ellipse_by_arc(a: f64, b: f64, s0: f64, theta: f64) -> (Vec<DVec2>, f64) {
    // Arc length against the parametric angle ψ, tabulated (trapezoids).
    const M: usize = 20_000;
    let speed = |psi: f64| (a * a * psi.sin().powi(2) + b * b * psi.cos().powi(2)).sqrt();
    let mut arc = vec![0.0; M + 1];
    for i in 1..=M {
        let (p0, p1) = (
            2.0 * PI * (i - 1) as f64 / M as f64,
            2.0 * PI * i as f64 / M as f64,
        );
        arc[i] = arc[i - 1] + 0.5 * (speed(p0) + speed(p1)) * (p1 - p0);
    }
    let perimeter = arc[M];
    let psi_at = |s: f64| {
        let s = s.rem_euclid(perimeter);
        let i = arc.partition_point(|&x| x <= s).clamp(1, M);
        let f = (s - arc[i - 1]) / (arc[i] - arc[i - 1]);
        2.0 * PI * ((i - 1) as f64 + f) / M as f64
    };
    let (st, ct) = theta.sin_cos();
    let nodes = (0..N)
        .map(|k| {
            let psi = psi_at(s0 + perimeter * k as f64 / N as f64);
            let (u, w) = (a * psi.cos(), b * psi.sin());
            dvec2(50.0 + u * ct - w * st, 50.0 + u * st + w * ct)
        })
        .collect();
    (nodes, perimeter)
}

#[test]
fn tank_treading_rate_of_an_inextensible_membrane() {
    // Nodes at one tangential speed round a fixed ellipse: their phases advance
    // at different rates (fast at the tips' flanks, slow along the flat
    // sides), so one marker over a partial turn reads where it happens to be;
    // the mean over all nodes reads the revolution rate 2π u / P.
    for (a, b, theta, rate, t_end) in [
        (1.2, 0.2, 13f64.to_radians(), 0.16, 10.0), // the paper's cell: a quarter turn
        (1.04, 0.96, 45f64.to_radians(), 0.5, 2.0), // the near-circular ring: kt = 2
    ] {
        let perimeter = ellipse_by_arc(a, b, 0.0, theta).1;
        let u = rate * perimeter / (2.0 * PI);
        let r = ring();
        let mut tr = CellTracker::default();
        for k in 0..=200 {
            let t = t_end * k as f64 / 200.0;
            // Clockwise, as in shear with u = k y.
            let (poly, _) = ellipse_by_arc(a, b, -u * t, theta);
            tr.observe(t, &cell_shape(&r, &poly), &geo());
        }
        let all = tr.tank_treading_rate();
        let marker = tr.marker_tank_treading_rate();
        // 96 nodes sample the phase map finely: the mean to 0.5 %.
        assert!(
            (all / rate - 1.0).abs() < 0.005,
            "L/B {}: all-node rate {all} for {rate}",
            a / b
        );
        // The axis stands still, so the membrane's rotation is its treading.
        let rot = tr.rotation_rate().abs();
        assert!(
            (rot / rate - 1.0).abs() < 0.005,
            "L/B {}: rotation {rot} for {rate}",
            a / b
        );
        // Why the mean: on the elongated cell the marker alone is off by more
        // than the 25 % the paper comparison allows.
        if a / b > 2.0 {
            assert!(
                (marker / rate - 1.0).abs() > 0.25,
                "L/B {}: the marker happened to agree ({marker} for {rate})",
                a / b
            );
        }
    }
}

#[test]
fn tumbling_period_counts_jitter_about_the_start_once() {
    // A cell started along the flow crosses θ = 0 back and forth before it
    // turns; those crossings are one level, not half-turns. The axis jitters
    // by ±0.2° for the first 0.5 time units, then turns at a steady 0.2 rad
    // per time unit: half a turn takes π/0.2, so the period is 2π/0.2.
    let r = ring();
    let mut tr = CellTracker::default();
    for k in 0..=400 {
        let t = 0.05 * k as f64;
        let theta = if t < 0.5 {
            0.2f64.to_radians() * if k % 2 == 0 { 1.0 } else { -1.0 }
        } else {
            -0.2 * (t - 0.5)
        };
        let poly = ellipse(1.0, 0.5, 0.3, theta);
        tr.observe(t, &cell_shape(&r, &poly), &geo());
    }
    let period = 2.0 * PI / 0.2;
    let measured = tr
        .tumbling_period()
        .expect("two levels crossed in 20 time units");
    // The last crossing of θ = 0 is where the turn starts; the 1 % is the
    // interpolation between observations, as for Jeffery's orbit below.
    assert!(
        (measured / period - 1.0).abs() < 0.01,
        "tumbling period {measured} for {period}"
    );
}

/// A rigid b/a = 0.5 ellipse on Jeffery's orbit, tan θ = (b/a) tan(-a b k t
/// / (a² + b²)), observed every 0.05 time units at the steps `ks`; with the
/// orbit's period 2π (a² + b²)/(a b k).
fn jeffery_tracker(ks: std::ops::RangeInclusive<u32>) -> (CellTracker, f64) {
    let (a, b) = (1.0, 0.5);
    let period = 2.0 * PI * (a * a + b * b) / (a * b);
    let r = ring();
    let mut tr = CellTracker::default();
    for k in ks {
        let t = 0.05 * k as f64;
        let psi = -a * b * t / (a * a + b * b);
        // Unwrapped orientation: atan2 keeps the quadrant of ψ.
        let theta = (b * psi.sin()).atan2(a * psi.cos());
        // The membrane moves with the body: the material phase is fixed.
        let poly = ellipse(a, b, 0.3, theta);
        tr.observe(t, &cell_shape(&r, &poly), &geo());
    }
    (tr, period)
}

#[test]
fn tumbling_period_counts_the_first_half_turn_of_a_cell_first_seen_past_0() {
    // A cell seeded along the flow is first observed one interval later,
    // already below θ = 0, and only falls from there: it never crosses 0,
    // and a run that ends after one half-turn crosses only -π. The start is
    // the first level. Jeffery's orbit from θ = 0 at t = 0, observed from t =
    // 0.05 to just past T/2.
    let (tr, period) = jeffery_tracker(1..=180);
    let measured = tr
        .tumbling_period()
        .expect("the start and -π are two levels");
    // 1 %: the interpolation between observations, as for the full orbit.
    assert!(
        (measured / period - 1.0).abs() < 0.01,
        "tumbling period {measured} for Jeffery's {period}"
    );
}

#[test]
fn jeffery_period_of_a_tumbling_rigid_ellipse() {
    let (tr, period) = jeffery_tracker(0..=400);
    let measured = tr
        .tumbling_period()
        .expect("two crossings in 20 time units");
    assert!(
        (measured / period - 1.0).abs() < 0.01,
        "tumbling period {measured} for Jeffery's {period}"
    );
    assert_eq!(tr.motion(), "tumbling");
    assert!(
        tr.tank_treading_rate() < 0.01,
        "a rigid body does not tread"
    );
}

#[test]
fn half_turn_mean_is_the_mean_of_a_periodic_swing() {
    // Periodic treading (paper §3.1, Fig. 4): the membrane treads at φ̇ = 0.17
    // while the axis swings ±4° about 12° and L/B ±5 % about 5 with the
    // period of half a revolution, π/φ̇ (the rest shape repeats every half
    // turn). The final instant lies near the top of the swing; the mean over
    // the last half-turn is the centre line.
    let (omega, theta0, swing) = (0.17, 12f64, 4f64);
    let r = ring();
    let mut tr = CellTracker::default();
    let mut last_theta = 0.0;
    for k in 0..=800 {
        let t = 0.05 * k as f64;
        let s = (2.0 * omega * t + 0.7).sin();
        let theta = theta0 + swing * s;
        let a = 1.2 * (1.0 + 0.05 * s);
        let poly = ellipse(a, 0.24, -omega * t, theta.to_radians());
        tr.observe(t, &cell_shape(&r, &poly), &geo());
        last_theta = theta;
    }
    let m = tr
        .half_turn_mean()
        .expect("6.8 rad of phase in 40 time units");
    let span = m.window[1] - m.window[0];
    // The phase is exact to round-off, the window's start interpolated
    // between observations 0.05 apart: its length to 0.1 %.
    assert!(
        (span / (PI / omega) - 1.0).abs() < 1e-3,
        "window {span} for {}",
        PI / omega
    );
    // Trapezoids at 0.05 over a period of 18.5: the mean to 0.01°.
    assert!(
        (m.inclination_deg - theta0).abs() < 0.01,
        "θ mean {} for {theta0}",
        m.inclination_deg
    );
    assert!(
        (m.inclination_range_deg[0] - (theta0 - swing)).abs() < 0.01
            && (m.inclination_range_deg[1] - (theta0 + swing)).abs() < 0.01,
        "θ range {:?}",
        m.inclination_range_deg
    );
    // Node extents of a 96-gon: within 0.1 % of the axes.
    assert!(
        (m.aspect_ratio / 5.0 - 1.0).abs() < 1e-3,
        "L/B mean {}",
        m.aspect_ratio
    );
    // ΔP/P0 swings with L/B. Its mean over one period of the swing, taken
    // here from 2,000 evenly spaced shapes (midpoint rule), against the
    // tracker's trapezoids over the window: to 1 % of the swing's size.
    let dense = (0..2000)
        .map(|j| {
            let s = (2.0 * PI * (j as f64 + 0.5) / 2000.0).sin();
            let poly = ellipse(1.2 * (1.0 + 0.05 * s), 0.24, 0.0, 0.0);
            cell_shape(&r, &poly).perimeter_change
        })
        .collect::<Vec<f64>>();
    let want = dense.iter().sum::<f64>() / 2000.0;
    let size = m.perimeter_change_range[1] - m.perimeter_change_range[0];
    assert!(size > 0.01, "ΔP/P0 swings by {size}");
    assert!(
        (m.perimeter_change - want).abs() < 0.01 * size,
        "ΔP/P0 mean {} for {want}",
        m.perimeter_change
    );
    // Why the mean: the last instant is more than 3° off the centre line.
    assert!((last_theta - theta0).abs() > 3.0, "θ(end) {last_theta}");
}

#[test]
fn half_turn_mean_waits_for_half_a_turn() {
    // At φ̇ = 0.17 half a turn takes 18.5 time units: none in 15.
    let r = ring();
    let mut tr = CellTracker::default();
    for k in 0..=300 {
        let t = 0.05 * k as f64;
        let poly = ellipse(1.2, 0.24, -0.17 * t, 12f64.to_radians());
        tr.observe(t, &cell_shape(&r, &poly), &geo());
    }
    assert!(tr.half_turn_mean().is_none());
}

#[test]
fn previous_half_turn_mean_shows_a_drifting_centre_line() {
    // The swing of the test above with its centre line still rising at
    // 0.05°/time: a half-turn mean is then the centre line at the window's
    // middle, and the mean over the half-turn before it lies one window
    // length lower, by 0.05 π/φ̇ = 0.924°. That difference is what says a
    // half-turn mean has not settled.
    let (omega, theta0, swing, drift) = (0.17, 12f64, 4f64, 0.05);
    let r = ring();
    let mut tr = CellTracker::default();
    for k in 0..=800 {
        let t = 0.05 * k as f64;
        let s = (2.0 * omega * t + 0.7).sin();
        let theta = theta0 + drift * t + swing * s;
        let poly = ellipse(1.2, 0.24, -omega * t, theta.to_radians());
        tr.observe(t, &cell_shape(&r, &poly), &geo());
    }
    let last = tr.half_turn_mean().expect("6.8 rad of phase in 40");
    let prev = tr
        .previous_half_turn_mean()
        .expect("two half-turns in 40 time units");
    // The earlier window ends where the later starts, to one observation (0.05).
    assert!(
        (prev.window[1] - last.window[0]).abs() <= 0.05,
        "windows {:?} and {:?}",
        prev.window,
        last.window
    );
    let period = PI / omega;
    for m in [&last, &prev] {
        let mid = 0.5 * (m.window[0] + m.window[1]);
        // The mean of a linear centre line is its middle value; the swing
        // averages out over the period to the trapezoids' 0.01°.
        let want = theta0 + drift * mid;
        assert!(
            (m.inclination_deg - want).abs() < 0.01,
            "θ mean {} over {:?} for {want}",
            m.inclination_deg,
            m.window
        );
    }
    let step = last.inclination_deg - prev.inclination_deg;
    // One window apart, less the one-observation gap between them.
    assert!(
        (step - drift * period).abs() < 0.01,
        "drift between half-turns {step} for {}",
        drift * period
    );
}

#[test]
fn axial_thickness_and_rim_curvature_of_an_ellipse() {
    // Semi-axes 1 and 0.4: through the centroid along x the ellipse is 2 long
    // with its long axis along the flow and 0.8 across it; its largest
    // curvature, at the long axis' ends, is a/b² = 6.25 either way. The three-
    // point circles through 96 nodes read it to within 1 % (they sample the
    // curvature over ±2π/96 of the parameter).
    let r = ring();
    for (theta, thickness) in [(0.0, 2.0), (PI / 2.0, 0.8)] {
        let s = cell_shape(&r, &ellipse(1.0, 0.4, 0.0, theta));
        assert!(
            (s.axial_thickness - thickness).abs() < 1e-9,
            "axial thickness {} against {thickness}",
            s.axial_thickness
        );
        assert!(
            (s.rim_curvature / 6.25 - 1.0).abs() < 0.01,
            "rim curvature {} against 6.25",
            s.rim_curvature
        );
    }
}

/// Particles at rest at the given places, of the given kinds, each with the
/// given density error `ρ/ρ0 - 1`.
fn state_of(parts: &[(DVec2, rbc_sph::state::Kind, f64)], rho0: f64) -> rbc_sph::state::State {
    let n = parts.len();
    rbc_sph::state::State {
        pos: parts.iter().map(|p| p.0).collect(),
        vel: vec![DVec2::ZERO; n],
        rho: parts.iter().map(|p| rho0 * (1.0 + p.2)).collect(),
        p: vec![0.0; n],
        kind: parts.iter().map(|p| p.1 as u32).collect(),
        id: (0..n as u32).collect(),
        time: 0.0,
        step: 0,
    }
}

/// Each particle's density error goes to its region: membrane nodes; fluid
/// closer than `2h` to a node (across the periodic seam too); fluid farther
/// away. Walls go nowhere. Every particle is given an error of its own, so a
/// particle counted in the wrong region changes that region's maximum.
#[test]
fn density_error_by_region_sorts_particles_by_their_distance_to_the_membrane() {
    use rbc_sph::analysis::density_error_regions;
    use rbc_sph::scene::{seed, Scene};
    use rbc_sph::state::{Kind, State};
    let scene = Scene::load(std::path::Path::new("cases/shear-coarse.toml"), &[]).unwrap();
    let geo = seed::geometry(&scene);
    let (h, rho0) = (scene.h, scene.file.fluid.density);
    let len = geo.length;
    // (position, kind, density error): the two nodes sit beside the seam at x = 0.
    let parts: [(DVec2, Kind, f64); 8] = [
        (dvec2(0.05, 2.0), Kind::Membrane, 0.010),
        (dvec2(0.05, 2.0 + 0.5 * h), Kind::Membrane, -0.002),
        (dvec2(len - 1.5 * h + 0.05, 2.0), Kind::Plasma, 0.030), // 1.5h across the seam
        (dvec2(0.05 + 1.9 * h, 2.0), Kind::Cytoplasm, -0.020),
        (dvec2(0.05 + 2.1 * h, 2.0 - 0.1 * h), Kind::Plasma, -0.050), // just past 2h
        (dvec2(len - 2.2 * h + 0.05, 2.0), Kind::Plasma, 0.004),      // past 2h across the seam
        (dvec2(4.0, 2.0), Kind::Cytoplasm, 0.040),
        (dvec2(4.0, 0.0), Kind::Wall, 0.500),
    ];
    let s = state_of(&parts, rho0);
    let e = |k: usize| (s.rho[k] / rho0 - 1.0).abs();
    let d = density_error_regions(&scene, &geo, &s).expect("the state has membrane nodes");
    assert_eq!(d.membrane, e(0), "the larger node error, 1 %");
    assert_eq!(
        d.near_membrane,
        e(2),
        "3 % at 1.5h across the seam beats 2 % at 1.9h"
    );
    assert_eq!(
        d.away,
        e(4),
        "5 % just past 2h; the wall's 50 % is not counted"
    );
    let fluid_only = State {
        kind: vec![Kind::Plasma as u32; s.len()],
        ..s.clone()
    };
    assert!(
        density_error_regions(&scene, &geo, &fluid_only).is_none(),
        "no membrane, no regions"
    );
}

/// The root mean square density error is taken over the moving particles
/// (fluid and membrane) alone, beside the largest: four particles with errors
/// +2 %, -1 %, +1 % and -2 % give sqrt((4 + 1 + 1 + 4)/4) % = 1.581 %, and a
/// wall at +50 % changes neither figure.
#[test]
fn rms_density_error_is_over_the_moving_particles() {
    use rbc_sph::analysis::flow_metrics;
    use rbc_sph::scene::{seed, Scene};
    use rbc_sph::state::Kind;
    let scene = Scene::load(std::path::Path::new("cases/shear-coarse.toml"), &[]).unwrap();
    let geo = seed::geometry(&scene);
    let rho0 = scene.file.fluid.density;
    let parts: [(DVec2, Kind, f64); 5] = [
        (dvec2(1.0, 1.0), Kind::Plasma, 0.02),
        (dvec2(2.0, 1.0), Kind::Cytoplasm, -0.01),
        (dvec2(3.0, 1.0), Kind::Membrane, 0.01),
        (dvec2(4.0, 1.0), Kind::Plasma, -0.02),
        (dvec2(4.0, 0.0), Kind::Wall, 0.5),
    ];
    let s = state_of(&parts, rho0);
    let m = flow_metrics(&scene, &geo, &s);
    let exact = (10.0f64 / 4.0).sqrt() * 0.01;
    assert!(
        (m.rms_density_error - exact).abs() < 1e-12,
        "rms {} against {exact}",
        m.rms_density_error
    );
    assert!(
        (m.max_density_error - 0.02).abs() < 1e-12,
        "largest {} against 2 % (the wall's 50 % left out)",
        m.max_density_error
    );
}
