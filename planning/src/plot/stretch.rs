//! The dynamic-obstacle model's along-track stretch against speed (the paper's Fig. 6 point).

use super::*;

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
