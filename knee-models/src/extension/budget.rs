//! What the search for a rest state may spend: iterations and wall time
//! (the simulation file's `[start]`), and a stop asked for by Ctrl-C, so
//! that a mistyped parameter cannot keep a search running unseen for
//! minutes before it fails.
//!
//! The search is deep (guesses, relaxations, Newton and pseudo-transient
//! iterations, each in a function of its own), so rather than hand an
//! allowance down to each, the outermost search opens one on its thread
//! ([`within`]) and the iterations draw on it ([`charge`], [`check`]);
//! searches inside it (the bend's hip search resting the leg at each trial)
//! share it.

use std::cell::RefCell;
use std::time::{Duration, Instant};

use crate::interrupt;
use crate::params::simulation::StartBudget;

/// How far a search has got.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Iterations so far.
    pub iterations: usize,
    /// Wall time so far, s.
    pub seconds: f64,
    /// The smallest acceleration residual reached (rad/s², m/s²).
    pub best_residual: f64,
}

/// Why a search gave up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// `start.max_iterations` reached.
    Iterations,
    /// `start.max_seconds` reached.
    Seconds,
    /// A stop was asked for.
    Interrupted,
}

/// A search given up: the rest search reports it as its error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaveUp {
    /// Why.
    pub limit: Limit,
    /// The allowance's figure for it (iterations or seconds).
    pub allowed: f64,
    /// How far the search got.
    pub progress: Progress,
}

impl std::fmt::Display for GaveUp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = &self.progress;
        match self.limit {
            Limit::Iterations => write!(
                f,
                "the rest search used its {} iterations (the simulation file's start.max_iterations)",
                self.allowed
            )?,
            Limit::Seconds => write!(
                f,
                "the rest search used its {} s (the simulation file's start.max_seconds)",
                self.allowed
            )?,
            Limit::Interrupted => write!(f, "the rest search was interrupted")?,
        }
        write!(
            f,
            " after {} iterations in {:.1} s; the smallest acceleration residual reached was {:.3e}",
            p.iterations, p.seconds, p.best_residual
        )
    }
}

/// How often a search in progress is reported.
const REPORT_EVERY: Duration = Duration::from_secs(1);

struct Search {
    limits: StartBudget,
    started: Instant,
    iterations: usize,
    best: f64,
    reported: Instant,
}

impl Search {
    fn progress(&self) -> Progress {
        Progress {
            iterations: self.iterations,
            seconds: self.started.elapsed().as_secs_f64(),
            best_residual: self.best,
        }
    }

    fn check(&self) -> Result<(), GaveUp> {
        let progress = self.progress();
        let (limit, allowed) = if interrupt::requested() {
            (Limit::Interrupted, 0.0)
        } else if self.iterations >= self.limits.max_iterations {
            (Limit::Iterations, self.limits.max_iterations as f64)
        } else if progress.seconds >= self.limits.max_seconds {
            (Limit::Seconds, self.limits.max_seconds)
        } else {
            return Ok(());
        };
        Err(GaveUp {
            limit,
            allowed,
            progress,
        })
    }
}

type Reporter = Box<dyn FnMut(&Progress)>;

thread_local! {
    static SEARCH: RefCell<Option<Search>> = const { RefCell::new(None) };
    static REPORTER: RefCell<Option<Reporter>> = const { RefCell::new(None) };
}

/// Closes the search a [`within`] opened, however it ends.
struct Opened;

impl Drop for Opened {
    fn drop(&mut self) {
        SEARCH.with_borrow_mut(|s| *s = None);
    }
}

/// Runs `search` with the allowance `limits`, or inside the allowance
/// already open on this thread. The search's progress is reported as it
/// ends, found or not.
pub fn within<T>(limits: &StartBudget, search: impl FnOnce() -> T) -> T {
    let opened = SEARCH.with_borrow_mut(|s| {
        if s.is_some() {
            return None;
        }
        let now = Instant::now();
        *s = Some(Search {
            limits: limits.clone(),
            started: now,
            iterations: 0,
            best: f64::INFINITY,
            reported: now,
        });
        Some(Opened)
    });
    let result = search();
    if opened.is_some() {
        let progress = SEARCH.with_borrow(|s| s.as_ref().map(Search::progress));
        progress.into_iter().for_each(|p| report(&p));
    }
    drop(opened);
    result
}

fn report(progress: &Progress) {
    REPORTER.with_borrow_mut(|r| {
        if let Some(report) = r {
            report(progress);
        }
    });
}

/// Runs `f`, every search on this thread meanwhile reporting its progress
/// to `report` about once a second and as it ends.
pub fn reporting<T>(report: impl FnMut(&Progress) + 'static, f: impl FnOnce() -> T) -> T {
    let earlier = REPORTER.with_borrow_mut(|r| r.replace(Box::new(report)));
    let result = f();
    REPORTER.with_borrow_mut(|r| *r = earlier);
    result
}

/// One iteration of the search, which left an acceleration residual of
/// `residual`; an error once the allowance is spent or a stop asked for.
pub fn charge(residual: f64) -> Result<(), GaveUp> {
    let due = SEARCH.with_borrow_mut(|s| {
        let s = s.as_mut()?;
        s.iterations += 1;
        s.best = s.best.min(residual);
        (s.reported.elapsed() >= REPORT_EVERY).then(|| {
            s.reported = Instant::now();
            s.progress()
        })
    });
    if let Some(progress) = due {
        report(&progress);
    }
    check()
}

/// An error once the allowance is spent or a stop asked for (outside a
/// search, only the latter).
pub fn check() -> Result<(), GaveUp> {
    SEARCH.with_borrow(|s| match s {
        Some(s) => s.check(),
        None if interrupt::requested() => Err(GaveUp {
            limit: Limit::Interrupted,
            allowed: 0.0,
            progress: Progress {
                iterations: 0,
                seconds: 0.0,
                best_residual: f64::INFINITY,
            },
        }),
        None => Ok(()),
    })
}

/// Whether the search must stop now: for a relaxation's simulation to
/// end early.
pub fn spent() -> bool {
    check().is_err()
}
