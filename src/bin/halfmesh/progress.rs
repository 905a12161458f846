//! Spinners on stderr for steps that can take a while, shown only on a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// A spinner that disappears when dropped; does nothing when stderr is not a terminal,
/// so pipes, files and test harnesses never see control characters.
pub struct Spinner(Option<ProgressBar>);

impl Spinner {
    /// Starts a spinner with `msg` (e.g. "reading mesh.obj").
    pub fn start(msg: impl Into<String>) -> Spinner {
        if !std::io::stderr().is_terminal() {
            return Spinner(None);
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
            bar.set_style(style);
        }
        bar.set_message(msg.into());
        // Ticking from a thread keeps the spinner alive while the work blocks this one.
        bar.enable_steady_tick(Duration::from_millis(120));
        Spinner(Some(bar))
    }
}

impl Drop for Spinner {
    fn drop(&mut self) {
        if let Some(bar) = self.0.take() {
            bar.finish_and_clear();
        }
    }
}

/// Runs `work` under a spinner showing `msg`.
pub fn with_spinner<T>(msg: impl Into<String>, work: impl FnOnce() -> T) -> T {
    let _spinner = Spinner::start(msg);
    work()
}
