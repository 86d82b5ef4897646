//! What the run writes for people to look at: PNG frames decode to the asked
//! size with the membrane where the metrics say the cell is; CPU and GPU
//! frames of the same run agree; VTK files read back with every field.

use rbc_sph::backend::Backend;
use rbc_sph::gpu::render::FrameRenderer;
use rbc_sph::output::frames::{decorate, layout, rasterise, render, ColorBy, MEMBRANE_COLOR};
use rbc_sph::run::{run, BackendChoice, RunOptions};
use rbc_sph::scene::{seed, Scene};

fn coarse_shear() -> Scene {
    Scene::from_str(
        include_str!("../cases/shear-coarse.toml"),
        "shear-coarse.toml",
        &[],
    )
    .unwrap()
}

#[test]
fn frames_show_the_cell_where_the_metrics_put_it() {
    let dir = tempfile::tempdir().unwrap();
    let scene = coarse_shear();
    let opts = RunOptions {
        until: Some(0.5),
        out: Some(dir.path().join("run")),
        frames: 5,
        frame_size: (800, 400),
        ..RunOptions::default()
    };
    let o = run(&scene, &opts).unwrap();
    let mut frames: Vec<_> = std::fs::read_dir(dir.path().join("run/frames"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    frames.sort();
    assert!(frames.len() >= 5, "{} frames", frames.len());
    let img = image::open(frames.last().unwrap()).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (800, 400));
    // Centroid of membrane-coloured pixels against the metrics' centroid.
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for (x, y, p) in img.enumerate_pixels() {
        if p.0 == MEMBRANE_COLOR {
            sx += x as f64 + 0.5;
            sy += y as f64 + 0.5;
            n += 1.0;
        }
    }
    assert!(n > 100.0, "membrane pixels: {n}");
    let geo = seed::geometry(&scene);
    let c = o.summary.metrics.cells[0].centroid;
    let ext = [geo.hi[0] - geo.lo[0], geo.hi[1] - geo.lo[1]];
    let scale = (800.0 / ext[0]).min(400.0 / ext[1]);
    let px = (
        (c[0] - geo.lo[0]) * scale,
        400.0 - (0.5 * (400.0 - ext[1] * scale) + (c[1] - geo.lo[1]) * scale),
    );
    let d = ((sx / n - px.0).powi(2) + (sy / n - px.1).powi(2)).sqrt();
    // The curve's pixel centroid is the perimeter centroid, not the area one;
    // for this near-symmetric cell they differ by well under 4 px (0.05 a);
    // the marker disk hides a few membrane pixels at one tip (~1-2 px shift).
    assert!(
        d < 4.0,
        "membrane pixels centred {d:.1} px from the cell centroid ({:.1},{:.1}) vs ({:.1},{:.1})",
        sx / n,
        sy / n,
        px.0,
        px.1
    );
}

#[test]
fn cpu_and_gpu_frames_of_one_run_agree() {
    let scene = coarse_shear();
    let geo = seed::geometry(&scene);
    let (s0, rings) = seed::seed(&scene);
    let plan = rbc_sph::Plan::new(&scene, &rings, &s0, &geo);
    let prm = rbc_sph::params::Params::new(&scene);
    let mut cpu = rbc_sph::cpu::CpuBackend::new(geo, prm, plan.clone(), rings.clone(), s0.clone());
    let ctx = rbc_sph::gpu::GpuContext::new().expect("a GPU adapter (software in CI)");
    let mut gpu = rbc_sph::gpu::GpuBackend::new(ctx, geo, prm, plan, &rings, &s0).unwrap();
    cpu.advance(200).unwrap();
    gpu.advance(200).unwrap();
    // What each backend writes: the CPU rasteriser on the CPU state, the GPU
    // render pass on the GPU state.
    let renderer = FrameRenderer::new((600, 300)).unwrap();
    for color in [ColorBy::Kind, ColorBy::Speed] {
        let a = render(&geo, &rings, &cpu.state(), (600, 300), color, scene.dx());
        let l = layout(
            &geo,
            &rings,
            &gpu.state(),
            (600, 300),
            (color, scene.dx()),
            &[],
        );
        let mut b = renderer.rasterise(&l).unwrap();
        decorate(&mut b, &l);
        // Measure: the share of pixels whose colour differs by more than 8 in any channel.
        let differ = a
            .pixels()
            .zip(b.pixels())
            .filter(|(p, q)| p.0.iter().zip(q.0.iter()).any(|(x, y)| x.abs_diff(*y) > 8))
            .count();
        let share = differ as f64 / (600.0 * 300.0);
        eprintln!(
            "{color:?}: {:.3} % of pixels differ by more than 8",
            100.0 * share
        );
        assert!(
            share < 0.005,
            "{color:?}: {:.3} % of pixels differ",
            100.0 * share
        );
    }
}

#[test]
fn vtk_files_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let scene = coarse_shear();
    let out = dir.path().join("run");
    let opts = RunOptions {
        until: Some(0.2),
        out: Some(out.clone()),
        vtk: 2,
        backend: BackendChoice::Cpu,
        ..RunOptions::default()
    };
    let o = run(&scene, &opts).unwrap();
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    let files: Vec<&str> = pvd
        .lines()
        .filter_map(|l| l.split("file=\"").nth(1))
        .map(|f| f.trim_end_matches("\"/>"))
        .collect();
    assert!(files.len() >= 2, "{pvd}");
    let text = std::fs::read_to_string(out.join(files.last().unwrap())).unwrap();
    let attr = |name: &str| -> usize {
        let at = text.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        text[at..].split('"').next().unwrap().parse().unwrap()
    };
    let n = o.summary.particles;
    let nodes = o.summary.membrane_nodes;
    assert_eq!(attr("NumberOfVerts"), n);
    assert_eq!(attr("NumberOfPoints"), n + nodes);
    assert_eq!(attr("NumberOfLines"), 1);
    for (field, comps) in [
        ("kind", 1),
        ("id", 1),
        ("velocity", 3),
        ("pressure", 1),
        ("density", 1),
    ] {
        let start = text
            .find(&format!("Name=\"{field}\""))
            .unwrap_or_else(|| panic!("no {field}"));
        let body = &text[start..];
        let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
        let count = body.split_whitespace().count();
        assert_eq!(count, comps * (n + nodes), "{field}");
        assert!(
            body.split_whitespace()
                .all(|v| v.parse::<f64>().is_ok_and(f64::is_finite)),
            "{field} has a bad value"
        );
    }
}

#[test]
fn figure_stacks_frames_and_plots_profiles() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    let scene = Scene::from_str(
        include_str!("../cases/poiseuille.toml"),
        "poiseuille.toml",
        &[],
    )
    .unwrap();
    let opts = RunOptions {
        until: Some(0.2),
        out: Some(out.clone()),
        frames: 10,
        frame_size: (300, 200),
        ..RunOptions::default()
    };
    run(&scene, &opts).unwrap();
    let written = rbc_sph::figure::figures(&out).unwrap();
    assert!(
        written.iter().any(|p| p.ends_with("figure.png")),
        "{written:?}"
    );
    assert!(
        written.iter().any(|p| p.ends_with("profiles.png")),
        "{written:?}"
    );
    // Not a paper scene: five frames evenly over the run, stacked with 4 px gaps.
    let fig = image::open(out.join("figure.png")).unwrap().to_rgb8();
    assert_eq!(fig.dimensions(), (300, 5 * (200 + 4)));
    // The profile samples at 0.0225, 0.045, 0.1125 and the end: 4 profiles of 40 rows.
    let csv = std::fs::read_to_string(out.join("profiles.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4 * 40, "{}", csv.lines().count());
    // The plots decode, and their axes carry tick labels: in the band under
    // each plot, the dark (text) pixels form one group of columns per tick
    // label plus the axis title, at least six in all (an axis drawn with
    // only its title would give one).
    let prof = image::open(out.join("profiles.png")).unwrap().to_rgb8();
    let h = prof.height();
    let groups = text_groups(&prof, (h - 52)..(h - 12));
    assert!(
        groups >= 6,
        "{groups} groups of text under the profile plot"
    );
    let metrics = image::open(out.join("metrics.png")).unwrap().to_rgb8();
    // Poiseuille's panels: the largest and root-mean-square density errors
    // and the L∞ error, 220 px each.
    assert_eq!(metrics.dimensions(), (760, 3 * 220));
    for k in 1..=3 {
        let groups = text_groups(&metrics, (220 * k - 46)..(220 * k - 10));
        assert!(groups >= 6, "panel {k}: {groups} groups of text under it");
    }
}

/// The number of runs of adjacent columns that hold a dark grey pixel (text:
/// r = g = b < 100) within `rows`, gaps of up to 6 px joining a run.
fn text_groups(img: &image::RgbImage, rows: std::ops::Range<u32>) -> usize {
    let dark = |x: u32| {
        rows.clone().any(|y| {
            let p = img.get_pixel(x, y).0;
            p[0] < 100 && p[0] == p[1] && p[1] == p[2]
        })
    };
    let (mut groups, mut gap) = (0, usize::MAX);
    for x in 0..img.width() {
        if dark(x) {
            if gap > 6 {
                groups += 1;
            }
            gap = 0;
        } else {
            gap = gap.saturating_add(1);
        }
    }
    groups
}

#[test]
fn gpu_render_pass_fills_the_same_pixels_as_the_cpu_rasteriser() {
    // One state, one layout, two rasterisers: the render pass keeps a pixel
    // when its centre lies within r of the shape's segment, as the CPU does,
    // but in f32; only pixel centres within f32 rounding (~1e-4 px) of an
    // edge may fall the other way, so all but a few pixels must be equal.
    let scene = coarse_shear();
    let geo = seed::geometry(&scene);
    let (s0, rings) = seed::seed(&scene);
    for (size, color) in [((800, 400), ColorBy::Kind), ((517, 263), ColorBy::Pressure)] {
        let l = layout(&geo, &rings, &s0, size, (color, scene.dx()), &[]);
        let a = rasterise(&l);
        let b = FrameRenderer::new(size).unwrap().rasterise(&l).unwrap();
        assert_eq!(b.dimensions(), size);
        let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
        let total = (size.0 * size.1) as usize;
        eprintln!("{color:?} {size:?}: {differ} of {total} pixels differ");
        assert!(
            differ * 10_000 < total,
            "{color:?} {size:?}: {differ} of {total} pixels differ"
        );
        // The picture is not blank: the membrane colour is there.
        let membrane = b.pixels().filter(|p| p.0 == MEMBRANE_COLOR).count();
        assert!(membrane > 200, "{membrane} membrane pixels");
    }
}
