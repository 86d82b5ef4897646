//! The scene parser never panics: arbitrary text, arbitrary overrides of
//! real keys, and mangled real files all come back as Ok or a one-line Err.

use proptest::prelude::*;
use rbc_sph::Scene;

const CASES: [&str; 4] = [
    include_str!("../cases/shear.toml"),
    include_str!("../cases/channel.toml"),
    include_str!("../cases/contraction.toml"),
    include_str!("../cases/poiseuille.toml"),
];

const KEYS: [&str; 16] = [
    "resolution.dx",
    "resolution.h_over_dx",
    "domain.length",
    "domain.height",
    "domain.periodic_x",
    "fluid.viscosity",
    "fluid.reynolds",
    "fluid.delta",
    "flow.type",
    "flow.shear_rate",
    "membrane.G",
    "membrane.EB",
    "cell.0.center",
    "cell.0.nodes",
    "run.until",
    "walls.layers",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:e}")),
        (-5i64..1000).prop_map(|v| v.to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-0.0".to_string()),
        Just("true".to_string()),
        Just("\"text\"".to_string()),
        Just("[1.0, 2.0]".to_string()),
        Just("[]".to_string()),
        Just("{ a = 1 }".to_string()),
        "[a-z0-9.=\\[\\]\" ]{0,12}",
    ]
}

fn check(r: rbc_sph::Result<Scene>) {
    if let Err(e) = r {
        let m = e.to_string();
        assert!(!m.contains('\n'), "multi-line error: {m}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,400}") {
        check(Scene::from_str(&text, "fuzz.toml", &[]));
    }

    #[test]
    fn arbitrary_overrides_never_panic(case in 0usize..4, k in 0usize..16, v in value(), k2 in 0usize..16, v2 in value()) {
        let ov = vec![format!("{}={v}", KEYS[k]), format!("{}={v2}", KEYS[k2])];
        check(Scene::from_str(CASES[case], "fuzz.toml", &ov));
    }

    #[test]
    fn mangled_files_never_panic(case in 0usize..4, cut in 0usize..2000, junk in "[\\[\\]=\"a-z0-9.\\n ]{0,20}") {
        let t = CASES[case];
        let at = cut.min(t.len());
        let at = (0..=at).rev().find(|&i| t.is_char_boundary(i)).unwrap_or(0);
        let text = format!("{}{junk}{}", &t[..at], &t[at..]);
        check(Scene::from_str(&text, "fuzz.toml", &[]));
    }
}
