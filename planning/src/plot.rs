//! Plots of plans, like the paper's figures: the signed distance field as a colour field (land in
//! earth tones, water in blues that lighten with distance from land), the safety margin, the
//! trajectory and its support states, start (green) and goal (red). PNG or SVG by the file's
//! extension; text uses the bundled DejaVu Sans (no system fonts needed).

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::Error;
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

fn err<E: std::fmt::Debug>(path: &Path) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Io { path: path.display().to_string(), message: format!("plotting failed: {e:?}") }
}

/// Draws `input` to `path` (`.png` or `.svg`), 900 × 900 pixels.
pub fn plot_plan(path: &Path, input: &PlotInput<'_>) -> Result<(), Error> {
    register_font();
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => draw(BitMapBackend::new(path, (900, 900)).into_drawing_area(), input, path, 250),
        // fewer field blocks in SVG, where each is an element (about 1 MB)
        Some("svg") => draw(SVGBackend::new(path, (900, 900)).into_drawing_area(), input, path, 100),
        _ => Err(Error::invalid("plot", format!("{}: the plot file must end in .png or .svg", path.display()))),
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    input: &PlotInput<'_>,
    path: &Path,
    blocks: usize,
) -> Result<(), Error> {
    let e = err(path);
    let sdf = input.sdf;
    let (lo, hi) = (sdf.origin(), sdf.extent());
    let half = sdf.cell() / 2.0;
    let (x0, x1, y0, y1) = (lo.x - half, hi.x + half, lo.y - half, hi.y + half);
    root.fill(&WHITE).map_err(&e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&input.title, ("sans-serif", 20))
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
    // the field, in blocks × blocks rectangles
    let (bw, bh) = ((x1 - x0) / blocks as f64, (y1 - y0) / blocks as f64);
    let mut rects = Vec::with_capacity(blocks * blocks);
    let mut margin = Vec::new();
    for r in 0..blocks {
        for c in 0..blocks {
            let (bx, by) = (x0 + c as f64 * bw, y0 + r as f64 * bh);
            let d = sdf.value(&nalgebra::Vector2::new(bx + bw / 2.0, by + bh / 2.0));
            rects.push(Rectangle::new([(bx, by), (bx + bw, by + bh)], colour(d).filled()));
            if input.safety_distance_m > 0.0
                && (d - input.safety_distance_m).abs() < 0.5 * bw.max(bh)
                && (r + c) % 3 == 0
            {
                margin.push((bx + bw / 2.0, by + bh / 2.0));
            }
        }
    }
    chart.draw_series(rects).map_err(&e)?;
    chart
        .draw_series(margin.into_iter().map(|p| Circle::new(p, 1, RGBColor(255, 255, 255).filled())))
        .map_err(&e)?
        .label(format!("safety distance {:.0} m", input.safety_distance_m))
        .legend(|(x, y)| Circle::new((x + 10, y), 2, RGBColor(255, 255, 255).filled()));
    let plan = input.plan;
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
