//! SIGINT, SIGTERM and SIGHUP (a closed terminal, issue 44) are not failures (issue 12, case
//! 11): a command that writes an output folder catches them ([`Stop::catch`]), stops at its next
//! step, writes what it has done the usual whole-or-absent way and ends with [`Interrupted`]: the
//! conventional exit code 128 + signal (130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP), so
//! shells and scripts still see that it was stopped, with a complete folder to read. A second signal while it is finishing ends the process at
//! once with the same code, leaving at most a hidden staging folder.

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM, SIGXFSZ};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// Whether, and by which signal, the command was asked to stop.
#[derive(Clone, Debug)]
pub struct Stop {
    asked: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

impl Stop {
    /// Catches SIGINT, SIGTERM and SIGHUP from now on.
    pub fn catch() -> anyhow::Result<Stop> {
        let stop = Stop {
            asked: Arc::new(AtomicBool::new(false)),
            signal: Arc::new(AtomicUsize::new(0)),
        };
        for sig in [SIGINT, SIGTERM, SIGHUP] {
            // The order matters: the first handler ends the process when the flag is already
            // set (a second signal), the next ones set it.
            let code = 128 + sig as u32;
            signal_hook::flag::register_conditional_shutdown(sig, code as i32, stop.asked.clone())?;
            signal_hook::flag::register_usize(sig, stop.signal.clone(), sig as usize)?;
            signal_hook::flag::register(sig, stop.asked.clone())?;
        }
        Ok(stop)
    }

    /// Whether a signal asked the command to stop.
    pub fn asked(&self) -> bool {
        self.asked.load(Ordering::Relaxed)
    }

    /// The signal that asked, once one has.
    fn signal(&self) -> Option<i32> {
        match self.signal.load(Ordering::Relaxed) {
            0 => None,
            s => Some(s as i32),
        }
    }

    /// `Err(Interrupted)` saying `what` was written, if a signal asked the command to stop.
    pub fn check(&self, what: impl FnOnce() -> String) -> Result<(), Interrupted> {
        match self.signal() {
            Some(signal) if self.asked() => Err(Interrupted {
                signal,
                message: what(),
            }),
            _ => Ok(()),
        }
    }
}

/// A command stopped by a signal after writing what it had: exit code 128 + signal.
#[derive(Debug)]
pub struct Interrupted {
    /// The signal.
    pub signal: i32,
    /// What was written.
    pub message: String,
}

impl Interrupted {
    /// 130 for SIGINT, 143 for SIGTERM.
    pub fn exit_code(&self) -> u8 {
        u8::try_from(128 + self.signal).unwrap_or(1)
    }
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = match self.signal {
            SIGINT => "SIGINT",
            SIGTERM => "SIGTERM",
            SIGHUP => "SIGHUP",
            _ => "a signal",
        };
        write!(f, "interrupted by {name}: {}", self.message)
    }
}

impl std::error::Error for Interrupted {}

/// Makes a file over the size limit (`ulimit -f`) a write error instead of SIGXFSZ's silent
/// end of the process (issue 44): the write that crosses the limit fails with EFBIG, and the
/// command says so, leaving the previous output folder whole (outputs are staged, then renamed).
pub fn file_size_limit_is_an_error() {
    // A handler that only sets a flag nobody reads replaces the default action (terminate);
    // where it cannot be installed the default stays.
    let _ = signal_hook::flag::register(SIGXFSZ, Arc::new(AtomicBool::new(false)));
}
