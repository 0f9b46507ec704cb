//! Writes the along-track stretch of the default dynamic-obstacle model against speed:
//! `cargo run --release -p dgpmp2-planning --example stretch_curve -- docs/stretch.png`.

fn main() -> Result<(), planning::Error> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "stretch.png".into());
    planning::plot::plot_stretch(std::path::Path::new(&out), &planning::dynamic::DynamicModel::default())
}
