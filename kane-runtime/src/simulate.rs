//! The simulation driver: integrates a [`Dynamics`] model with any
//! [`Integrator`], holding the inputs between updates of a discrete
//! controller, projecting onto the constraints after each step, reporting
//! at fixed intervals and stopping at events.
//!
//! Steps are cut to land exactly on control instants and sampling
//! instants, so that a controller sees the state at its own period and the
//! samples are the integrator's own solution, not interpolated. Between
//! those instants an adaptive integrator takes whatever steps its
//! tolerance allows.
//!
//! The [`Driver`] steps any [`State`]: [`Driver::run`] takes a generated
//! model's arrays and an [`Integrator`] on them ([`Simulation`]),
//! [`Driver::integrate`] any [`System`] and [`Method`], such as a model
//! interpreted from its file on vectors ([`DynSimulation`]).

use crate::State;
use crate::dynamics::{Dynamics, Residuals, System};
use crate::integrate::{Integrator, Method, Rejection, StepError};
use crate::project::ProjectError;
use crate::solve::SolveError;
use std::fmt;

/// [`Summary::stopped_by`] of a run stopped by [`Driver::interrupt_when`].
pub const INTERRUPTED: &str = "an interruption";

/// The state at one instant, with what the right-hand side gives there:
/// states and derivatives `X`, multipliers `L`, inputs `R`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot<X, L, R> {
    /// Time.
    pub t: f64,
    /// The state `(q, u)`.
    pub x: X,
    /// Its derivative `(q', u')`.
    pub dx: X,
    /// The multipliers (constraint forces).
    pub lambda: L,
    /// The inputs in force.
    pub r: R,
}

/// A [`Snapshot`] of a generated model, in arrays.
pub type Sample<const NX: usize, const NC: usize, const NR: usize> = Snapshot<[f64; NX], [f64; NC], [f64; NR]>;

/// A [`Snapshot`] of a model whose sizes are known at run time, in vectors.
pub type DynSample = Snapshot<Vec<f64>, Vec<f64>, Vec<f64>>;

/// The [`Driver`] of a generated model, on arrays.
pub type Simulation<'a, const NX: usize, const NC: usize, const NR: usize> =
    Driver<'a, [f64; NX], [f64; NC], [f64; NR]>;

/// The [`Driver`] of a model whose sizes are known at run time, on vectors.
pub type DynSimulation<'a> = Driver<'a, Vec<f64>, Vec<f64>, Vec<f64>>;

/// Why a run stopped before its end time, or failed.
#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    /// The constrained solve failed (a singular mass or constraint matrix).
    Solve(SolveError),
    /// A derivative or state became NaN or infinite.
    NonFinite,
    /// The adaptive step fell below its minimum: the integration diverged.
    StepUnderflow {
        /// The step that was needed.
        h: f64,
        /// Why the last step tried was rejected.
        last: Option<Rejection<SolveError>>,
    },
    /// Projection onto the constraints failed.
    Projection(ProjectError),
    /// A constraint residual exceeded the limit set.
    ConstraintViolated {
        /// The residuals.
        residuals: Residuals,
        /// The limit.
        limit: f64,
    },
    /// The controller gave up (saturation, a target out of reach...).
    Controller(String),
}

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cause::Solve(e) => write!(f, "{e}"),
            Cause::NonFinite => write!(f, "the state or its derivative is no longer finite"),
            Cause::StepUnderflow { h, last } => {
                write!(f, "the integration diverged: the step size fell to {h:.3e} s")?;
                match last {
                    Some(why) => write!(f, " ({why})"),
                    None => Ok(()),
                }
            }
            Cause::Projection(e) => write!(f, "{e}"),
            Cause::ConstraintViolated { residuals, limit } => write!(
                f,
                "a constraint is violated by {:e} at position level and {:e} at velocity level (limit {limit:e})",
                residuals.position, residuals.velocity
            ),
            Cause::Controller(why) => write!(f, "the controller failed: {why}"),
        }
    }
}

/// A failed run: when, where and why. What the observer was given before
/// stays valid.
#[derive(Clone, Debug, PartialEq)]
pub struct SimError {
    /// When.
    pub t: f64,
    /// The last good state: where the failed step started, or the state
    /// that failed a check after a step (a projection, the residual limit).
    pub state: Vec<f64>,
    /// Why.
    pub cause: Cause,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at t = {} s: {} (state {:?})", self.t, self.cause, self.state)
    }
}

impl std::error::Error for SimError {}

impl From<StepError<SolveError>> for SimError {
    fn from(e: StepError<SolveError>) -> SimError {
        let (t, state, cause) = match e {
            StepError::Rhs { t, state, error } => (t, state, Cause::Solve(error)),
            StepError::NonFinite { t, state } => (t, state, Cause::NonFinite),
            StepError::StepUnderflow { t, state, h, last } => (t, state, Cause::StepUnderflow { h, last }),
        };
        SimError { t, state, cause }
    }
}

/// How a run ended, and what it cost.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// The time reached.
    pub t: f64,
    /// The event that stopped the run, if one did.
    pub stopped_by: Option<String>,
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by error control.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
    /// Wall time spent inside them, s: with `rhs_evaluations`, the cost of
    /// one, apart from the integrator's linear algebra, the projection, the
    /// events, the controller and the observer.
    pub rhs_seconds: f64,
    /// Controller updates.
    pub control_updates: usize,
    /// The largest constraint residuals seen after each step.
    pub worst_residuals: Residuals,
}

/// A model whose right-hand-side evaluations are counted and timed.
struct Counted<'m, D> {
    model: &'m D,
    calls: std::cell::Cell<usize>,
    seconds: std::cell::Cell<f64>,
}

impl<D> Counted<'_, D> {
    /// The model's right-hand side at `(t, x)` under `r`, counted and timed.
    fn rhs<X, L, R>(&self, t: f64, x: &X, r: &R) -> Result<(X, L), SolveError>
    where
        D: System<X, L, R>,
    {
        self.calls.set(self.calls.get() + 1);
        let clock = std::time::Instant::now();
        let result = self.model.rhs(t, x, r);
        self.seconds.set(self.seconds.get() + clock.elapsed().as_secs_f64());
        result
    }

    /// The evaluations so far and the seconds they took.
    fn cost(&self) -> (usize, f64) {
        (self.calls.get(), self.seconds.get())
    }

    /// `x'` alone, for the integrator's stages.
    fn derivative<X, L, R>(&self, t: f64, x: &X, r: &R) -> Result<X, SolveError>
    where
        D: System<X, L, R>,
    {
        self.rhs::<X, L, R>(t, x, r).map(|(dx, _)| dx)
    }

    /// The full sample at `(t, x)`, failing on a non-finite result.
    fn sample<X: State, L: State, R>(&self, t: f64, x: X, r: R) -> Result<Snapshot<X, L, R>, SimError>
    where
        D: System<X, L, R>,
    {
        let fail = |cause| SimError {
            t,
            state: x.as_ref().to_vec(),
            cause,
        };
        let (dx, lambda) = self.rhs(t, &x, &r).map_err(|e| fail(Cause::Solve(e)))?;
        if dx.as_ref().iter().chain(lambda.as_ref()).all(|v| v.is_finite()) {
            Ok(Snapshot { t, x, dx, lambda, r })
        } else {
            Err(fail(Cause::NonFinite))
        }
    }
}

type Controller<'a, X, L, R> = Box<dyn FnMut(&Snapshot<X, L, R>) -> Result<R, String> + 'a>;
type EventFn<'a, X, L, R> = Box<dyn FnMut(&Snapshot<X, L, R>) -> f64 + 'a>;

/// A run's settings and hooks on states `X`, multipliers `L` and inputs
/// `R`, built up with its methods and then [`run`](Driver::run) or
/// [`integrate`](Driver::integrate).
pub struct Driver<'a, X, L, R> {
    t_end: f64,
    sample: Option<f64>,
    projection: Option<f64>,
    max_residual: Option<f64>,
    controller: Option<(f64, Controller<'a, X, L, R>)>,
    events: Vec<(String, EventFn<'a, X, L, R>)>,
    interrupt: Option<Box<dyn FnMut() -> bool + 'a>>,
}

/// How finely an event's time is located: to this fraction of a second or
/// of the time, whichever is larger.
const EVENT_TIME_TOLERANCE: f64 = 1e-12;

impl<'a, X: State, L: State, R: Clone> Driver<'a, X, L, R> {
    /// A run to `t_end` reporting every step, with no controller, no
    /// projection and no events.
    pub fn until(t_end: f64) -> Self {
        Driver {
            t_end,
            sample: None,
            projection: None,
            max_residual: None,
            controller: None,
            events: Vec::new(),
            interrupt: None,
        }
    }

    /// Reports every `dt` seconds (and at the start and the end) instead of
    /// every step; the steps are cut to land on the reporting instants.
    pub fn sample_every(mut self, dt: f64) -> Self {
        self.sample = Some(dt);
        self
    }

    /// Projects the state onto the constraints after every step, to `tol`
    /// in the constraints' own units.
    pub fn project(mut self, tol: f64) -> Self {
        self.projection = Some(tol);
        self
    }

    /// Fails the run when a constraint residual (after any projection)
    /// exceeds `limit`.
    pub fn max_residual(mut self, limit: f64) -> Self {
        self.max_residual = Some(limit);
        self
    }

    /// Runs `update` at the start and every `period` seconds; the inputs
    /// it returns are held (zero-order hold) until the next update. It
    /// sees the state, accelerations and multipliers at the update instant.
    pub fn control(mut self, period: f64, update: impl FnMut(&Snapshot<X, L, R>) -> Result<R, String> + 'a) -> Self {
        self.controller = Some((period, Box::new(update)));
        self
    }

    /// Stops the run where `g` first becomes non-negative (at the start,
    /// inside a step, located by bisection to about 1e-12 s, or at a
    /// control update whose new inputs make it so); the summary names the
    /// event.
    pub fn stop_when(mut self, name: &str, g: impl FnMut(&Snapshot<X, L, R>) -> f64 + 'a) -> Self {
        self.events.push((name.to_owned(), Box::new(g)));
        self
    }

    /// Stops the run after any step at whose end `asked` says so (a flag a
    /// signal handler sets, a deadline), reporting the state reached; the
    /// summary's `stopped_by` is [`INTERRUPTED`]. Unlike an event, it is
    /// not located inside the step: it depends on the state of the world,
    /// not of the model.
    pub fn interrupt_when(mut self, asked: impl FnMut() -> bool + 'a) -> Self {
        self.interrupt = Some(Box::new(asked));
        self
    }

    /// Whether the run has been asked to stop.
    fn interrupted(&mut self) -> bool {
        self.interrupt.as_mut().is_some_and(|asked| asked())
    }

    /// The first event whose function is non-negative at `s`.
    fn fired(&mut self, s: &Snapshot<X, L, R>) -> Option<usize> {
        self.events.iter_mut().position(|(_, g)| g(s) >= 0.0)
    }

    /// Integrates `model` from `(t0, x0)` with inputs `r0` (the
    /// controller's first update replaces them), giving every reported
    /// sample to `observe`.
    pub fn integrate<D: System<X, L, R>>(
        &mut self,
        model: &D,
        integrator: &mut impl Method<X>,
        t0: f64,
        x0: X,
        r0: R,
        mut observe: impl FnMut(&Snapshot<X, L, R>),
    ) -> Result<Summary, SimError> {
        let counted = Counted {
            model,
            calls: std::cell::Cell::new(0),
            seconds: std::cell::Cell::new(0.0),
        };
        let eval = |t: f64, x: X, r: R| counted.sample(t, x, r);
        let mut summary = Summary {
            t: t0,
            stopped_by: None,
            steps: 0,
            rejected: 0,
            rhs_evaluations: 0,
            rhs_seconds: 0.0,
            control_updates: 0,
            worst_residuals: Residuals::default(),
        };
        let mut x = x0;
        self.constrain(model, t0, &mut x, &r0, &mut summary)?;
        let mut s = eval(t0, x.clone(), r0)?;
        let (mut control_k, mut sample_k) = (0u64, 0u64);
        let mut next_control = f64::INFINITY;
        if let Some((period, update)) = &mut self.controller {
            let r = update(&s).map_err(|why| controller_failed(&s, why))?;
            summary.control_updates += 1;
            s = eval(t0, x, r)?;
            control_k = 1;
            next_control = t0 + *period;
        }
        let mut next_sample = self.sample.map_or(f64::INFINITY, |dt| t0 + dt);
        observe(&s);
        let mut observed = true;
        if let Some(k) = self.fired(&s) {
            return Ok(self.finish(summary, &s, Some(k), counted.cost(), integrator));
        }
        while s.t < self.t_end {
            let t_max = self.t_end.min(next_control).min(next_sample);
            let r = s.r.clone();
            let mut f = |t: f64, y: &X| counted.derivative::<X, L, R>(t, y, &r);
            let (t, mut x) = integrator.step(&mut f, s.t, &s.x, &s.dx, t_max)?;
            if !x.as_ref().iter().all(|v| v.is_finite()) {
                return Err(SimError {
                    t: s.t,
                    state: s.x.as_ref().to_vec(),
                    cause: Cause::NonFinite,
                });
            }
            summary.steps += 1;
            self.constrain(model, t, &mut x, &r, &mut summary)?;
            let mut next = eval(t, x, r)?;
            if let Some(k) = self.fired(&next) {
                next = self.locate(k, &counted, integrator, &s, next, &mut summary)?;
                observe(&next);
                return Ok(self.finish(summary, &next, Some(k), counted.cost(), integrator));
            }
            s = next;
            observed = false;
            if let Some((period, update)) = &mut self.controller
                && s.t >= next_control
            {
                let r = update(&s).map_err(|why| controller_failed(&s, why))?;
                summary.control_updates += 1;
                s = eval(s.t, s.x, r)?;
                control_k += 1;
                next_control = t0 + control_k as f64 * *period;
                // New inputs can fire an event at once: the run stops at
                // the update, not a step later.
                if let Some(k) = self.fired(&s) {
                    observe(&s);
                    return Ok(self.finish(summary, &s, Some(k), counted.cost(), integrator));
                }
            }
            if self.sample.is_none() || s.t >= next_sample {
                observe(&s);
                observed = true;
                if let Some(dt) = self.sample {
                    sample_k += 1;
                    next_sample = t0 + (sample_k + 1) as f64 * dt;
                }
            }
            if self.interrupted() {
                if !observed {
                    observe(&s);
                }
                let mut summary = self.finish(summary, &s, None, counted.cost(), integrator);
                summary.stopped_by = Some(INTERRUPTED.to_owned());
                return Ok(summary);
            }
        }
        if !observed {
            observe(&s);
        }
        Ok(self.finish(summary, &s, None, counted.cost(), integrator))
    }

    /// Projects (if asked) and checks the residual limit (if set).
    fn constrain<D: System<X, L, R>>(
        &self,
        model: &D,
        t: f64,
        x: &mut X,
        r: &R,
        summary: &mut Summary,
    ) -> Result<(), SimError> {
        if self.projection.is_none() && self.max_residual.is_none() {
            return Ok(());
        }
        let residuals = match self.projection {
            Some(tol) => model.project(t, x, r, tol).map_err(|e| SimError {
                t,
                state: x.as_ref().to_vec(),
                cause: Cause::Projection(e),
            })?,
            None => model.residuals(t, x, r),
        };
        let worst = &mut summary.worst_residuals;
        worst.position = worst.position.max(residuals.position);
        worst.velocity = worst.velocity.max(residuals.velocity);
        match self.max_residual {
            Some(limit) if residuals.max() > limit => Err(SimError {
                t,
                state: x.as_ref().to_vec(),
                cause: Cause::ConstraintViolated { residuals, limit },
            }),
            _ => Ok(()),
        }
    }

    /// Where inside the step from `start` to `end` event `k` fires, by
    /// bisection on the step length, re-taking the step from `start`.
    fn locate<D: System<X, L, R>>(
        &mut self,
        k: usize,
        model: &Counted<'_, D>,
        integrator: &mut impl Method<X>,
        start: &Snapshot<X, L, R>,
        end: Snapshot<X, L, R>,
        summary: &mut Summary,
    ) -> Result<Snapshot<X, L, R>, SimError> {
        let (mut lo, mut hi, mut found) = (0.0, end.t - start.t, end);
        let resolution = EVENT_TIME_TOLERANCE * start.t.abs().max(1.0);
        let mut f = |t: f64, y: &X| model.derivative::<X, L, R>(t, y, &start.r);
        while hi - lo > resolution {
            let mid = 0.5 * (lo + hi);
            let mut x = integrator.step_exact(&mut f, start.t, &start.x, &start.dx, mid)?;
            self.constrain(model.model, start.t + mid, &mut x, &start.r, summary)?;
            let s = model.sample(start.t + mid, x, start.r.clone())?;
            if (self.events[k].1)(&s) >= 0.0 {
                hi = mid;
                found = s;
            } else {
                lo = mid;
            }
        }
        Ok(found)
    }

    fn finish(
        &self,
        mut summary: Summary,
        s: &Snapshot<X, L, R>,
        event: Option<usize>,
        (evaluations, seconds): (usize, f64),
        integrator: &impl Method<X>,
    ) -> Summary {
        summary.t = s.t;
        summary.stopped_by = event.map(|k| self.events[k].0.clone());
        summary.rhs_evaluations = evaluations;
        summary.rhs_seconds = seconds;
        summary.rejected = integrator.rejected();
        summary
    }
}

impl<const NX: usize, const NC: usize, const NR: usize> Simulation<'_, NX, NC, NR> {
    /// [`integrate`](Driver::integrate) for a generated model: its
    /// arrays and an [`Integrator`] on them.
    pub fn run<D: Dynamics<NX, NC, NR>>(
        &mut self,
        model: &D,
        integrator: &mut impl Integrator<NX>,
        t0: f64,
        x0: [f64; NX],
        r0: [f64; NR],
        observe: impl FnMut(&Sample<NX, NC, NR>),
    ) -> Result<Summary, SimError> {
        self.integrate(model, integrator, t0, x0, r0, observe)
    }
}

fn controller_failed<X: State, L, R>(s: &Snapshot<X, L, R>, why: String) -> SimError {
    SimError {
        t: s.t,
        state: s.x.as_ref().to_vec(),
        cause: Cause::Controller(why),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{Dopri5, Rk4, Tolerance};

    /// A unit mass pushed by the input: x'' = F.
    struct Cart;

    impl Dynamics<2, 0, 1> for Cart {
        fn rhs(&self, _: f64, x: &[f64; 2], r: &[f64; 1]) -> Result<([f64; 2], [f64; 0]), SolveError> {
            Ok(([x[1], r[0]], []))
        }
        fn residuals(&self, _: f64, _: &[f64; 2], _: &[f64; 1]) -> Residuals {
            Residuals::default()
        }
        fn project(&self, _: f64, _: &mut [f64; 2], _: &[f64; 1], _: f64) -> Result<Residuals, ProjectError> {
            Ok(Residuals::default())
        }
    }

    fn tight() -> Dopri5 {
        Dopri5::new(Tolerance::uniform(1e-12, 1e-12, 1e-12))
    }

    #[test]
    fn the_controller_holds_its_output_between_updates() {
        // PD control every h: with the force held, each period is exactly
        // the discrete double integrator x += h v + h²/2 F, v += h F.
        let (h, kp, kd) = (0.05, 40.0, 6.0);
        let law = |x: &[f64; 2]| -kp * x[0] - kd * x[1];
        let mut samples = Vec::new();
        let summary = Simulation::until(2.0)
            .control(h, |s| Ok([law(&s.x)]))
            .sample_every(h)
            .run(&Cart, &mut tight(), 0.0, [1.0, 0.0], [0.0], |s| samples.push(*s))
            .expect("runs");
        let mut x = [1.0, 0.0];
        for (k, s) in samples.iter().enumerate() {
            assert!((s.t - k as f64 * h).abs() < 1e-12, "sample {k} at {}", s.t);
            assert!(
                (s.x[0] - x[0]).abs() < 1e-10 && (s.x[1] - x[1]).abs() < 1e-10,
                "{k}: {:?} vs {x:?}",
                s.x
            );
            let f = law(&x);
            x = [x[0] + h * x[1] + h * h / 2.0 * f, x[1] + h * f];
        }
        assert_eq!(samples.len(), 41);
        assert_eq!(summary.control_updates, 41);
        assert!(summary.rhs_seconds > 0.0 && summary.rhs_evaluations > 0);
        assert_eq!(summary.stopped_by, None);
    }

    #[test]
    fn an_event_stops_the_run_where_it_happens() {
        // Pushed by F = 2 from rest, x = t²: x reaches 0.5 at t = √0.5.
        let mut last = None;
        let summary = Simulation::until(5.0)
            .stop_when("half", |s| s.x[0] - 0.5)
            .run(&Cart, &mut Rk4 { h: 0.1 }, 0.0, [0.0, 0.0], [2.0], |s| last = Some(*s))
            .expect("runs");
        assert_eq!(summary.stopped_by.as_deref(), Some("half"));
        assert!((summary.t - 0.5f64.sqrt()).abs() < 1e-11, "stopped at {}", summary.t);
        assert_eq!(last.map(|s| s.t), Some(summary.t), "the stopping state is reported");
    }

    #[test]
    fn an_event_the_controller_fires_stops_the_run_at_the_update() {
        // The event watches the input itself: the update at t = 0.3 sets it
        // to 1, and the run stops there with that input, not a step later.
        let mut last = None;
        let summary = Simulation::until(1.0)
            .control(0.1, |s| Ok([if s.t > 0.25 { 1.0 } else { 0.0 }]))
            .stop_when("pushed", |s| s.r[0] - 0.5)
            .run(&Cart, &mut tight(), 0.0, [0.0, 0.0], [0.0], |s| last = Some(*s))
            .expect("runs");
        assert_eq!(summary.stopped_by.as_deref(), Some("pushed"));
        // At the update instant itself; found inside the next step it
        // would be up to the bisection's 1e-12 s after it.
        assert_eq!(summary.t, 3.0 * 0.1, "stopped at {}", summary.t);
        let last = last.expect("samples");
        assert_eq!((last.t, last.r), (summary.t, [1.0]), "the stopping state is reported");
        assert_eq!(summary.control_updates, 4);
    }

    #[test]
    fn a_failing_controller_says_when_and_keeps_the_samples() {
        let mut seen = 0;
        let err = Simulation::until(1.0)
            .control(0.1, |s| if s.t > 0.35 { Err("saturated".into()) } else { Ok([1.0]) })
            .run(&Cart, &mut tight(), 0.0, [0.0, 0.0], [0.0], |_| seen += 1)
            .expect_err("fails");
        assert!((err.t - 0.4).abs() < 1e-12, "{err}");
        assert_eq!(err.cause, Cause::Controller("saturated".into()));
        assert!(err.to_string().contains("at t = 0.4"), "{err}");
        assert!(seen >= 4, "the samples before the failure were reported");
    }

    /// x' = 1e308 whatever the state: one long step overflows it.
    struct Flood;

    impl Dynamics<1, 0, 0> for Flood {
        fn rhs(&self, _: f64, _: &[f64; 1], _: &[f64; 0]) -> Result<([f64; 1], [f64; 0]), SolveError> {
            Ok(([1e308], []))
        }
        fn residuals(&self, _: f64, _: &[f64; 1], _: &[f64; 0]) -> Residuals {
            Residuals::default()
        }
        fn project(&self, _: f64, _: &mut [f64; 1], _: &[f64; 0], _: f64) -> Result<Residuals, ProjectError> {
            Ok(Residuals::default())
        }
    }

    #[test]
    fn a_state_that_overflows_fails_the_run_at_the_last_finite_one() {
        let mut seen = Vec::new();
        let err = Simulation::until(10.0)
            .run(&Flood, &mut Rk4 { h: 1.0 }, 0.0, [0.0], [], |s| seen.push(s.x[0]))
            .expect_err("overflows");
        assert_eq!(err.cause, Cause::NonFinite);
        assert!(err.state[0].is_finite(), "{err}");
        assert!(seen.iter().all(|x| x.is_finite()), "{seen:?}");
    }

    #[test]
    fn an_interrupted_run_stops_after_the_step_and_reports_where() {
        use std::sync::atomic::{AtomicBool, Ordering};
        // The controller stands in for a signal handler: it raises the
        // flag at its update at 0.3 s, between samples a second apart.
        let flag = AtomicBool::new(false);
        let mut last = None;
        let summary = Simulation::until(10.0)
            .sample_every(1.0)
            .control(0.1, |s| {
                if s.t > 0.25 {
                    flag.store(true, Ordering::Relaxed);
                }
                Ok([1.0])
            })
            .interrupt_when(|| flag.load(Ordering::Relaxed))
            .run(&Cart, &mut tight(), 0.0, [0.0, 0.0], [0.0], |s| last = Some(*s))
            .expect("runs");
        assert_eq!(summary.stopped_by.as_deref(), Some(INTERRUPTED));
        assert!((summary.t - 0.3).abs() < 1e-12, "stopped at {}", summary.t);
        assert_eq!(last.map(|s| s.t), Some(summary.t), "the state reached is reported");
    }

    /// [`Cart`] on vectors, as a model read from a file runs.
    struct VecCart;

    impl System<Vec<f64>, Vec<f64>, Vec<f64>> for VecCart {
        fn rhs(&self, _: f64, x: &Vec<f64>, r: &Vec<f64>) -> Result<(Vec<f64>, Vec<f64>), SolveError> {
            Ok((vec![x[1], r[0]], Vec::new()))
        }
        fn residuals(&self, _: f64, _: &Vec<f64>, _: &Vec<f64>) -> Residuals {
            Residuals::default()
        }
        fn project(&self, _: f64, _: &mut Vec<f64>, _: &Vec<f64>, _: f64) -> Result<Residuals, ProjectError> {
            Ok(Residuals::default())
        }
    }

    #[test]
    fn vectors_and_arrays_take_the_same_steps() {
        // The same adaptive run, events and control on both storages: the
        // driver and the method are one code, so the samples are identical.
        let law = |x: &[f64]| -40.0 * x[0] - 6.0 * x[1];
        let mut arrays = Vec::new();
        let a = Simulation::until(3.0)
            .control(0.05, |s| Ok([law(&s.x)]))
            .stop_when("back", |s| -(s.x[0] + 0.1))
            .run(
                &Cart,
                &mut Dopri5::new(Tolerance::uniform(1e-9, 1e-9, 1e-12)),
                0.0,
                [1.0, 0.0],
                [0.0],
                |s| arrays.push((s.t, s.x.to_vec())),
            )
            .expect("runs");
        let mut vectors = Vec::new();
        let v = DynSimulation::until(3.0)
            .control(0.05, |s| Ok(vec![law(&s.x)]))
            .stop_when("back", |s| -(s.x[0] + 0.1))
            .integrate(
                &VecCart,
                &mut Dopri5::new(Tolerance::uniform(1e-9, 1e-9, 1e-12)),
                0.0,
                vec![1.0, 0.0],
                vec![0.0],
                |s| vectors.push((s.t, s.x.clone())),
            )
            .expect("runs");
        let cost = |s: &Summary| (s.t, s.steps, s.rejected, s.rhs_evaluations, s.control_updates);
        assert_eq!(cost(&a), cost(&v));
        assert_eq!(arrays, vectors);
        assert!(a.t > 0.2 && a.t < 1.0, "stopped at {}", a.t);
        assert_eq!(v.stopped_by.as_deref(), Some("back"));
        assert!(arrays.len() > 10, "{} samples", arrays.len());
    }
}
