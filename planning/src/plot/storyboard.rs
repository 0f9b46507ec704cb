//! A closed-loop run as a storyboard: both vessels marked in time along their tracks.

use super::*;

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
    /// Narrow channels, traffic lanes and separation zones (their edges and centreline are drawn).
    pub fairways: &'a [Fairway],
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
    ///     safe_radii: &[], every_s: 2.0, goal: nalgebra::Vector2::zeros(), fairways: &[] };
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
    let view = storyboard_view(input);
    let inside = |q: &nalgebra::Vector2<f64>| (view.0..=view.1).contains(&q.x) && (view.2..=view.3).contains(&q.y);
    let mut chart = map_chart(&root, &input.title, input.sdf, 0.0, Some(view), blocks, path)?;
    for (k, f) in input.fairways.iter().enumerate() {
        draw_fairway(&mut chart, f, k == 0, path)?;
    }
    let (orange, magenta) = (RGBColor(255, 120, 0), RGBColor(200, 0, 160));
    for (k, track) in input.targets.iter().enumerate() {
        // (only the parts inside the window; the legend's entry even for a target never in it)
        let mut runs = inside_runs(track.iter().map(|p| (p.x, p.y)), view);
        if runs.is_empty() {
            runs.push(vec![]);
        }
        let s = chart
            .draw_series(runs.into_iter().map(|run| PathElement::new(run, magenta.stroke_width(2))))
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
            // a target outside the window is not marked (plotters would pin it to the frame)
            let Some(q) = track.get(i).filter(|q| inside(q)) else { continue };
            chart
                .draw_series(std::iter::once(PathElement::new(vec![(p.x, p.y), (q.x, q.y)], BLACK.mix(0.35))))
                .map_err(&e)?;
            let r = input.safe_radii.get(k).copied().unwrap_or(0.0);
            let circle = (0..=48).map(|j| {
                let a = f64::from(j) * std::f64::consts::TAU / 48.0;
                (q.x + r * a.cos(), q.y + r * a.sin())
            });
            chart
                .draw_series(inside_runs(circle, view).into_iter().map(|run| PathElement::new(run, magenta.mix(0.4))))
                .map_err(&e)?;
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
