//! One module per command of `dgpmp2`, and what they share: every command builds its standard
//! output as text and hands it back in an [`Output`], so that a failed write (a full disk, a closed
//! pipe) is reported by `main` as an error instead of a panic inside `println!`.

/// `say!(out, "...", args)`: one line of a command's standard output (`say!(out)`: an empty one).
macro_rules! say {
    ($out:expr) => {
        $out.push('\n')
    };
    ($out:expr, $($arg:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($out, $($arg)*); // writing to a String cannot fail
    }};
}

pub mod ais;
pub mod bench;
pub mod g2o;
pub mod live;
pub mod plan;
pub mod selfplay;
pub mod sim;

use std::io::Write as _;
use std::path::Path;

use clap::ValueEnum;

/// What a command produced: its standard output, and `failure` when the answer is honest but
/// unsafe (an infeasible plan, a collision) and the user did not ask to accept that; `main` then
/// exits with [`EXIT_UNSAFE`].
pub struct Output {
    /// Everything for standard output.
    pub stdout: String,
    /// Why the run counts as failed despite an answer.
    pub failure: Option<String>,
}

impl Output {
    /// An answer that is not a failure.
    pub fn answer(stdout: String) -> Output {
        Output { stdout, failure: None }
    }
}

/// Exit status of a run whose answer is unsafe (see [`Output::failure`]); errors exit with 1 and
/// usage errors with 2.
pub const EXIT_UNSAFE: u8 = 3;

/// Each item's report line (`Display`), as JSON and text print them.
pub use ::sim::scenario::json::lines;

/// CSV text of a header and rows (the csv crate quotes whatever needs quoting).
pub fn csv_text(header: &[String], rows: impl Iterator<Item = Vec<String>>) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let fail = |e: csv::Error| format!("writing CSV: {e}");
    w.write_record(header).map_err(fail)?;
    for row in rows {
        w.write_record(&row).map_err(fail)?;
    }
    let bytes = w.into_inner().map_err(|e| format!("writing CSV: {e}"))?;
    String::from_utf8(bytes).map_err(|e| format!("writing CSV: {e}"))
}

/// `--datum LAT,LON` in degrees, latitude within ±90° and longitude within ±180°.
pub fn parse_datum(datum: &str) -> Result<(f64, f64), String> {
    datum
        .split_once(',')
        .and_then(|(x, y)| Some((x.trim().parse::<f64>().ok()?, y.trim().parse::<f64>().ok()?)))
        .filter(|(x, y)| x.is_finite() && y.is_finite() && x.abs() <= 90.0 && y.abs() <= 180.0)
        .ok_or_else(|| format!("--datum: '{datum}' is not LAT,LON in degrees (latitude -90..90, longitude -180..180)"))
}

/// A line on standard error; a standard error that cannot be written to is ignored (there is
/// nowhere left to say so).
pub fn warn(message: &str) {
    let _ = writeln!(std::io::stderr(), "warning: {message}");
}

/// Writes a whole output file, naming it in the error.
pub fn write_file(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The receding horizon's options (`--horizon-s`, `--interval-s`, `--max-time`) shared by `sim`
/// and `bench --closed-loop`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Horizon {
    /// Longest look-ahead, seconds.
    pub horizon_s: Option<f64>,
    /// Time per interval, seconds: the plan gets `⌈horizon / interval⌉` intervals.
    pub interval_s: Option<f64>,
    /// Give up after this long, seconds.
    pub max_time_s: Option<f64>,
}

impl Horizon {
    /// Sets the planner's intervals from `interval_s` (with the horizon, or the scenario's whole
    /// duration without one).
    pub fn apply(&self, settings: &mut planning::planner::PlannerSettings) -> Result<(), String> {
        let names = ("--horizon-s", "--interval-s");
        ::sim::scenario::apply_interval(settings, self.horizon_s, self.interval_s, names).map_err(|e| match e {
            ::sim::Error::Invalid { field, message } => format!("{field} {message}"),
            e => e.to_string(),
        })
    }
}

/// A progress bar on standard error, drawn only when it is a terminal.
pub fn progress(len: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    let style = indicatif::ProgressStyle::with_template(&format!("[{{pos}}/{{len}}] {what} {{wide_msg}}"));
    if let Ok(style) = style {
        bar.set_style(style);
    }
    bar
}

/// The own ship's model of `sim` and `bench --closed-loop`.
#[derive(Copy, Clone, ValueEnum)]
pub enum ModelKind {
    /// Follows the plan exactly (the paper's "perfect autopilot").
    Perfect,
    /// The WAM-V 16's 3-DOF model (2.3 m/s) with line-of-sight guidance (also `3dof`).
    #[value(name = "wamv", alias = "3dof")]
    ThreeDof,
    /// The Telemetron's 3-DOF model (8 × 3 m, 9.7 m/s) with its course and speed autopilot.
    Telemetron,
    /// The first-order kinematic course/speed model (0–15 m/s, 15 °/s).
    Kinematic,
}

impl ModelKind {
    /// The mission's own-ship model.
    pub fn own_model(self) -> ::sim::mission::OwnModel {
        match self {
            ModelKind::Perfect => ::sim::mission::OwnModel::Perfect,
            ModelKind::ThreeDof => ::sim::mission::OwnModel::ThreeDof(Default::default(), Default::default()),
            ModelKind::Telemetron => ::sim::mission::OwnModel::Telemetron(Default::default()),
            ModelKind::Kinematic => ::sim::mission::OwnModel::Kinematic,
        }
    }

    /// Its name in output.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Perfect => "perfect",
            ModelKind::ThreeDof => "wamv",
            ModelKind::Telemetron => "telemetron",
            ModelKind::Kinematic => "kinematic",
        }
    }
}

/// One fairway's verdict as a line of text: what it is, the time in it and against its rule.
pub fn fairway_line(k: usize, f: &colregs::fairway::FairwayVerdict) -> String {
    let what = match f.kind {
        "narrow_channel" => "on the port half",
        "traffic_lane" => "neither with the flow nor across it",
        _ => "not crossing",
    };
    let name = f.name.as_deref().map(|n| format!(" ({n})")).unwrap_or_default();
    let verdict = if f.compliant { "compliant" } else { "not compliant" };
    format!(
        "fairway {k}{name}: {}, rule {}: {:.0} s inside, {:.0} s {what}: {verdict}",
        f.kind, f.rule, f.inside_s, f.wrong_s
    )
}
