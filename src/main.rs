//! The `rbc-sph` command line: run a scene, validate, and more.

use anyhow::Context;
use clap::{Parser, Subcommand};
use rbc_sph::run::{self, BackendChoice, RunOptions};
use rbc_sph::{validate, Error, Scene};
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit code for a bad scene or bad arguments.
const EXIT_INPUT: u8 = 2;
/// Exit code for a detected numerical blow-up.
const EXIT_BLOWUP: u8 = 3;
/// Exit code for a failed validation check.
const EXIT_FAILED: u8 = 1;

#[derive(Parser)]
#[command(
    name = "rbc-sph",
    version,
    about = "2D SPH red blood cells in capillary flows"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

/// The backends `bench` times.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum BenchBackends {
    /// The CPU reference path.
    Cpu,
    /// The GPU path.
    Gpu,
    /// Both, each size on one then the other.
    Both,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a scene and write DIR/metrics.csv and DIR/summary.json.
    Run {
        /// Scene file (TOML).
        case: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "runs/out")]
        out: PathBuf,
        /// Backend.
        #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
        backend: BackendChoice,
        /// End time (overrides run.until).
        #[arg(long)]
        until: Option<f64>,
        /// Override a scene key: --set resolution.dx=0.02 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Write into a non-empty output directory.
        #[arg(long)]
        force: bool,
        /// Write DIR/checkpoint.json every T (simulated time); `rbc-sph resume DIR` continues.
        #[arg(long, value_name = "T")]
        checkpoint_every: Option<f64>,
        /// PNG frames over the run, in DIR/frames (0: none).
        #[arg(long, default_value_t = 50)]
        frames: u32,
        /// Frame size, WxH pixels, or `auto` (1200 wide, the box's aspect).
        #[arg(long, default_value = "auto")]
        frame_size: String,
        /// Frame colouring.
        #[arg(long, value_enum, default_value_t = rbc_sph::output::frames::ColorBy::Kind)]
        color_by: rbc_sph::output::frames::ColorBy,
        /// ParaView files over the run, in DIR/vtk with DIR/particles.pvd (0: none).
        #[arg(long, default_value_t = 0)]
        vtk: u32,
    },
    /// Continue a run from DIR/checkpoint.json; the output equals an uninterrupted run's.
    Resume {
        /// The run's output directory.
        dir: PathBuf,
        /// A new end time, later than the checkpoint's: extends (or shortens) the run
        #[arg(long)]
        until: Option<f64>,
    },
    /// Particle-steps per second of each backend at ~12k, 50k, 200k, 1M particles.
    Bench {
        /// Which backends.
        #[arg(long, value_enum, default_value_t = BenchBackends::Both)]
        backend: BenchBackends,
        /// Scale factors of the 8a × 4a shear scene (1 → 13k particles).
        #[arg(long, value_delimiter = ',', default_values_t = rbc_sph::bench::SCALES)]
        scales: Vec<u32>,
        /// `resolution.sort_every` values to time each scale at (1: a sort
        /// before every evaluation; an even K: one every K/2 steps; none:
        /// each backend's default); with `--plan`, the first (none: each
        /// backend's default).
        #[arg(long, value_delimiter = ',')]
        sort_every: Vec<u32>,
        /// Write the results as JSON here too.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Instead: the Plan of each paper scene, dispatches per step and stage shares.
        #[arg(long)]
        plan: bool,
        /// Override a key of the shear scene (`fluid.scheme=edac`: what a scheme costs); repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "plan")]
        set: Vec<String>,
        /// Instead: the time of one of 1,000 dependent, empty GPU dispatches
        /// (the floor under each dispatch of a step).
        #[arg(long, conflicts_with_all = ["plan", "set", "steps"])]
        dispatch_gap: bool,
        /// Steps to time at each size (default: about 4e6 particle-steps, 3 to 200).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..), conflicts_with = "plan")]
        steps: Option<u64>,
    },
    /// Run a grid of variants of a scene: error against wall time (sweep.csv, sweep.md, sweep.png).
    Sweep {
        /// Scene file.
        #[arg(required_unless_present = "collect")]
        case: Option<PathBuf>,
        /// A key and its values, e.g. resolution.dx=0.05,0.025 (repeatable; `backend=cpu,gpu` too).
        #[arg(long, required_unless_present = "collect")]
        vary: Vec<String>,
        /// Write the runs as independent jobs into the output directory
        /// (jobs.txt for GNU parallel, slurm.sh for a Slurm job array) instead of running them.
        #[arg(long, conflicts_with = "collect")]
        jobs: bool,
        /// With --jobs: each job writes DIR/checkpoint.json every T (simulated time), for `rbc-sph resume`.
        #[arg(long, value_name = "T", requires = "jobs")]
        checkpoint_every: Option<f64>,
        /// Merge the summaries of a sweep run as jobs (the directory --jobs wrote).
        #[arg(long, value_name = "DIR", conflicts_with_all = ["case", "vary"])]
        collect: Option<PathBuf>,
        /// Override a key in every variant.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Backend unless varied.
        #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
        backend: BackendChoice,
        /// Output directory.
        #[arg(long, default_value = "runs/sweep")]
        out: PathBuf,
    },
    /// Paper-style figures from a run: DIR/figure.png (the frames at the paper's
    /// times), DIR/metrics.png, DIR/profiles.png; with --overlay, the final shapes of several runs.
    Figure {
        /// Run directories (one, or several with --overlay; there, a run's summary.json will do).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Overlay the final membrane shapes of the runs into this PNG.
        #[arg(long)]
        overlay: Option<PathBuf>,
    },
    /// Run the validation cases against their exact solutions.
    Validate {
        /// Coarser, faster versions.
        #[arg(long)]
        quick: bool,
        /// Instead: run every hard case in cases/hard to its end.
        #[arg(long)]
        hard: bool,
        /// With --hard: only these cases (file stems in cases/hard); repeatable.
        #[arg(long = "case")]
        cases: Vec<String>,
        /// With --hard: override a key in every case (`--set fluid.scheme=edac`); repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE", requires = "hard")]
        set: Vec<String>,
        /// Instead: the paper-resolution cell scenes against the paper's values
        /// and the exact ring answers (long: tens of minutes per group on 2 cores).
        #[arg(long)]
        cells: bool,
        /// Instead: print the bound column of the README's "Results at a
        /// glance" rows that the validation backs, from the checks' specs.
        #[arg(long)]
        glance: bool,
        /// With --cells: only these groups; repeatable.
        #[arg(long = "group", value_parser = clap::builder::PossibleValuesParser::new(rbc_sph::validate::CELL_GROUPS))]
        groups: Vec<String>,
        /// Backend.
        #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
        backend: BackendChoice,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match real_main(cli) {
        Ok(code) => code,
        Err(e) => {
            let code = match e.downcast_ref::<Error>() {
                Some(Error::BlowUp { .. }) => EXIT_BLOWUP,
                Some(Error::Scene { .. }) | Some(Error::Io { .. }) => EXIT_INPUT,
                // Bad arguments, a missing backend, unreadable files: the input is at fault.
                _ => EXIT_INPUT,
            };
            eprintln!("error: {e}");
            ExitCode::from(code)
        }
    }
}

fn real_main(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.cmd {
        cmd @ Cmd::Sweep { .. } => sweep(cmd),
        Cmd::Figure { dirs, overlay } => {
            if let Some(out) = overlay {
                rbc_sph::figure::overlay(&dirs, &out)?;
                println!("wrote {}", out.display());
            } else {
                for d in &dirs {
                    for p in rbc_sph::figure::figures(d)? {
                        println!("wrote {}", p.display());
                    }
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Resume { dir, until } => {
            let o = run::resume(&dir, until, true)?;
            print_result(&o.summary);
            println!("wrote {}", dir.display());
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Run {
            case,
            out,
            backend,
            until,
            set,
            force,
            checkpoint_every,
            frames,
            frame_size,
            color_by,
            vtk,
        } => {
            let scene = Scene::load(&case, &set)?;
            let frame_size = frame_size_of(&frame_size, &scene, color_by)?;
            // Validate the output directory before anything is written.
            rbc_sph::output::check_out_dir(&out, force)?;
            if let Some(t) = checkpoint_every {
                if !(t.is_finite() && t > 0.0) {
                    anyhow::bail!("--checkpoint-every {t}: must be a positive time");
                }
            }
            let opts = RunOptions {
                until,
                backend,
                out: Some(out.clone()),
                force,
                verbose: true,
                checkpoint_every,
                frames,
                frame_size,
                color_by,
                vtk,
            };
            let o = run::run(&scene, &opts)?;
            print_result(&o.summary);
            println!("wrote {}", out.display());
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Bench {
            backend,
            scales,
            sort_every,
            json,
            plan,
            set,
            steps,
            dispatch_gap,
        } => bench(
            backend,
            &scales,
            &sort_every,
            json,
            (plan, dispatch_gap),
            (&set, steps),
        ),
        Cmd::Validate { glance: true, .. } => {
            for (title, ids) in validate::GLANCE {
                println!("| {title} | {} |", validate::glance_bounds(ids));
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Validate {
            hard: true,
            backend,
            cases,
            set,
            ..
        } => validate_hard(backend, &cases, &set),
        Cmd::Validate {
            cells: true,
            groups,
            backend,
            ..
        } => {
            println!("| check | measured | expected | pass | s |");
            println!("|---|---|---|---|---|");
            let checks = validate::cells(&groups, backend).context("cell validation run failed")?;
            let failed = checks.iter().filter(|c| !c.pass).count();
            println!(
                "cell validation: {} passed, {failed} not met",
                checks.len() - failed
            );
            Ok(verdict(failed == 0))
        }
        Cmd::Validate { quick, backend, .. } => {
            let checks = validate::validation(quick, backend).context("validation run failed")?;
            Ok(verdict(validate::print_table(&checks)))
        }
    }
}

/// `--frame-size`: `auto` (from the scene's box) or `WxH`, each 64-8192 pixels.
fn frame_size_of(
    arg: &str,
    scene: &Scene,
    color_by: rbc_sph::output::frames::ColorBy,
) -> anyhow::Result<(u32, u32)> {
    if arg == "auto" {
        let g = rbc_sph::scene::seed::geometry(scene);
        return Ok(rbc_sph::output::frames::auto_size(&g, color_by));
    }
    match arg
        .split_once('x')
        .map(|(w, h)| (w.parse::<u32>(), h.parse::<u32>()))
    {
        Some((Ok(w), Ok(h))) if (64..=8192).contains(&w) && (64..=8192).contains(&h) => Ok((w, h)),
        _ => anyhow::bail!("--frame-size {arg}: give WxH (each 64-8192 pixels) or auto"),
    }
}

/// `rbc-sph bench`: the throughput table, or with `--plan` each paper
/// scene's stages and their shares; JSON too where asked.
fn bench(
    backend: BenchBackends,
    scales: &[u32],
    sort_every: &[u32],
    json: Option<PathBuf>,
    (plan, dispatch_gap): (bool, bool),
    (set, steps): (&[String], Option<u64>),
) -> anyhow::Result<ExitCode> {
    let value = if dispatch_gap {
        serde_json::to_value(rbc_sph::bench::dispatch_gap(1000)?)?
    } else if plan {
        serde_json::to_value(rbc_sph::bench::plan_costs(
            &rbc_sph::bench::PLAN_SCENES,
            50,
            sort_every.first().copied(),
        )?)?
    } else {
        let (cpu, gpu) = match backend {
            BenchBackends::Cpu => (true, false),
            BenchBackends::Gpu => (false, true),
            BenchBackends::Both => (true, true),
        };
        serde_json::to_value(rbc_sph::bench::throughput(
            scales,
            sort_every,
            (cpu, gpu),
            set,
            steps,
        )?)?
    };
    if let Some(path) = json {
        rbc_sph::output::write_atomic(&path, serde_json::to_string_pretty(&value)?.as_bytes())?;
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// `rbc-sph validate --hard`: every hard case to its end (or `--case`s).
fn validate_hard(
    backend: BackendChoice,
    cases: &[String],
    set: &[String],
) -> anyhow::Result<ExitCode> {
    let known: Vec<&str> = validate::HARD
        .iter()
        .map(|(p, _)| validate::hard_case_name(p))
        .collect();
    if let Some(c) = cases.iter().find(|c| !known.contains(&c.as_str())) {
        anyhow::bail!("--case {c}: not one of {}", known.join(", "));
    }
    println!(
        "| case | steps | t | end state | max density error | leakage | perimeter drift | s |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let rows = validate::hard(backend, None, cases, set)?;
    let blown = rows
        .iter()
        .filter(|r| !r.end.starts_with("completed"))
        .count();
    println!(
        "hard cases: {} completed, {blown} stopped by the detector",
        rows.len() - blown
    );
    Ok(verdict(blown == 0))
}

/// The exit code of a check command: success when every check held.
fn verdict(all_met: bool) -> ExitCode {
    if all_met {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_FAILED)
    }
}

fn print_result(summary: &rbc_sph::run::Summary) {
    let m = &summary.metrics;
    // A flow driven along a channel (the body force): the parachute's figures too.
    let driven = summary
        .plan
        .stages
        .contains(&rbc_sph::plan::Stage::BodyForce);
    if let Some(e) = m.linf_error {
        println!("linf_error = {:.4} %", 100.0 * e);
    }
    println!(
        "max_density_error = {:.4} % (root mean square at its largest {:.4} %)",
        100.0 * m.max_density_error,
        100.0 * m.rms_density_error
    );
    if let Some(d) = m.max_density_error_by_region {
        println!("  {}", d.describe(4));
    }
    if summary.plan.sort_every > 1 {
        println!(
            "neighbour grid sorted every {} evaluations; {} observation intervals done again with a sort before every evaluation (the particles outran the skin)",
            summary.plan.sort_every, summary.skin_redone
        );
    }
    for (i, c) in m.cells.iter().enumerate() {
        println!(
            "cell {i}: L/B = {:.3}, θ = {:.2}°, ΔP/P0 = {:+.3} %, ΔA/A0 = {:+.3} %, {} (ω/k = {:.3}, f/k = {:.4}), leakage {}",
            c.aspect_ratio,
            c.inclination_deg,
            100.0 * c.perimeter_change,
            100.0 * c.area_change,
            c.motion,
            c.tank_treading_omega_over_k,
            c.tank_treading_f_over_k,
            c.leakage
        );
        if let Some(m) = &c.half_turn_mean {
            println!(
                "cell {i}: over the membrane's last half-turn {}",
                m.describe()
            );
        }
        if let Some(m) = &c.previous_half_turn_mean {
            println!(
                "cell {i}: over the half-turn before (t = {:.2} to {:.2}): θ mean {:.2}°, L/B mean {:.3}, ΔP/P0 mean {:+.3} %",
                m.window[0],
                m.window[1],
                m.inclination_deg,
                m.aspect_ratio,
                100.0 * m.perimeter_change
            );
        }
        if driven {
            println!(
                "cell {i}: parachute depth {:+.3} a, centre thickness {:.3} a, rim |κ| {:.2} /a, velocity ({:.3}, {:.3})",
                c.parachute_depth,
                c.axial_thickness,
                c.rim_curvature,
                c.velocity[0],
                c.velocity[1]
            );
        }
        if let Some(kt) = c.tumbling_period_k {
            println!("cell {i}: tumbling period kT = {kt:.3}");
        }
    }
}

/// `rbc-sph sweep`: run the grid here, write it as jobs, or collect the jobs.
fn sweep(cmd: Cmd) -> anyhow::Result<ExitCode> {
    let Cmd::Sweep {
        case,
        vary,
        jobs,
        checkpoint_every,
        collect,
        set,
        backend,
        out,
    } = cmd
    else {
        unreachable!("called with the sweep command")
    };
    if let Some(dir) = collect {
        rbc_sph::sweep::collect(&dir)?;
        println!("wrote {}", dir.display());
        return Ok(ExitCode::SUCCESS);
    }
    let case = case.expect("clap requires a case without --collect");
    if jobs {
        let exe = std::env::current_exe()?;
        let n = rbc_sph::sweep::write_jobs(
            &case,
            (&vary, &set),
            (backend, checkpoint_every),
            &out,
            &exe,
        )?;
        let d = out.display();
        println!("wrote {n} jobs to {d}: run them with `parallel -j N < {d}/jobs.txt` (RAYON_NUM_THREADS=1 for one core a job) or `sbatch {d}/slurm.sh`, then `rbc-sph sweep --collect {d}`");
        return Ok(ExitCode::SUCCESS);
    }
    rbc_sph::sweep::sweep(&case, &vary, &set, backend, &out)?;
    println!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}
