//! The coverage bound's work limit and stop flag (issue 44, case 3): a HiGHS MIP callback that
//! interrupts the search once its LP iterations reach a limit, or once the caller's stop flag
//! says so, and that records the nodes and LP iterations the search used.
//!
//! HiGHS's own limits count nodes (`mip_max_nodes`) or the clock; a node limit does not bound a
//! root node whose cut loop and heuristics ran 40 000 simplex iterations for a minute on 22 500
//! columns, and the clock is not the same on two machines. The total of LP iterations is work
//! that does not depend on the machine (one thread, `parallel = "off"`), which HiGHS hands to a
//! user callback; the `highs` crate does not wrap callbacks, so this module calls `highs-sys`
//! directly. It is the crate's only `unsafe` code, kept to the two calls and the callback.

use std::ffi::c_void;
use std::os::raw::{c_char, c_int};

/// Why a search was interrupted by [`Work`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Interrupted {
    /// The LP-iteration limit was reached.
    LpIterations,
    /// The caller's stop flag said stop.
    Stopped,
}

/// What the callback reads and writes during one solve; lives on the caller's stack for the
/// whole of `Highs_run`.
pub(super) struct Work<'a> {
    /// Interrupt once the MIP's LP iterations reach this.
    pub lp_iteration_limit: u64,
    /// Interrupt once this says true.
    pub stop: Option<&'a (dyn Fn() -> bool + Sync)>,
    /// The last node count HiGHS reported.
    pub nodes: u64,
    /// The last total of LP iterations HiGHS reported.
    pub lp_iterations: u64,
    /// Set when the callback interrupted the search.
    pub interrupted: Option<Interrupted>,
}

/// The callback: HiGHS calls it at each of its MIP limit checks (root cut rounds and nodes).
/// It reads two counters, asks the stop flag and may set `user_interrupt`; it never unwinds
/// (the stop flag is the caller's `Fn`, which covey's callers write as an atomic load).
unsafe extern "C" fn on_check(
    callback_type: c_int,
    _message: *const c_char,
    data_out: *const highs_sys::HighsCallbackDataOut,
    data_in: *mut highs_sys::HighsCallbackDataIn,
    user: *mut c_void,
) {
    if callback_type != highs_sys::kHighsCallbackMipInterrupt as c_int
        || data_out.is_null()
        || data_in.is_null()
        || user.is_null()
    {
        return;
    }
    // SAFETY: `user` is the `&mut Work` that `install` registered, alive for the whole run
    // (`install`'s contract); HiGHS passes valid data pointers to an active callback and runs
    // it on the solving thread only (one thread, `parallel = "off"`).
    let (work, out, input) = unsafe { (&mut *(user as *mut Work<'_>), &*data_out, &mut *data_in) };
    work.nodes = out.mip_node_count.max(0) as u64;
    work.lp_iterations = out.mip_total_lp_iterations.max(0) as u64;
    let why = if work.stop.is_some_and(|stop| stop()) {
        Some(Interrupted::Stopped)
    } else if work.lp_iterations >= work.lp_iteration_limit {
        Some(Interrupted::LpIterations)
    } else {
        None
    };
    if let Some(why) = why {
        work.interrupted = Some(why);
        input.user_interrupt = 1;
    }
}

/// HiGHS refused to register or start the work-limit callback: the statuses it returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("HiGHS refused the work-limit callback (status {set}, {start})")]
pub(super) struct CallbackRefused {
    /// `Highs_setCallback`'s status.
    set: highs_sys::HighsInt,
    /// `Highs_startCallback`'s status.
    start: highs_sys::HighsInt,
}

/// Registers [`on_check`] with `work` on `model` and starts its MIP-interrupt callback; an error
/// if HiGHS refuses. `work` must outlive the solve of `model` (the caller keeps it on its
/// stack across `try_solve`).
pub(super) fn install(
    model: &mut highs::Model,
    work: &mut Work<'_>,
) -> Result<(), CallbackRefused> {
    let highs = model.as_mut_ptr();
    // SAFETY: `highs` is the live Highs instance the model owns; `work` outlives the run (the
    // contract above), and the callback only touches it through the pointer given here.
    let (set, start) = unsafe {
        let set = highs_sys::Highs_setCallback(
            highs,
            Some(on_check),
            work as *mut Work<'_> as *mut c_void,
        );
        let start = highs_sys::Highs_startCallback(
            highs,
            highs_sys::kHighsCallbackMipInterrupt as highs_sys::HighsInt,
        );
        (set, start)
    };
    let ok = highs_sys::kHighsStatusOk as highs_sys::HighsInt;
    if set != ok || start != ok {
        return Err(CallbackRefused { set, start });
    }
    Ok(())
}
