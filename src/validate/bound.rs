//! Validation as data: a [`Bound`] prints itself and checks a measured
//! [`Value`], and [`SPECS`] holds every check's bound under a stable id, so
//! that the table `validate` prints and the README's "Results at a glance"
//! ([`GLANCE`], checked by `tests/docs_links.rs`) read the same bounds.

use std::fmt;

/// How a bound's numbers are written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unit {
    /// A bare number.
    Plain,
    /// A fraction, written as a percentage.
    Pct,
    /// A fraction of the flow's peak speed, as a percentage.
    PctOfPeak,
    /// Degrees.
    Deg,
    /// Lengths in the cell radius `a`.
    A,
    /// Lengths in the particle spacing `dx`.
    Dx,
    /// Speeds in the sound speed `c`.
    C,
}

/// A number as short as it reads exactly (`0.05`, `1e-3` below 0.01).
fn short(v: f64) -> String {
    if v != 0.0 && v.abs() < 0.01 {
        let t = format!("{v:e}");
        return t;
    }
    let t = format!("{v:.6}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

impl Unit {
    /// `v` in this unit, with its sign when `signed`.
    pub fn show(self, v: f64, signed: bool) -> String {
        let sign = if signed && v > 0.0 { "+" } else { "" };
        match self {
            Unit::Plain => format!("{sign}{}", short(v)),
            Unit::Pct => format!("{sign}{} %", short(100.0 * v)),
            Unit::PctOfPeak => format!("{sign}{} % of peak", short(100.0 * v)),
            Unit::Deg => format!("{sign}{}°", short(v)),
            Unit::A => format!("{sign}{} a", short(v)),
            Unit::Dx => format!("{sign}{} dx", short(v)),
            Unit::C => format!("{sign}{} c", short(v)),
        }
    }
}

/// A bound on a measured [`Value`].
#[derive(Debug, Clone, PartialEq)]
pub enum Bound {
    /// Within a fraction `tol` of `target`: `6.22 ± 15 %`.
    Relative {
        /// The value aimed at.
        target: f64,
        /// The relative tolerance.
        tol: f64,
    },
    /// Within `tol` of `target`: `13° ± 4°`.
    Absolute {
        /// The value aimed at.
        target: f64,
        /// The tolerance.
        tol: f64,
        /// Their unit.
        unit: Unit,
    },
    /// Within a fraction `tol` of a reference the check measures beside the
    /// value ([`Value::Against`]), named `of`: `Jeffery ± 10 %`.
    RelativeTo {
        /// The reference's name.
        of: &'static str,
        /// The relative tolerance.
        tol: f64,
    },
    /// In `[lo, hi]`: `+2 % to +5 %`.
    Range {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Their unit (written signed).
        unit: Unit,
    },
    /// `≤ max`.
    AtMost(f64, Unit),
    /// `< max`.
    Below(f64, Unit),
    /// `≥ min`.
    AtLeast(f64, Unit),
    /// `> min`.
    Above(f64, Unit),
    /// Every one of several figures `≤ max` (the value is their largest).
    EachAtMost(f64, Unit),
    /// Every one of several figures `> min` (the value is their smallest).
    EachAbove(f64, Unit),
    /// `≤` a reference the check measures ([`Value::Against`]), named `of`,
    /// or `floor`, whichever is larger.
    AtMostRefOr {
        /// The reference's name.
        of: &'static str,
        /// The floor.
        floor: f64,
        /// Its unit.
        unit: Unit,
    },
    /// Exactly this number: a count, say.
    Equals(f64),
    /// Exactly this text: a motion, say.
    Is(&'static str),
    /// A series of values, each larger than the one before.
    Rising,
    /// A series of values, each smaller than the one before.
    Falling,
    /// [`Bound::Falling`], with the mean order per halving at least this.
    FallingAtOrder(f64),
    /// A condition the group evaluates ([`Value::Holds`]), stated in words.
    Holds(&'static str),
    /// Every one of these, each on its own part of a [`Value::All`].
    All(&'static [Bound]),
}

/// What a check measured, for its bound.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number.
    Num(f64),
    /// A measured number and the reference it is held against.
    Against(f64, f64),
    /// A word (a motion).
    Text(String),
    /// A series (resolutions, a sweep).
    Series(Vec<f64>),
    /// Whether a condition stated by a [`Bound::Holds`] holds.
    Holds(bool),
    /// One value per part of a [`Bound::All`].
    All(Vec<Value>),
    /// Nothing to measure (a run too short); fails every bound.
    Missing,
}

impl Bound {
    /// Whether `v` meets the bound (NaN meets none).
    pub fn holds(&self, v: &Value) -> bool {
        use Bound as B;
        use Value as V;
        match (self, v) {
            (B::Relative { target, tol }, V::Num(x)) => (x / target - 1.0).abs() <= *tol,
            (B::Absolute { target, tol, .. }, V::Num(x)) => (x - target).abs() <= *tol,
            (B::RelativeTo { tol, .. }, V::Against(x, r)) => (x / r - 1.0).abs() <= *tol,
            (B::Range { lo, hi, .. }, V::Num(x)) => (*lo..=*hi).contains(x),
            (B::AtMost(m, _) | B::EachAtMost(m, _), V::Num(x)) => x <= m,
            (B::Below(m, _), V::Num(x)) => x < m,
            (B::AtLeast(m, _), V::Num(x)) => x >= m,
            (B::Above(m, _) | B::EachAbove(m, _), V::Num(x)) => x > m,
            (B::AtMostRefOr { floor, .. }, V::Against(x, r)) => *x <= r.max(*floor),
            (B::Equals(e), V::Num(x)) => x == e,
            (B::Is(t), V::Text(s)) => s == t,
            (B::Rising, V::Series(s)) => s.windows(2).all(|w| w[1] > w[0]),
            (B::Falling, V::Series(s)) => s.windows(2).all(|w| w[1] < w[0]),
            (B::FallingAtOrder(o), V::Series(s)) => B::Falling.holds(v) && order(s) >= *o,
            (B::Holds(_), V::Holds(b)) => *b,
            (B::All(bs), V::All(vs)) => {
                bs.len() == vs.len() && bs.iter().zip(vs).all(|(b, v)| b.holds(v))
            }
            _ => false,
        }
    }
}

/// The mean order per halving of a series of errors at halving spacings.
pub fn order(errs: &[f64]) -> f64 {
    (errs[0] / errs[errs.len() - 1]).log2() / (errs.len() - 1).max(1) as f64
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use Bound as B;
        match self {
            B::Relative { target, tol } => {
                write!(f, "{} ± {}", short(*target), Unit::Pct.show(*tol, false))
            }
            B::Absolute { target, tol, unit } => {
                write!(
                    f,
                    "{} ± {}",
                    unit.show(*target, false),
                    unit.show(*tol, false)
                )
            }
            B::RelativeTo { of, tol } => write!(f, "{of} ± {}", Unit::Pct.show(*tol, false)),
            B::Range { lo, hi, unit } => {
                write!(f, "{} to {}", unit.show(*lo, true), unit.show(*hi, true))
            }
            B::AtMost(m, u) => write!(f, "≤ {}", u.show(*m, false)),
            B::Below(m, u) => write!(f, "< {}", u.show(*m, false)),
            B::AtLeast(m, u) => write!(f, "≥ {}", u.show(*m, false)),
            B::Above(m, u) => write!(f, "> {}", u.show(*m, false)),
            B::EachAtMost(m, u) => write!(f, "each ≤ {}", u.show(*m, false)),
            B::EachAbove(m, u) => write!(f, "each > {}", u.show(*m, false)),
            B::AtMostRefOr { of, floor, unit } => {
                write!(f, "≤ {of} or {}", unit.show(*floor, false))
            }
            B::Equals(e) => write!(f, "{}", short(*e)),
            B::Is(t) => write!(f, "{t}"),
            B::Rising => write!(f, "strictly increasing"),
            B::Falling => write!(f, "strictly decreasing"),
            B::FallingAtOrder(o) => write!(f, "strictly decreasing, order ≥ {}", short(*o)),
            B::Holds(text) => write!(f, "{text}"),
            B::All(bs) => {
                let parts: Vec<String> = bs.iter().map(|b| b.to_string()).collect();
                write!(f, "{}", parts.join(", "))
            }
        }
    }
}

/// One check's bound under its id, and whether a miss is a known limit of
/// the model (reported with its figure, not counted as a failure;
/// docs/validation.md and docs/cell.md explain each).
#[derive(Debug)]
pub struct Spec {
    /// Stable id: `group.what`.
    pub id: &'static str,
    /// The bound.
    pub bound: Bound,
    /// A miss is a known limit.
    pub known_limit: bool,
}

const fn spec(id: &'static str, bound: Bound) -> Spec {
    Spec {
        id,
        bound,
        known_limit: false,
    }
}

const fn known(id: &'static str, bound: Bound) -> Spec {
    Spec {
        id,
        bound,
        known_limit: true,
    }
}

/// The tolerance of the GPU against its CPU twin on the coarse paper scenes
/// (the whole-run parity of tests/gpu_parity.rs).
const TWIN: f64 = 5e-3;

/// Every check's bound. The exact flows first (`validate`), then the cell
/// groups (`validate --cells`).
pub static SPECS: &[Spec] = &[
    spec("flow.steady", Bound::AtMost(0.01, Unit::PctOfPeak)),
    spec("flow.profile", Bound::AtMost(0.02, Unit::PctOfPeak)),
    spec(
        "flow.conserved",
        Bound::All(&[Bound::Holds("mass equal"), Bound::Equals(0.0)]),
    ),
    spec("poiseuille.converges", Bound::Falling),
    // Couette's linear profile is exact for the interior sums; its error is
    // the lattice-sum error at the walls, set by h/dx and not by dx.
    known("couette.converges", Bound::Falling),
    spec("couette.wide_kernel", Bound::FallingAtOrder(0.8)),
    spec("taylor_green.early", Bound::AtMost(0.05, Unit::Pct)),
    // The plain scheme loses the lattice at the stagnation points from t ≈ 0.12.
    known("taylor_green.late", Bound::AtMost(0.05, Unit::Pct)),
    spec("rest.speed", Bound::Below(1e-3, Unit::C)),
    spec("rest.density", Bound::Below(0.01, Unit::Pct)),
    spec("cell_rest.steps", Bound::AtLeast(100_000.0, Unit::Plain)),
    spec("cell_rest.perimeter", Bound::AtMost(1e-3, Unit::Pct)),
    spec("cell_rest.area", Bound::AtMost(5e-3, Unit::Pct)),
    spec("leakage", Bound::Equals(0.0)),
    spec(
        "shear.aspect",
        Bound::Relative {
            target: 6.22,
            tol: 0.15,
        },
    ),
    spec(
        "shear.inclination",
        Bound::Absolute {
            target: 13.0,
            tol: 4.0,
            unit: Unit::Deg,
        },
    ),
    spec("shear.motion", Bound::Is("tank-treading")),
    spec(
        "shear.omega",
        Bound::Relative {
            target: 0.163,
            tol: 0.25,
        },
    ),
    spec(
        "shear.perimeter",
        Bound::Range {
            lo: 0.02,
            hi: 0.05,
            unit: Unit::Pct,
        },
    ),
    spec("shear.density", Bound::Below(0.01, Unit::Pct)),
    spec("g_sweep.aspect", Bound::Rising),
    spec("g_sweep.inclination", Bound::Falling),
    spec("knobs.re", Bound::EachAtMost(0.03, Unit::Pct)),
    spec("knobs.dx", Bound::EachAtMost(0.05, Unit::Pct)),
    // The seeding's scatter must stay under the smaller knob bound for the
    // instants to resolve the knobs.
    spec("knobs.seeding", Bound::EachAtMost(0.03, Unit::Pct)),
    spec(
        "steady.half_turns",
        Bound::Holds("a half-turn mean in every run"),
    ),
    spec(
        "steady.settled",
        Bound::Holds("each step larger than the drifts at its ends together"),
    ),
    spec(
        "backends.instant",
        Bound::All(&[
            Bound::EachAtMost(TWIN, Unit::Pct),
            Bound::Is("same motion and leakage"),
        ]),
    ),
    spec("backends.means", Bound::EachAtMost(TWIN, Unit::Pct)),
    spec("backends.positions", Bound::AtMost(1e-3, Unit::Dx)),
    spec("backends.control", Bound::Above(TWIN, Unit::Pct)),
    spec(
        "backends.control_means",
        Bound::AtMostRefOr {
            of: "the control's largest",
            floor: TWIN,
            unit: Unit::Pct,
        },
    ),
    spec("tumbling.motion", Bound::Is("tumbling")),
    spec("channel.depth", Bound::Above(0.0, Unit::A)),
    spec("channel.off_axis", Bound::AtMost(0.05, Unit::A)),
    spec("channel.perimeter", Bound::Below(0.03, Unit::Pct)),
    spec("channel.steady", Bound::EachAtMost(0.02, Unit::Pct)),
    spec("channel_variants.deeper", Bound::Above(0.01, Unit::Pct)),
    spec(
        "channel_variants.pointed",
        Bound::EachAbove(0.01, Unit::Pct),
    ),
    spec(
        "suspension.eta",
        Bound::Holds("> 1 in every run, rising with H at every width"),
    ),
    spec("suspension.fahraeus", Bound::Holds("< 1 in every run")),
    spec(
        "suspension.layer_width",
        Bound::Holds("thicker in wider channels at each H"),
    ),
    spec(
        "suspension.layer_hematocrit",
        Bound::Holds("thinner at the higher H at every width"),
    ),
    spec("suspension.steady", Bound::Holds("every run")),
    spec("suspension.margination", Bound::AtLeast(3.0, Unit::Plain)),
    spec(
        "rings.omega",
        Bound::Relative {
            target: 0.5,
            tol: 0.05,
        },
    ),
    spec(
        "rings.jeffery",
        Bound::RelativeTo {
            of: "Jeffery",
            tol: 0.10,
        },
    ),
];

/// The spec of an id; every id a group uses is in [`SPECS`] (a test walks them).
pub fn spec_of(id: &str) -> &'static Spec {
    SPECS
        .iter()
        .find(|s| s.id == id)
        .unwrap_or_else(|| panic!("no validation spec {id:?}"))
}

/// The README's "Results at a glance" rows that `validate` backs: each
/// row's first words and the checks whose bounds its bound column lists,
/// in order (`rbc-sph validate --glance` prints the column).
pub static GLANCE: &[(&str, &[&str])] = &[
    (
        "fluid solver against exact flows",
        &[
            "flow.steady",
            "flow.profile",
            "poiseuille.converges",
            "couette.wide_kernel",
            "taylor_green.early",
        ],
    ),
    (
        "cell at rest",
        &["cell_rest.perimeter", "cell_rest.area", "leakage"],
    ),
    (
        "shear, paper's resolution: L/B",
        &["shear.aspect", "shear.inclination", "shear.omega"],
    ),
    (
        "the same: perimeter change",
        &["shear.perimeter", "shear.density"],
    ),
    ("tumbling at", &["tumbling.motion", "leakage"]),
    ("G sweep", &["g_sweep.aspect", "g_sweep.inclination"]),
    (
        "channel, paper's resolution",
        &["channel.depth", "channel.off_axis", "channel.perimeter"],
    ),
    (
        "channel's variants",
        &["channel_variants.deeper", "channel_variants.pointed"],
    ),
    ("contraction", &["leakage"]),
    ("circular ring", &["rings.omega"]),
    ("stiff ellipse", &["rings.jeffery"]),
    ("Re halved; dx", &["knobs.re", "knobs.dx"]),
    ("paper scenes' coarse twins", &["backends.instant"]),
    (
        "suspension study",
        &[
            "suspension.eta",
            "suspension.fahraeus",
            "suspension.layer_width",
            "suspension.layer_hematocrit",
            "suspension.margination",
        ],
    ),
];

/// A glance row's bound column: its checks' bounds, joined by `; `.
pub fn glance_bounds(ids: &[&str]) -> String {
    let parts: Vec<String> = ids.iter().map(|id| spec_of(id).bound.to_string()).collect();
    parts.join("; ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each bound prints as it checks: the number in the text is the one
    /// compared, at its edge and just past it.
    #[test]
    fn bounds_print_and_check_the_same_numbers() {
        let lb = &spec_of("shear.aspect").bound;
        assert_eq!(lb.to_string(), "6.22 ± 15 %");
        assert!(lb.holds(&Value::Num(6.22 * 1.15)));
        assert!(!lb.holds(&Value::Num(6.22 * 1.151)));
        let th = &spec_of("shear.inclination").bound;
        assert_eq!(th.to_string(), "13° ± 4°");
        assert!(th.holds(&Value::Num(9.0)) && !th.holds(&Value::Num(8.99)));
        let p = &spec_of("shear.perimeter").bound;
        assert_eq!(p.to_string(), "+2 % to +5 %");
        assert!(p.holds(&Value::Num(0.05)) && !p.holds(&Value::Num(0.0501)));
        assert_eq!(spec_of("rest.speed").bound.to_string(), "< 1e-3 c");
        assert_eq!(spec_of("flow.steady").bound.to_string(), "≤ 1 % of peak");
        assert_eq!(spec_of("cell_rest.steps").bound.to_string(), "≥ 100000");
        assert_eq!(spec_of("leakage").bound.to_string(), "0");
        assert!(!spec_of("leakage").bound.holds(&Value::Num(1.0)));
        assert!(!lb.holds(&Value::Num(f64::NAN)), "NaN meets no bound");
        assert!(!lb.holds(&Value::Missing));
    }

    /// The series bounds are strict; the order bound needs both.
    #[test]
    fn series_bounds_are_strict() {
        assert!(Bound::Rising.holds(&Value::Series(vec![4.62, 5.8, 8.09])));
        assert!(!Bound::Falling.holds(&Value::Series(vec![11.92, 11.63, 11.63])));
        let b = &spec_of("couette.wide_kernel").bound;
        assert_eq!(b.to_string(), "strictly decreasing, order ≥ 0.8");
        assert!(b.holds(&Value::Series(vec![0.366, 0.179, 0.089])));
        assert!(
            !b.holds(&Value::Series(vec![0.366, 0.3, 0.29])),
            "order 0.17"
        );
        let both = &spec_of("backends.instant").bound;
        assert_eq!(both.to_string(), "each ≤ 0.5 %, same motion and leakage");
        let same = Value::Text("same motion and leakage".into());
        assert!(both.holds(&Value::All(vec![Value::Num(0.004), same.clone()])));
        assert!(!both.holds(&Value::All(vec![Value::Num(0.006), same])));
    }

    /// Ids are unique, and every glance row names known ids.
    #[test]
    fn ids_are_unique_and_glance_rows_name_known_ones() {
        for (k, s) in SPECS.iter().enumerate() {
            assert!(SPECS[..k].iter().all(|o| o.id != s.id), "{} twice", s.id);
        }
        for (_, ids) in GLANCE {
            for id in *ids {
                assert!(SPECS.iter().any(|s| s.id == *id), "{id}");
            }
        }
    }
}
