//! The progress bar of a long run.

use std::io::IsTerminal;
use std::time::Instant;

/// A progress bar on stderr, shown only on a terminal and once the run has
/// taken a second: short runs and logs stay clean.
pub struct Progress {
    start: Instant,
    until: f64,
    terminal: bool,
    bar: Option<indicatif::ProgressBar>,
}

impl Progress {
    /// A bar for a run to `until`, not yet shown.
    pub fn new(until: f64) -> Progress {
        Progress {
            start: Instant::now(),
            until,
            terminal: std::io::stderr().is_terminal(),
            bar: None,
        }
    }

    /// The run has reached `t`.
    pub fn at(&mut self, t: f64) {
        if self.bar.is_none() && self.terminal && self.start.elapsed().as_secs_f64() > 1.0 {
            let bar = indicatif::ProgressBar::new(1000);
            if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {msg} ({elapsed})") {
                bar.set_style(style);
            }
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position((1000.0 * t / self.until).clamp(0.0, 1000.0) as u64);
            bar.set_message(format!("t = {t:.4} s of {} s", self.until));
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
