//! How a mission runs: its options (the controller's threads, started once) — what the callers
//! choose beside the scenario.
//!
//! Plain data and a rayon pool; it never depends on rendering.

use std::sync::Arc;

/// How to run a mission.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Threads for the per-UAV controller (one: no thread pool).
    pub threads: Threads,
}

/// The per-UAV controller's worker threads, counted and started once ([`Threads::new`]): a
/// count outside the limit or a pool the system refuses is an error there, never a mission
/// that quietly runs on one thread.
#[derive(Clone, Debug)]
pub struct Threads {
    n: usize,
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl Default for Threads {
    fn default() -> Self {
        Threads { n: 1, pool: None }
    }
}

/// Why [`Threads::new`] refused.
#[derive(Debug, thiserror::Error)]
pub enum ThreadsError {
    /// Outside the limit ([`crate::scenario::limits::check_threads`]).
    #[error(transparent)]
    Count(#[from] crate::scenario::limits::LimitError),
    /// The system would not start the threads.
    #[error("could not start {n} threads: {source}")]
    Pool {
        /// Threads asked for.
        n: usize,
        /// Rayon's reason.
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
}

impl Threads {
    /// `n` threads, checked against the limit and started (none for one thread).
    pub fn new(n: usize) -> Result<Threads, ThreadsError> {
        crate::scenario::limits::check_threads(n)?;
        if n == 1 {
            return Ok(Threads::default());
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|source| ThreadsError::Pool { n, source })?;
        Ok(Threads {
            n,
            pool: Some(Arc::new(pool)),
        })
    }

    /// How many.
    pub fn count(&self) -> usize {
        self.n
    }

    /// The pool, when more than one.
    pub(crate) fn pool(&self) -> Option<&rayon::ThreadPool> {
        self.pool.as_deref()
    }
}
