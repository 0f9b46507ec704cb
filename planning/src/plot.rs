//! Plots of plans, like the paper's figures: the signed distance field as a colour field (land in
//! earth tones, water in blues that lighten with distance from land), the safety margin, the
//! trajectory and its support states, start (green) and goal (red). PNG or SVG by the file's
//! extension; text uses the bundled DejaVu Sans (no system fonts needed).

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::Error;
use crate::dynamic::{DynamicModel, RiskField, Target};
use crate::fairway::Fairway;
use crate::planner::Plan;
use crate::sdf::SignedDistanceField;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // ok to ignore: the bundled font is valid; if it were not, text would fall back to nothing
        let _ =
            plotters::style::register_font("sans-serif", FontStyle::Normal, include_bytes!("../assets/DejaVuSans.ttf"));
    });
}

/// What to draw besides the map.
#[derive(Debug, Clone)]
pub struct PlotInput<'a> {
    /// Title line.
    pub title: String,
    /// The map's field.
    pub sdf: &'a SignedDistanceField,
    /// The plan.
    pub plan: &'a Plan,
    /// The safety distance, drawn as a dashed-looking contour (metres; none if zero).
    pub safety_distance_m: f64,
    /// Target vessels (their tracks, course arrows and risk fields are drawn).
    pub targets: &'a [Target],
    /// The dynamic-obstacle model the plan used.
    pub model: &'a DynamicModel,
    /// Narrow channels, traffic lanes and separation zones (their edges and centreline are drawn).
    pub fairways: &'a [Fairway],
}

/// Points of the ellipse where the field's Mahalanobis distance is `k`.
fn ellipse(f: &RiskField, k: f64) -> Vec<(f64, f64)> {
    // cov = V diag(λ) Vᵀ; the ellipse is centre + k V diag(√λ) (cos s, sin s)
    let eig = f.cov.symmetric_eigen();
    (0..=72)
        .map(|i| {
            let s = f64::from(i) * std::f64::consts::TAU / 72.0;
            let p = f.centre
                + eig.eigenvectors.column(0) * (k * eig.eigenvalues[0].sqrt() * s.cos())
                + eig.eigenvectors.column(1) * (k * eig.eigenvalues[1].sqrt() * s.sin());
            (p.x, p.y)
        })
        .collect()
}

fn colour(d: f64) -> RGBColor {
    if d < 0.0 {
        // land: sand at the shore to dark olive inland
        let t = (-d / 30.0).min(1.0);
        RGBColor((194.0 - 110.0 * t) as u8, (178.0 - 100.0 * t) as u8, (128.0 - 80.0 * t) as u8)
    } else {
        // water: deep blue at the shore to pale far from land
        let t = (d / 120.0).min(1.0);
        RGBColor((40.0 + 170.0 * t) as u8, (90.0 + 145.0 * t) as u8, (170.0 + 80.0 * t) as u8)
    }
}

/// The legend (upper left, on a translucent box) and writing the file.
fn finish<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    root: &DrawingArea<DB, Shift>,
    path: &Path,
) -> Result<(), Error> {
    let e = err(path);
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}

/// The file format from the extension.
enum Format {
    Png,
    Svg,
}

fn format_of(path: &Path) -> Result<Format, Error> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("png") => Ok(Format::Png),
        Some("svg") => Ok(Format::Svg),
        _ => Err(Error::invalid("plot", format!("{}: the plot file must end in .png or .svg", path.display()))),
    }
}

fn err<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Io { path: path.display().to_string(), message: format!("plotting failed: {e:?}") }
}

/// Draws `input` to `path` (`.png` or `.svg`), 900 × 900 pixels.
pub fn plot_plan(path: &Path, input: &PlotInput<'_>) -> Result<(), Error> {
    register_font();
    match format_of(path)? {
        Format::Png => draw(BitMapBackend::new(path, (900, 900)).into_drawing_area(), input, path, 250),
        // fewer field blocks in SVG, where each is an element (about 1 MB)
        Format::Svg => draw(SVGBackend::new(path, (900, 900)).into_drawing_area(), input, path, 100),
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    input: &PlotInput<'_>,
    path: &Path,
    blocks: usize,
) -> Result<(), Error> {
    let mut chart = map_chart(&root, &input.title, input.sdf, input.safety_distance_m, None, blocks, path)?;
    for (k, f) in input.fairways.iter().enumerate() {
        draw_fairway(&mut chart, f, k == 0, path)?;
    }
    let total = input.plan.support_times.last().copied().unwrap_or(0.0);
    for (k, t) in input.targets.iter().enumerate() {
        draw_target(&mut chart, input, k, t, total, path)?;
    }
    draw_trajectory(&mut chart, input.plan, path)?;
    if !input.targets.is_empty() {
        draw_time_strip(&mut chart, input, total, path)?;
    }
    draw_ends(&mut chart, input.plan, path)?;
    finish(&mut chart, &root, path)
}

const MAGENTA: RGBColor = RGBColor(200, 0, 160);

/// A target: its risk field (1σ and 2σ ellipses at five times; the frozen model draws them all at
/// t = 0), its track over the plan and its course arrow at the start.
fn draw_target<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    input: &PlotInput<'_>,
    k: usize,
    t: &Target,
    total: f64,
    path: &Path,
) -> Result<(), Error> {
    let e = err(path);
    let magenta = MAGENTA;
    for j in 0..5 {
        let time = total * f64::from(j) / 4.0;
        let f = input.model.field(t, time);
        let alpha = 0.35 + 0.15 * f64::from(j);
        for sigma in [1.0, 2.0] {
            chart
                .draw_series(std::iter::once(PathElement::new(ellipse(&f, sigma), magenta.mix(alpha).stroke_width(1))))
                .map_err(&e)?;
        }
    }
    let (a, b) = (t.position_at(0.0), t.position_at(total));
    let track = chart
        .draw_series(std::iter::once(PathElement::new(vec![(a.x, a.y), (b.x, b.y)], magenta.stroke_width(2))))
        .map_err(&e)?;
    if k == 0 {
        track
            .label("target tracks, 1σ/2σ risk at 0, T/4, …, T")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], magenta.stroke_width(2)));
    }
    let r = input.model.safe_radius(t);
    let dir = crate::dynamic::course_to_unit(t.course_deg);
    let tip = a + dir * (1.5 * r).max(5.0);
    let side = nalgebra::Vector2::new(-dir.y, dir.x) * (0.4 * r).max(1.5);
    let back = tip - dir * (0.6 * r).max(2.0);
    chart
        .draw_series(std::iter::once(Polygon::new(
            vec![(tip.x, tip.y), ((back + side).x, (back + side).y), ((back - side).x, (back - side).y)],
            magenta.filled(),
        )))
        .map_err(&e)?;
    chart.draw_series(std::iter::once(Circle::new((a.x, a.y), 5, magenta.filled()))).map_err(&e)?;
    Ok(())
}

/// A fairway: its two edges (each vertex moved half the width along the mean of its segments'
/// normals) and its centreline with the direction of travel or flow at its end.
fn draw_fairway<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    f: &Fairway,
    label: bool,
    path: &Path,
) -> Result<(), Error> {
    let e = err(path);
    let violet = RGBColor(110, 40, 170);
    let line = f.centreline();
    let normal = |k: usize| {
        let d = line[(k + 1).min(line.len() - 1)] - line[k.saturating_sub(1)];
        nalgebra::Vector2::new(d.y, -d.x) / d.norm()
    };
    for side in [1.0, -1.0] {
        let edge = (0..line.len()).map(|k| {
            let p = line[k] + normal(k) * (side * 0.5 * f.width_m());
            (p.x, p.y)
        });
        chart
            .draw_series(std::iter::once(PathElement::new(edge.collect::<Vec<_>>(), violet.stroke_width(2))))
            .map_err(&e)?;
    }
    let centre = chart
        .draw_series(std::iter::once(PathElement::new(
            line.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>(),
            violet.mix(0.6).stroke_width(1),
        )))
        .map_err(&e)?;
    if label {
        centre
            .label(format!("{} (edges, centreline)", f.kind().name().replace('_', " ")))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], violet.stroke_width(2)));
    }
    // an arrowhead at the centreline's end: its direction (a lane's flow)
    let (b, a) = (line[line.len() - 1], line[line.len() - 2]);
    let dir = (b - a) / (b - a).norm();
    let size = (0.15 * f.width_m()).max(5.0);
    let side = nalgebra::Vector2::new(-dir.y, dir.x) * (0.5 * size);
    let back = b - dir * size;
    chart
        .draw_series(std::iter::once(Polygon::new(
            vec![(b.x, b.y), ((back + side).x, (back + side).y), ((back - side).x, (back - side).y)],
            violet.filled(),
        )))
        .map_err(&e)?;
    Ok(())
}

/// The dense trajectory and its support states.
fn draw_trajectory<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, plan: &Plan, path: &Path) -> Result<(), Error> {
    let e = err(path);
    let orange = RGBColor(255, 120, 0);
    chart
        .draw_series(LineSeries::new(plan.dense.iter().map(|(_, x)| (x[0], x[1])), orange.stroke_width(3)))
        .map_err(&e)?
        .label(format!("trajectory {:.1} m, clearance {:.1} m", plan.path_length_m, plan.min_clearance_m))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], orange.stroke_width(3)));
    chart
        .draw_series(plan.support.iter().map(|x| Circle::new((x[0], x[1]), 3, BLACK.filled())))
        .map_err(&e)?
        .label("support states")
        .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.filled()));
    Ok(())
}

/// A strip of own and target positions at the same times (0, T/4, …, T), joined.
fn draw_time_strip<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    input: &PlotInput<'_>,
    total: f64,
    path: &Path,
) -> Result<(), Error> {
    let e = err(path);
    for j in 0..=4 {
        let time = total * f64::from(j) / 4.0;
        let Some((_, own)) = input.plan.dense.iter().min_by(|a, b| (a.0 - time).abs().total_cmp(&(b.0 - time).abs()))
        else {
            continue;
        };
        for t in input.targets {
            let p = t.position_at(time);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(own[0], own[1]), (p.x, p.y)],
                    BLACK.mix(0.5).stroke_width(1),
                )))
                .map_err(&e)?;
            chart.draw_series(std::iter::once(Cross::new((p.x, p.y), 4, MAGENTA.stroke_width(2)))).map_err(&e)?;
        }
        chart
            .draw_series(std::iter::once(TriangleMarker::new((own[0], own[1]), 7, RGBColor(0, 90, 0).filled())))
            .map_err(&e)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!("  {time:.0} s"),
                (own[0], own[1]),
                ("sans-serif", 13).into_font(),
            )))
            .map_err(&e)?;
    }
    Ok(())
}

/// The start (green) and the goal (red).
fn draw_ends<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, plan: &Plan, path: &Path) -> Result<(), Error> {
    let e = err(path);
    if let (Some(s), Some(g)) = (plan.support.first(), plan.support.last()) {
        chart
            .draw_series(std::iter::once(Circle::new((s[0], s[1]), 8, GREEN.filled())))
            .map_err(&e)?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 10, y), 6, GREEN.filled()));
        chart
            .draw_series(std::iter::once(Circle::new((g[0], g[1]), 8, RED.filled())))
            .map_err(&e)?
            .label("goal")
            .legend(|(x, y)| Circle::new((x + 10, y), 6, RED.filled()));
    }
    Ok(())
}

type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// A window `(x0, x1, y0, y1)` of the map, metres.
type View = (f64, f64, f64, f64);

/// The storyboard's window: the own track, the goal, and the targets wherever they come within
/// four safe radii (or a quarter of the track's extent) of the own ship, padded by a tenth and by
/// the largest safe radius, squared (the image is square), and kept inside the map. A short route
/// on a large map is drawn at the scale of the encounter, not of the map.
fn storyboard_view(input: &Storyboard<'_>) -> View {
    let (lo, hi) = (input.sdf.origin(), input.sdf.extent());
    let mut pts: Vec<nalgebra::Vector2<f64>> = input.own.iter().map(|(_, p)| *p).collect();
    pts.push(input.goal);
    let extent = |pts: &[nalgebra::Vector2<f64>]| {
        pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY), |b, p| {
            (b.0.min(p.x), b.1.max(p.x), b.2.min(p.y), b.3.max(p.y))
        })
    };
    let own = extent(&pts);
    let span = (own.1 - own.0).max(own.3 - own.2);
    let r_max = input.safe_radii.iter().copied().fold(0.0, f64::max);
    for (k, track) in input.targets.iter().enumerate() {
        let near = (4.0 * input.safe_radii.get(k).copied().unwrap_or(0.0)).max(0.25 * span);
        for (i, q) in track.iter().enumerate() {
            if input.own.get(i).is_some_and(|(_, p)| (p - q).norm() <= near) {
                pts.push(*q);
            }
        }
    }
    let (x0, x1, y0, y1) = extent(&pts);
    if !(x0.is_finite() && y0.is_finite()) {
        return (lo.x, hi.x, lo.y, hi.y);
    }
    let pad = 0.1 * (x1 - x0).max(y1 - y0) + r_max + 5.0;
    let half = 0.5 * (x1 - x0).max(y1 - y0) + pad;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    // a square window, shifted (not shrunk) to stay on the map where the map is large enough
    let fit = |c: f64, lo: f64, hi: f64| {
        if hi - lo <= 2.0 * half {
            (lo, hi)
        } else {
            let c = c.clamp(lo + half, hi - half);
            (c - half, c + half)
        }
    };
    let (a, b) = fit(cx, lo.x, hi.x);
    let (c, d) = fit(cy, lo.y, hi.y);
    (a, b, c, d)
}

/// A chart over the map (or the window `view` of it) with its signed distance drawn as the colour
/// field (`blocks` × `blocks` rectangles) and, if positive, the safety-distance contour.
fn map_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    sdf: &SignedDistanceField,
    safety_distance_m: f64,
    view: Option<View>,
    blocks: usize,
    path: &Path,
) -> Result<Chart<'a, DB>, Error> {
    let e = err(path);
    let (lo, hi) = (sdf.origin(), sdf.extent());
    let half = sdf.cell() / 2.0;
    let (x0, x1, y0, y1) = view.unwrap_or((lo.x - half, hi.x + half, lo.y - half, hi.y + half));
    root.fill(&WHITE).map_err(&e)?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x east (m)")
        .y_desc("y north (m)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(&e)?;
    let (bw, bh) = ((x1 - x0) / blocks as f64, (y1 - y0) / blocks as f64);
    let mut rects = Vec::with_capacity(blocks * blocks);
    let mut margin = Vec::new();
    for r in 0..blocks {
        for c in 0..blocks {
            let (bx, by) = (x0 + c as f64 * bw, y0 + r as f64 * bh);
            let d = sdf.value(&nalgebra::Vector2::new(bx + bw / 2.0, by + bh / 2.0));
            rects.push(Rectangle::new([(bx, by), (bx + bw, by + bh)], colour(d).filled()));
            if safety_distance_m > 0.0 && (d - safety_distance_m).abs() < 0.5 * bw.max(bh) && (r + c) % 3 == 0 {
                margin.push((bx + bw / 2.0, by + bh / 2.0));
            }
        }
    }
    chart.draw_series(rects).map_err(&e)?;
    if safety_distance_m > 0.0 {
        chart
            .draw_series(margin.into_iter().map(|p| Circle::new(p, 1, RGBColor(255, 255, 255).filled())))
            .map_err(&e)?
            .label(format!("safety distance {safety_distance_m:.0} m"))
            .legend(|(x, y)| Circle::new((x + 10, y), 2, RGBColor(255, 255, 255).filled()));
    }
    Ok(chart)
}

/// A closed-loop run to draw as a storyboard: the own ship and the targets, sampled in time.
#[derive(Debug, Clone)]
pub struct Storyboard<'a> {
    /// Title line.
    pub title: String,
    /// The map's field.
    pub sdf: &'a SignedDistanceField,
    /// The own ship's track, `(t, position)`.
    pub own: &'a [(f64, nalgebra::Vector2<f64>)],
    /// Each target's track, at the same times as `own`.
    pub targets: &'a [Vec<nalgebra::Vector2<f64>>],
    /// Each target's safe radius, metres (drawn around it at each mark).
    pub safe_radii: &'a [f64],
    /// Mark both vessels every this many seconds at least (the paper's Fig. 21: 2 s); a longer
    /// mission is marked at a rounder, longer spacing ([`Storyboard::mark_every_s`]).
    pub every_s: f64,
    /// The goal.
    pub goal: nalgebra::Vector2<f64>,
}

/// At most this many marks on a storyboard: their time labels stay readable.
pub const MAX_MARKS: f64 = 25.0;

impl Storyboard<'_> {
    /// The spacing of the marks: `every_s`, or for a mission longer than [`MAX_MARKS`] of them the
    /// next of 1, 2, 5 × 10ⁿ seconds that keeps the marks within that number.
    ///
    /// ```
    /// # use planning::map::OccupancyGrid;
    /// # use planning::sdf::SignedDistanceField;
    /// # let sdf = SignedDistanceField::from_grid(&OccupancyGrid::from_shapes(nalgebra::Vector2::zeros(), 1.0, 10, 10, &[])?);
    /// let track = |t_end: f64| vec![(0.0, nalgebra::Vector2::zeros()), (t_end, nalgebra::Vector2::zeros())];
    /// let board = |own| planning::plot::Storyboard { title: String::new(), sdf: &sdf, own, targets: &[],
    ///     safe_radii: &[], every_s: 2.0, goal: nalgebra::Vector2::zeros() };
    /// let (short, long) = (track(30.0), track(780.0));
    /// assert_eq!(board(&short).mark_every_s(), 2.0); // the paper's 30 s: every 2 s
    /// assert_eq!(board(&long).mark_every_s(), 50.0); // 13 minutes: every 50 s
    /// # Ok::<(), planning::Error>(())
    /// ```
    pub fn mark_every_s(&self) -> f64 {
        let span = match (self.own.first(), self.own.last()) {
            (Some(a), Some(b)) => b.0 - a.0,
            _ => 0.0,
        };
        let wanted = span / MAX_MARKS;
        if wanted.is_nan() || wanted <= self.every_s {
            return self.every_s;
        }
        let decade = 10f64.powf(wanted.log10().floor());
        let step =
            [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * decade).find(|s| *s >= wanted).unwrap_or(10.0 * decade);
        step.max(self.every_s)
    }
}

/// Draws a storyboard to `path` (`.png` or `.svg`): tracks, and both vessels every
/// [`mark_every_s`](Storyboard::mark_every_s) with the time, the line between them and the target's safe radius.
pub fn plot_storyboard(path: &Path, input: &Storyboard<'_>) -> Result<(), Error> {
    register_font();
    match format_of(path)? {
        Format::Png => draw_storyboard(BitMapBackend::new(path, (900, 900)).into_drawing_area(), input, path, 250),
        Format::Svg => draw_storyboard(SVGBackend::new(path, (900, 900)).into_drawing_area(), input, path, 100),
    }
}

fn draw_storyboard<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    input: &Storyboard<'_>,
    path: &Path,
    blocks: usize,
) -> Result<(), Error> {
    let e = err(path);
    let mut chart = map_chart(&root, &input.title, input.sdf, 0.0, Some(storyboard_view(input)), blocks, path)?;
    let (orange, magenta) = (RGBColor(255, 120, 0), RGBColor(200, 0, 160));
    for (k, track) in input.targets.iter().enumerate() {
        let s = chart
            .draw_series(std::iter::once(PathElement::new(
                track.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>(),
                magenta.stroke_width(2),
            )))
            .map_err(&e)?;
        if k == 0 {
            s.label("targets (safe radius at each mark)")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], magenta.stroke_width(2)));
        }
    }
    chart
        .draw_series(LineSeries::new(input.own.iter().map(|(_, p)| (p.x, p.y)), orange.stroke_width(3)))
        .map_err(&e)?
        .label("own ship")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], orange.stroke_width(3)));
    let (mut next, every) = (0.0, input.mark_every_s());
    for (i, (t, p)) in input.own.iter().enumerate() {
        if *t + 1e-9 < next {
            continue;
        }
        next += every;
        for (k, track) in input.targets.iter().enumerate() {
            let Some(q) = track.get(i) else { continue };
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(p.x, p.y), (q.x, q.y)], BLACK.mix(0.35))))
                .map_err(&e)?;
            let r = input.safe_radii.get(k).copied().unwrap_or(0.0);
            let circle: Vec<(f64, f64)> = (0..=48)
                .map(|j| {
                    let a = f64::from(j) * std::f64::consts::TAU / 48.0;
                    (q.x + r * a.cos(), q.y + r * a.sin())
                })
                .collect();
            chart.draw_series(std::iter::once(PathElement::new(circle, magenta.mix(0.4)))).map_err(&e)?;
            chart.draw_series(std::iter::once(Cross::new((q.x, q.y), 4, magenta.stroke_width(2)))).map_err(&e)?;
        }
        chart
            .draw_series(std::iter::once(TriangleMarker::new((p.x, p.y), 6, RGBColor(0, 90, 0).filled())))
            .map_err(&e)?;
        chart
            .draw_series(std::iter::once(Text::new(format!("  {t:.0} s"), (p.x, p.y), ("sans-serif", 12).into_font())))
            .map_err(&e)?;
    }
    if let Some((_, s)) = input.own.first() {
        chart
            .draw_series(std::iter::once(Circle::new((s.x, s.y), 8, GREEN.filled())))
            .map_err(&e)?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 10, y), 6, GREEN.filled()));
    }
    chart
        .draw_series(std::iter::once(Circle::new((input.goal.x, input.goal.y), 8, RED.filled())))
        .map_err(&e)?
        .label("goal")
        .legend(|(x, y)| Circle::new((x + 10, y), 6, RED.filled()));
    finish(&mut chart, &root, path)
}

/// The along-track standard deviation over `R` against speed, 0 to 15 m/s, for `model` and for the
/// same model without the exponential calibration (`a = 1`, the paper's eq. 18): the paper's Fig. 6
/// point that the calibrated growth per m/s does not fade. PNG or SVG by extension.
pub fn plot_stretch(path: &Path, model: &DynamicModel) -> Result<(), Error> {
    register_font();
    match format_of(path)? {
        Format::Png => draw_stretch(BitMapBackend::new(path, (800, 500)).into_drawing_area(), model, path),
        Format::Svg => draw_stretch(SVGBackend::new(path, (800, 500)).into_drawing_area(), model, path),
    }
}

fn draw_stretch<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    model: &DynamicModel,
    path: &Path,
) -> Result<(), Error> {
    let e = err(path);
    let plain = DynamicModel { a: 1.0, ..*model };
    let curve =
        |m: &DynamicModel| (0..=150).map(|k| f64::from(k) * 0.1).map(|v| (v, m.stretch(v).sqrt())).collect::<Vec<_>>();
    let (c1, c0) = (curve(model), curve(&plain));
    let top = c1.iter().chain(&c0).map(|p| p.1).fold(1.0, f64::max) * 1.05;
    root.fill(&WHITE).map_err(&e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("along-track σ / R against speed (η = {}, a = {}, b = {})", model.eta, model.a, model.b),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..15.0, 0.0..top)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .x_desc("target speed (m/s)")
        .y_desc("σ_along / R")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(&e)?;
    chart
        .draw_series(LineSeries::new(c1, BLUE.stroke_width(3)))
        .map_err(&e)?
        .label("calibrated: √((ηv + 1) a^(bv)), eq. 19")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(3)));
    chart
        .draw_series(LineSeries::new(c0, RED.stroke_width(2)))
        .map_err(&e)?
        .label("uncalibrated: √(ηv + 1), eq. 18 (growth fades)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    finish(&mut chart, &root, path)
}
