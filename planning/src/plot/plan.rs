//! A plan over its map: the trajectory, its support states, the targets' tracks and risk fields,
//! the fairways, start and goal.

use super::*;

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
