//! Plots and labels drawn with plotters in an embedded font (DejaVu Sans,
//! through the `dejavu` crate, so no system font is needed): stacked panels
//! of series against time, a profile against its exact solution, a log-log
//! scatter, an overlay of closed curves, study panels of measured curves
//! beside published ones, and a text label over a frame.
//! Every plot has ticked, labelled axes and a legend where it shows more than
//! one thing.

use image::RgbImage;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::sync::Once;

/// The font family every plot and label uses.
pub const FONT: &str = "sans-serif";

type Draw<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// Register the embedded font with plotters, once.
fn font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans does not parse"));
    });
}

/// The series colours, in order.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(30, 60, 160),
    RGBColor(200, 60, 60),
    RGBColor(40, 150, 60),
    RGBColor(200, 140, 20),
    RGBColor(120, 40, 160),
    RGBColor(20, 150, 160),
    RGBColor(90, 90, 90),
];

/// Draw on a white `w × h` canvas; the error is plotters', as text.
fn canvas(
    (w, h): (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Draw<()>,
) -> std::result::Result<RgbImage, String> {
    font();
    let mut img = RgbImage::new(w, h);
    {
        let root = BitMapBackend::with_buffer(&mut img, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(img)
}

/// The range of finite values, widened to a non-empty one with a margin of
/// 10 % on each side (room for a label above a line at the top).
fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return 0.0..1.0;
    }
    let pad = if hi > lo {
        0.1 * (hi - lo)
    } else {
        0.05 * lo.abs().max(1e-12)
    };
    (lo - pad)..(hi + pad)
}

/// One stacked panel: a series against time, with an optional reference
/// value (drawn dashed, named in the legend).
pub struct Panel {
    /// The y axis' label, with its unit.
    pub label: String,
    /// `(t, value)` points; non-finite values are left out.
    pub points: Vec<(f64, f64)>,
    /// A reference value and its name (the paper's figure, say).
    pub reference: Option<(f64, String)>,
}

/// Panels stacked one above the other, sharing the time axis `x_label`.
pub fn panels(panels: &[Panel], x_label: &str) -> std::result::Result<RgbImage, String> {
    let h = 220 * panels.len().max(1) as u32;
    canvas((760, h), |root| {
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (k, (p, area)) in panels.iter().zip(&areas).enumerate() {
            let t = range(p.points.iter().map(|q| q.0));
            let t = t.start.max(0.0)..t.end;
            let refs = p.reference.iter().map(|r| r.0);
            let y = range(p.points.iter().map(|q| q.1).chain(refs));
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(72)
                .build_cartesian_2d(t.clone(), y)?;
            axes(&mut chart, x_label, &p.label)?;
            let colour = PALETTE[k % PALETTE.len()];
            let pts = p.points.iter().copied().filter(|q| q.1.is_finite());
            chart.draw_series(LineSeries::new(pts, colour.stroke_width(2)))?;
            if let Some((v, name)) = &p.reference {
                // Dashed, named just above its left end (no legend box to
                // hide the series under).
                let line = [(t.start, *v), (t.end, *v)];
                chart.draw_series(DashedLineSeries::new(line, 6, 4, BLACK.into()))?;
                let at = (t.start + 0.01 * (t.end - t.start), *v);
                let style = TextStyle::from((FONT, 13.0).into_font()).pos(
                    plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Left,
                        plotters::style::text_anchor::VPos::Bottom,
                    ),
                );
                let text = format!("{name}: {}", num(*v));
                chart.draw_series(std::iter::once(Text::new(text, at, style)))?;
            }
        }
        Ok(())
    })
}

/// Linear axes' mesh, ticks and labels in the plots' font.
fn axes(chart: &mut Chart<'_>, x_label: &str, y_label: &str) -> Draw<()> {
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .draw()?;
    Ok(())
}

/// The legend box, at the upper right.
fn legend<'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
) -> Draw<()> {
    legend_at(chart, SeriesLabelPosition::UpperRight, 13)
}

/// The legend box at `position`, its labels `size` pixels tall.
fn legend_at<'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, BitMapBackend<'a>, CT>,
    position: SeriesLabelPosition,
    size: u32,
) -> Draw<()> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, size))
        .draw()?;
    Ok(())
}

/// One time's velocity profile: measured `(v, y)` points and the exact
/// solution at the same heights.
pub struct Profile {
    /// Its time, for the legend.
    pub time: f64,
    /// Measured `(v_x, y)`.
    pub measured: Vec<(f64, f64)>,
    /// Exact `(v_x, y)`.
    pub exact: Vec<(f64, f64)>,
}

/// Velocity profiles (dots) against their exact solutions (lines), one
/// colour per time.
pub fn profiles(
    profiles: &[Profile],
    (x_label, y_label): (&str, &str),
) -> std::result::Result<RgbImage, String> {
    canvas((640, 560), |root| {
        let all = || {
            profiles
                .iter()
                .flat_map(|p| p.measured.iter().chain(&p.exact))
        };
        let v = range(all().map(|q| q.0).chain([0.0]));
        let y = range(all().map(|q| q.1));
        let mut chart = ChartBuilder::on(root)
            .margin(12)
            .caption(
                "velocity profiles: measured (dots), exact (lines)",
                (FONT, 17),
            )
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(v, y)?;
        axes(&mut chart, x_label, y_label)?;
        for (k, p) in profiles.iter().enumerate() {
            let c = PALETTE[k % PALETTE.len()];
            chart.draw_series(LineSeries::new(p.exact.iter().copied(), c.stroke_width(2)))?;
            chart
                .draw_series(p.measured.iter().map(|&q| Circle::new(q, 3, c.filled())))?
                .label(format!("t = {:.4}", p.time))
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
        }
        legend(&mut chart)?;
        Ok(())
    })
}

/// A log-log scatter of `(x, y, marked)`: marked points ringed and joined
/// in order of `x` (the cheapest runs of a sweep, say).
pub fn loglog(
    points: &[(f64, f64, bool)],
    (title, x_label, y_label): (&str, &str, &str),
) -> std::result::Result<RgbImage, String> {
    let pos: Vec<(f64, f64, bool)> = points
        .iter()
        .copied()
        .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite())
        .collect();
    let decades = |v: &dyn Fn(&(f64, f64, bool)) -> f64| {
        let (lo, hi) = pos
            .iter()
            .map(v)
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
        if lo > hi {
            return 0.1..10.0;
        }
        let lo = 10f64.powf(lo.log10().floor());
        let hi = 10f64.powf(hi.log10().ceil()).max(10.0 * lo);
        lo..hi
    };
    let (x, y) = (decades(&|p| p.0), decades(&|p| p.1));
    canvas((680, 520), |root| {
        let mut chart = ChartBuilder::on(root)
            .margin(12)
            .caption(title, (FONT, 17))
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(x.log_scale(), y.log_scale())?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .x_label_formatter(&|v| num(*v))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        let (blue, red) = (PALETTE[0], PALETTE[1]);
        let mut front: Vec<(f64, f64)> = pos.iter().filter(|p| p.2).map(|p| (p.0, p.1)).collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(front.iter().copied(), red.stroke_width(2)))?
            .label("cheapest for its error")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], red));
        chart.draw_series(
            front
                .iter()
                .map(|&q| Circle::new(q, 7, red.stroke_width(2))),
        )?;
        chart
            .draw_series(
                pos.iter()
                    .map(|p| Circle::new((p.0, p.1), 4, blue.filled())),
            )?
            .label("one run")
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, blue.filled()));
        legend(&mut chart)?;
        Ok(())
    })
}

/// Closed curves `(name, points)` on equal axes, one colour each.
pub fn curves(
    curves: &[(String, Vec<(f64, f64)>)],
    (title, x_label, y_label): (&str, &str, &str),
) -> std::result::Result<RgbImage, String> {
    let all = || curves.iter().flat_map(|c| c.1.iter());
    let (x, y) = (range(all().map(|p| p.0)), range(all().map(|p| p.1)));
    // Equal scales: widen the shorter extent to the plot's aspect.
    let (w, h) = (900u32, 520u32);
    let aspect = (h - 90) as f64 / (w - 100) as f64;
    let (cx, cy) = (0.5 * (x.start + x.end), 0.5 * (y.start + y.end));
    let half_x = (0.5 * (x.end - x.start)).max(0.5 * (y.end - y.start) / aspect);
    let half_y = half_x * aspect;
    canvas((w, h), |root| {
        let mut chart = ChartBuilder::on(root)
            .margin(12)
            .caption(title, (FONT, 17))
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d((cx - half_x)..(cx + half_x), (cy - half_y)..(cy + half_y))?;
        axes(&mut chart, x_label, y_label)?;
        for (k, (name, pts)) in curves.iter().enumerate() {
            let c = PALETTE[k % PALETTE.len()];
            let closed = pts.iter().chain(pts.first()).copied();
            chart
                .draw_series(LineSeries::new(closed, c.stroke_width(2)))?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c));
        }
        legend(&mut chart)?;
        Ok(())
    })
}

/// How a [`Curve`] of a study panel is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveStyle {
    /// Measured here: a solid line through filled dots with error bars.
    Measured,
    /// A published relation: dashed.
    Reference,
    /// Published values: hollow squares.
    Points,
}

/// One curve of a study panel: `(x, y, standard error)` points.
pub struct Curve {
    /// Its name in the legend.
    pub name: String,
    /// The points, in `x` order.
    pub points: Vec<(f64, f64, f64)>,
    /// Its index into [`PALETTE`].
    pub colour: usize,
    /// How it is drawn.
    pub style: CurveStyle,
}

/// A study panel: its y label and its curves.
pub struct StudyPanel {
    /// The y axis' label, with its unit.
    pub label: String,
    /// The curves.
    pub curves: Vec<Curve>,
}

/// Study panels side by side, sharing the x label: measured curves with
/// their error bars beside the published ones, one legend a panel.
pub fn study(panels: &[StudyPanel], x_label: &str) -> std::result::Result<RgbImage, String> {
    let w = 620 * panels.len().max(1) as u32;
    canvas((w, 560), |root| {
        let areas = root.split_evenly((1, panels.len().max(1)));
        for (p, area) in panels.iter().zip(&areas) {
            let all = || p.curves.iter().flat_map(|c| c.points.iter());
            let x = range(all().map(|q| q.0));
            let y = range(all().flat_map(|q| [q.1 - q.2, q.1 + q.2]));
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(64)
                .build_cartesian_2d(x, y)?;
            axes(&mut chart, x_label, &p.label)?;
            for c in &p.curves {
                study_curve(&mut chart, c)?;
            }
            legend_at(&mut chart, SeriesLabelPosition::UpperLeft, 12)?;
        }
        Ok(())
    })
}

/// A chart on linear axes.
type Chart<'a> = ChartContext<
    'a,
    BitMapBackend<'a>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// One curve of [`study`], in its style, named in the legend.
fn study_curve(chart: &mut Chart<'_>, c: &Curve) -> Draw<()> {
    let colour = PALETTE[c.colour % PALETTE.len()];
    let xy = c.points.iter().map(|q| (q.0, q.1));
    let name = c.name.as_str();
    match c.style {
        CurveStyle::Measured => {
            chart
                .draw_series(LineSeries::new(xy.clone(), colour.stroke_width(2)))?
                .label(name)
                .legend(move |(x, y)| {
                    EmptyElement::at((x + 10, y))
                        + PathElement::new([(-10, 0), (10, 0)], colour.stroke_width(2))
                        + Circle::new((0, 0), 4, colour.filled())
                });
            chart.draw_series(xy.map(|p| Circle::new(p, 4, colour.filled())))?;
            chart.draw_series(c.points.iter().map(|&(x, y, se)| {
                PathElement::new([(x, y - se), (x, y + se)], colour.stroke_width(1))
            }))?;
        }
        CurveStyle::Reference => {
            chart
                .draw_series(DashedLineSeries::new(xy, 7, 5, colour.stroke_width(1)))?
                .label(name)
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new([(0, 0), (8, 0)], colour)
                        + PathElement::new([(12, 0), (20, 0)], colour)
                });
        }
        CurveStyle::Points => {
            chart
                .draw_series(xy.map(|(x, y)| {
                    EmptyElement::at((x, y))
                        + Rectangle::new([(-5, -5), (5, 5)], colour.stroke_width(2))
                }))?
                .label(name)
                .legend(move |(x, y)| {
                    Rectangle::new([(x + 5, y - 5), (x + 15, y + 5)], colour.stroke_width(2))
                });
        }
    }
    Ok(())
}

/// Write `text` at pixel `(x, y)` of `img`, `size` pixels tall, in black on
/// a white box that keeps it readable over particles.
pub fn label(img: &mut RgbImage, text: &str, (x, y): (i32, i32), size: u32) {
    font();
    let (w, h) = img.dimensions();
    let root = BitMapBackend::with_buffer(img, (w, h)).into_drawing_area();
    let style = TextStyle::from((FONT, size as f64).into_font()).color(&BLACK);
    let drawn: Draw<()> = (|| {
        // plotters puts the baseline half a size below the given point, so
        // glyphs reach about a quarter size above it and descenders three
        // quarters below: shifted down by 0.3 size, the text fills the box.
        let (tw, _) = root.estimate_text_size(text, &style)?;
        let pad = (size / 6).max(2) as i32;
        let (x1, y1) = (x + tw as i32 + pad, y + (1.1 * size as f64) as i32 + pad);
        root.draw(&Rectangle::new(
            [(x - pad, y - pad), (x1, y1)],
            WHITE.filled(),
        ))?;
        root.draw_text(text, &style, (x, y + (0.3 * size as f64) as i32))?;
        root.present()?;
        Ok(())
    })();
    // Drawing into a buffer of the right size cannot fail; a label is not
    // worth losing a frame over if it did.
    drop(drawn);
}

/// The pixel width of `text` at `size`, as [`label`] draws it.
pub fn text_width(text: &str, size: u32) -> u32 {
    font();
    let style = TextStyle::from((FONT, size as f64).into_font());
    let mut one = [0u8; 3];
    let root = BitMapBackend::with_buffer(&mut one, (1, 1)).into_drawing_area();
    root.estimate_text_size(text, &style).map_or(0, |s| s.0)
}

/// A number for a label: plain to four decimals between 0.01 and
/// 10,000, in `e` notation otherwise.
pub fn num(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-2..1e4).contains(&a) {
        format!("{v:.4}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{v:.3e}")
    }
}
