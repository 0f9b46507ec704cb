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

pub mod bench;
pub mod g2o;
pub mod plan;
pub mod sim;

use std::io::Write as _;
use std::path::Path;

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

/// A line on standard error; a standard error that cannot be written to is ignored (there is
/// nowhere left to say so).
pub fn warn(message: &str) {
    let _ = writeln!(std::io::stderr(), "warning: {message}");
}

/// Writes a whole output file, naming it in the error.
pub fn write_file(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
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
