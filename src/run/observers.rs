//! What a run does at each observation, one type each: the metrics file
//! and summary, PNG frames, VTK files, the channel flows' velocity
//! profiles, checkpoints and the progress bar. The run loop measures the
//! state, stops on a blow-up before anything records it, then calls each
//! observer the scene and the options ask for ([`observers`]), in order.

use super::{Checkpoint, Row, RunOptions, Summary};
use crate::error::Result;
use crate::output;
use crate::scene::Scene;
use crate::state::{Geometry, Ring, State};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One observation, as the observers see it.
pub struct Observation<'a> {
    /// 1 for the first observation after the start (0 is the initial state).
    pub index: usize,
    /// The state observed.
    pub state: &'a State,
    /// Every row so far, this one last.
    pub rows: &'a [Row],
    /// The time step the run goes on with.
    pub dt: f64,
}

/// Something a run does at each observation.
pub trait Observer {
    /// At the initial state of a fresh run (not a resumed one).
    fn start(&mut self, _s: &State) -> Result<()> {
        Ok(())
    }
    /// At each observation.
    fn observe(&mut self, o: &Observation) -> Result<()>;
    /// After the last observation, with the run's summary.
    fn finish(&mut self, _summary: &Summary) -> Result<()> {
        Ok(())
    }
    /// Wall seconds spent drawing and writing pictures (frames and VTK).
    fn picture_seconds(&self) -> f64 {
        0.0
    }
}

/// The fixed parts of a run every observer may read.
pub struct RunContext<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Its box.
    pub geo: Geometry,
    /// Its membranes.
    pub rings: &'a [Ring],
    /// The end time.
    pub until: f64,
    /// Observation times from the start, all of them (resumed runs too).
    pub observations: usize,
}

/// `metrics.csv`, a row per observation, then `summary.json`.
struct Metrics(output::RunWriter);

impl Observer for Metrics {
    fn observe(&mut self, o: &Observation) -> Result<()> {
        self.0.row(o.rows.last().expect("a row per observation"))
    }
    fn finish(&mut self, summary: &Summary) -> Result<()> {
        self.0.summary(summary)
    }
}

/// Every `every`-th observation's picture index, or none (`n = 0`) over
/// `observations`.
fn every(n: u32, observations: usize) -> usize {
    if n == 0 {
        0
    } else {
        (observations / n as usize).max(1)
    }
}

/// PNG frames every `every`-th observation: on the GPU backend drawn by a
/// render pass (`gpu::render`), on the CPU by the CPU rasteriser, from the
/// same layout.
struct Frames<'a> {
    ctx: &'a RunContext<'a>,
    dir: PathBuf,
    every: usize,
    size: (u32, u32),
    color: output::frames::ColorBy,
    renderer: Option<crate::gpu::render::FrameRenderer>,
    seconds: f64,
    /// The outline of the walls drawn inside the box (none for the
    /// channel's own walls and blocks alone).
    walls: Vec<[crate::state::DVec2; 2]>,
}

impl Frames<'_> {
    fn draw(&mut self, index: usize, s: &State) -> Result<()> {
        if !index.is_multiple_of(self.every) {
            return Ok(());
        }
        let t0 = Instant::now();
        let (c, dx) = (self.ctx, self.ctx.scene.dx());
        let walls = &self.walls;
        let l = output::frames::layout(&c.geo, c.rings, s, self.size, (self.color, dx), walls);
        let mut img = match &self.renderer {
            Some(r) => r.rasterise(&l)?,
            None => output::frames::rasterise(&l),
        };
        output::frames::decorate(&mut img, &l);
        output::frames::write_frame(&self.dir, index, &img)?;
        self.seconds += t0.elapsed().as_secs_f64();
        Ok(())
    }
}

impl Observer for Frames<'_> {
    fn start(&mut self, s: &State) -> Result<()> {
        self.draw(0, s)
    }
    fn observe(&mut self, o: &Observation) -> Result<()> {
        self.draw(o.index, o.state)
    }
    fn picture_seconds(&self) -> f64 {
        self.seconds
    }
}

/// VTK files every `every`-th observation, with the series index that
/// lists them.
struct Vtk<'a> {
    ctx: &'a RunContext<'a>,
    dir: PathBuf,
    every: usize,
    times: Vec<(usize, f64)>,
    seconds: f64,
}

impl Vtk<'_> {
    fn write(&mut self, index: usize, s: &State) -> Result<()> {
        if !index.is_multiple_of(self.every) {
            return Ok(());
        }
        let t0 = Instant::now();
        self.times.push((index, s.time));
        let poly = output::vtk::polydata(&self.ctx.geo, self.ctx.rings, s);
        output::vtk::write_step(&self.dir, index, &self.times, &poly)?;
        self.seconds += t0.elapsed().as_secs_f64();
        Ok(())
    }
}

impl Observer for Vtk<'_> {
    fn start(&mut self, s: &State) -> Result<()> {
        self.write(0, s)
    }
    fn observe(&mut self, o: &Observation) -> Result<()> {
        self.write(o.index, o.state)
    }
    fn picture_seconds(&self) -> f64 {
        self.seconds
    }
}

/// The channel validation flows' velocity profiles at the start-up sample
/// times and the end (`profiles.csv`).
struct Profiles<'a> {
    ctx: &'a RunContext<'a>,
    dir: PathBuf,
}

impl Observer for Profiles<'_> {
    fn observe(&mut self, o: &Observation) -> Result<()> {
        let dt = o.rows.last().map_or(o.dt, |r| r.dt);
        output::write_profile(&self.dir, self.ctx.scene, o.state, dt, self.ctx.until)
    }
}

/// `checkpoint.json` each `every` of simulated time, before the end.
struct Checkpoints<'a> {
    ctx: &'a RunContext<'a>,
    opts: RunOptions,
    dir: PathBuf,
    every: f64,
    next: f64,
}

impl Observer for Checkpoints<'_> {
    fn observe(&mut self, o: &Observation) -> Result<()> {
        let (s, until) = (o.state, self.ctx.until);
        if s.time + 0.5 * o.dt < self.next || s.time >= until * (1.0 - 1e-12) {
            return Ok(());
        }
        let scene = self.ctx.scene;
        let opts = &self.opts;
        let ck = Checkpoint {
            source: scene.source.clone(),
            text: scene.text.clone(),
            overrides: scene.overrides.clone(),
            until,
            backend: opts.backend,
            checkpoint_every: opts.checkpoint_every,
            frames: (opts.frames, opts.frame_size, opts.color_by, opts.vtk),
            state: s.clone(),
            dt: o.dt,
            rows: o.rows.to_vec(),
        };
        let json = serde_json::to_vec(&ck).map_err(|e| crate::error::Error::Io {
            path: self.dir.display().to_string(),
            reason: e.to_string(),
        })?;
        output::write_atomic(&self.dir.join("checkpoint.json"), &json)?;
        let (next, every) = (self.next, self.every);
        self.next = next + every * ((s.time - next) / every).floor().max(0.0) + every;
        Ok(())
    }
}

/// The progress bar (or plain lines off a terminal).
struct Progress(output::Progress);

impl Observer for Progress {
    fn observe(&mut self, o: &Observation) -> Result<()> {
        self.0.update(o.state.time);
        Ok(())
    }
    fn finish(&mut self, _summary: &Summary) -> Result<()> {
        self.0.finish();
        Ok(())
    }
}

/// The observers a run's options and scene ask for, in the order they are
/// called: the metrics first (so a later observer's failure leaves the
/// row written), then progress, pictures, profiles and checkpoints.
/// `resumed` holds the rows a resumed run starts after.
pub fn observers<'a>(
    ctx: &'a RunContext<'a>,
    opts: &RunOptions,
    resumed: &[Row],
    start: &State,
    gpu: bool,
) -> Result<Vec<Box<dyn Observer + 'a>>> {
    let mut list: Vec<Box<dyn Observer + 'a>> = Vec::new();
    let Some(dir) = opts.out.as_deref() else {
        list.push(Box::new(Progress(output::Progress::new(
            opts.verbose,
            ctx.until,
        ))));
        return Ok(list);
    };
    let sections: Vec<String> = ctx
        .scene
        .file
        .observe
        .section
        .iter()
        .map(|s| s.name.clone())
        .collect();
    list.push(Box::new(Metrics(if resumed.is_empty() {
        output::RunWriter::create(dir, opts.force, sections)?
    } else {
        output::RunWriter::reopen(dir, resumed, sections)?
    })));
    list.push(Box::new(Progress(output::Progress::new(
        opts.verbose,
        ctx.until,
    ))));
    pictures(ctx, opts, dir, resumed, gpu, &mut list)?;
    list.push(Box::new(Profiles {
        ctx,
        dir: dir.into(),
    }));
    if let Some(every) = opts.checkpoint_every {
        let next = (start.time / every).floor() * every + every;
        let (opts, dir) = (opts.clone(), dir.into());
        list.push(Box::new(Checkpoints {
            ctx,
            opts,
            dir,
            every,
            next,
        }));
    }
    Ok(list)
}

/// Frames and VTK files, where asked for.
fn pictures<'a>(
    ctx: &'a RunContext<'a>,
    opts: &RunOptions,
    dir: &Path,
    resumed: &[Row],
    gpu: bool,
    list: &mut Vec<Box<dyn Observer + 'a>>,
) -> Result<()> {
    let frames = every(opts.frames, ctx.observations);
    if frames > 0 {
        let renderer = if gpu {
            Some(crate::gpu::render::FrameRenderer::new(opts.frame_size)?)
        } else {
            None
        };
        list.push(Box::new(Frames {
            ctx,
            dir: dir.into(),
            every: frames,
            size: opts.frame_size,
            color: opts.color_by,
            renderer,
            seconds: 0.0,
            walls: if ctx.scene.solid.drawn() {
                ctx.scene.solid.outline()
            } else {
                Vec::new()
            },
        }));
    }
    let vtk = every(opts.vtk, ctx.observations);
    if vtk > 0 {
        // Resuming: the series index lists what was written before.
        let times = (0..=resumed.len())
            .filter(|k| !resumed.is_empty() && k % vtk == 0)
            .map(|k| (k, if k == 0 { 0.0 } else { resumed[k - 1].time }))
            .collect();
        list.push(Box::new(Vtk {
            ctx,
            dir: dir.into(),
            every: vtk,
            times,
            seconds: 0.0,
        }));
    }
    Ok(())
}
