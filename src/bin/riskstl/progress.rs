//! Progress on stderr (indicatif), drawn only when stderr is a terminal and `--quiet` was
//! not given: piped or redirected output never gets `\r` lines.
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// A progress bar or spinner that may be hidden.
pub struct Progress(ProgressBar);

/// Whether progress is drawn at all.
fn visible(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

impl Progress {
    /// A bar over `total` units of `unit` (e.g. "runs").
    pub fn bar(total: u64, unit: &str, quiet: bool) -> Progress {
        let bar = if visible(quiet) {
            ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr())
        } else {
            ProgressBar::hidden()
        };
        let template =
            format!("{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit} (eta {{eta}})");
        if let Ok(style) = ProgressStyle::with_template(&template) {
            bar.set_style(style.progress_chars("=> "));
        }
        Progress(bar)
    }

    /// A spinner with a message and the elapsed time, for work without a known length.
    pub fn spinner(message: &str, quiet: bool) -> Progress {
        let bar = if visible(quiet) {
            ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
        } else {
            ProgressBar::hidden()
        };
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
            bar.set_style(style);
        }
        bar.set_message(message.to_string());
        bar.enable_steady_tick(Duration::from_millis(120));
        Progress(bar)
    }

    /// `done` units so far.
    pub fn set(&self, done: u64) {
        self.0.set_position(done);
    }

    /// Remove the bar from the terminal.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}
