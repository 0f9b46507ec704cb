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

mod plan;
mod storyboard;
mod stretch;

pub use plan::{PlotInput, plot_plan};
pub use storyboard::{MAX_MARKS, Storyboard, plot_storyboard};
pub use stretch::plot_stretch;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // ok to ignore: the bundled font is valid; if it were not, text would fall back to nothing
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/DejaVuSans.ttf"),
        );
    });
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

type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// A window `(x0, x1, y0, y1)` of the map, metres.
type View = (f64, f64, f64, f64);

/// The runs of consecutive points of `pts` inside `view` (x0, x1, y0, y1): plotters pins a point
/// outside the chart to its border, so a path leaving the window would run along the frame.
fn inside_runs(pts: impl IntoIterator<Item = (f64, f64)>, view: View) -> Vec<Vec<(f64, f64)>> {
    let (x0, x1, y0, y1) = view;
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (x, y) in pts {
        if (x0..=x1).contains(&x) && (y0..=y1).contains(&y) {
            runs.last_mut().expect("never empty").push((x, y)); // ok: starts with one, refilled below
        } else if !runs.last().expect("never empty").is_empty() {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| r.len() >= 2);
    runs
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

#[cfg(test)]
mod tests {
    #[test]
    fn a_path_is_cut_where_it_leaves_the_window() {
        let pts = [(0.0, 0.0), (1.0, 1.0), (5.0, 1.0), (2.0, 2.0), (3.0, 3.0), (9.0, 9.0)];
        let runs = super::inside_runs(pts, (0.0, 4.0, 0.0, 4.0));
        assert_eq!(runs, vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
        assert!(super::inside_runs([(9.0, 9.0), (8.0, 8.0)], (0.0, 4.0, 0.0, 4.0)).is_empty());
    }
}
