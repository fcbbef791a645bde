//! A progress bar on stderr for long runs: drawn only when stderr is a terminal, at most ten
//! times a second, and erased at the end, so logs and pipes stay clean.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// A progress bar.
pub struct Progress {
    label: String,
    total: f64,
    enabled: bool,
    last: Option<Instant>,
    started: Instant,
}

impl Progress {
    /// A bar for `total` units; `enabled = false` (or a non-terminal stderr) draws nothing.
    pub fn new(label: &str, total: f64, enabled: bool) -> Progress {
        Progress {
            label: label.to_string(),
            total: total.max(f64::MIN_POSITIVE),
            enabled: enabled && std::io::stderr().is_terminal(),
            last: None,
            started: Instant::now(),
        }
    }

    /// Shows `done` of the total with a note after the bar.
    pub fn update(&mut self, done: f64, note: &str) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        if self
            .last
            .is_some_and(|l| now.duration_since(l) < Duration::from_millis(100))
        {
            return;
        }
        self.last = Some(now);
        let frac = (done / self.total).clamp(0.0, 1.0);
        let width = 30;
        let filled = (frac * width as f64).round() as usize;
        let bar: String = "#".repeat(filled) + &".".repeat(width - filled);
        let mut e = std::io::stderr().lock();
        let _ = write!(
            e,
            "\r{} [{bar}] {:5.1} % {note} ({:.0} s)\x1b[K",
            self.label,
            100.0 * frac,
            self.started.elapsed().as_secs_f64()
        );
        let _ = e.flush();
    }

    /// Erases the bar.
    pub fn finish(&mut self) {
        if self.enabled && self.last.is_some() {
            let mut e = std::io::stderr().lock();
            let _ = write!(e, "\r\x1b[K");
            let _ = e.flush();
        }
    }
}
