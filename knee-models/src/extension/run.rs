//! One extension run: from the resting start to full extension under the
//! flexion controller, every sample handed to the caller as it comes.

use kane_runtime::integrate::Integrator;
use kane_runtime::{Dynamics, INTERRUPTED, Sample, SimError, Simulation, SolveError, Summary};

use super::budget;
use super::contact::{Contacts, none_tensile};
use super::flexion_control::{FlexionController, Motion};
use super::leg::{Leg, ND, drive_array};
use super::pose::{
    Placement, PoseError, assemble, constrain_speeds, equilibrium, equilibrium_relaxed, relax_patella, settle_patella,
    starting_guess,
};
use super::setup::{Knee, SetupError};
use super::stepper::Stepper;
use crate::interrupt;
use crate::model::extension::coordinate::flexion as FLEXION;
use crate::model::{CONTACT_OUTPUTS, NC, NO_LOADS, NQ, NU, NX, split};
use crate::params::simulation::Activity;

/// A sample of the run.
pub type LegSample = Sample<NX, NC, ND>;

/// How far a contact force may turn tensile before the run fails, N: the
/// constraint holds the surfaces together whatever the sign, so a small
/// tension is numerical noise, a large one a contact that would open.
pub const TENSILE_TOLERANCE_BW: f64 = 0.01;

/// The contacts at a sample.
pub fn contacts(knee: &Knee, s: &LegSample) -> Contacts {
    let (q, u) = split(&s.x);
    let ud: [f64; NU] = std::array::from_fn(|i| s.dx[NQ + i]);
    let out = knee.equations.outputs(&knee.host, s.t, &q, &u, &ud, &NO_LOADS);
    Contacts::new(&knee.host, &out[..CONTACT_OUTPUTS], &s.lambda)
}

/// Why a run did not start or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// No consistent starting state.
    #[error("no rest state: {0}")]
    Start(#[from] PoseError),
    /// The files do not make a knee this run can drive.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// The simulation failed.
    #[error("at t = {t:.4} s, {flexion_deg:.2}° flexion: {cause}")]
    Failed {
        /// When.
        t: f64,
        /// The flexion reached, degrees.
        flexion_deg: f64,
        /// Why.
        cause: String,
        /// What the run cost up to then, when the integrator got as far as
        /// reporting it (a stopping event or the time limit; not a failed step).
        stats: Option<Box<Summary>>,
        /// The last good state.
        state: Vec<f64>,
    },
    /// A stop was asked for (Ctrl-C) during the run.
    #[error("interrupted at t = {t:.4} s, {flexion_deg:.2}° flexion")]
    Interrupted {
        /// When.
        t: f64,
        /// The flexion reached, degrees.
        flexion_deg: f64,
        /// What the run cost up to then.
        stats: Box<Summary>,
    },
}

impl RunError {
    /// Whether the run or its start search was stopped by a request
    /// (Ctrl-C) rather than failing.
    pub fn interrupted(&self) -> bool {
        matches!(
            self,
            RunError::Interrupted { .. }
                | RunError::Start(PoseError::GaveUp(budget::GaveUp {
                    limit: budget::Limit::Interrupted,
                    ..
                }))
        )
    }
}

/// The start of a run: the state, the drive and how it was found.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// The state at t = 0.
    pub x: [f64; NX],
    /// The drive at t = 0.
    pub drive: [f64; ND],
    /// The acceleration left by the equilibrium solve.
    pub residual: f64,
}

impl Start {
    /// The start as a sample: its accelerations and multipliers under its drive.
    pub fn sample(&self, knee: &Knee) -> Result<LegSample, SolveError> {
        let (dx, lambda) = Leg::new(knee).rhs(0.0, &self.x, &self.drive)?;
        Ok(Sample {
            t: 0.0,
            x: self.x,
            dx,
            lambda,
            r: self.drive,
        })
    }
}

/// The resting start at the activity's first flexion, in static
/// equilibrium, then set moving at the desired rate.
pub fn start(knee: &Knee) -> Result<Start, RunError> {
    rest_at(knee, knee.simulation.activity.start_flexion_deg.to_radians(), None)
}

/// The leg at rest at `flexion` (rad) in static equilibrium, found by
/// relaxing from `from` (another rest state, so that a sweep follows one
/// branch of equilibria) or, without one, from the first guess.
pub fn rest_at(knee: &Knee, flexion: f64, from: Option<&Start>) -> Result<Start, RunError> {
    budget::within(&knee.simulation.start, || search_rest(knee, flexion, from))
}

fn search_rest(knee: &Knee, flexion: f64, from: Option<&Start>) -> Result<Start, RunError> {
    match from {
        Some(s) => {
            // Walked there in small steps, each assembled from the last, as
            // the contacts' Newton solve converges only from nearby; relaxed
            // only where Newton's method fails from there.
            let mut x = s.x;
            let steps = ((flexion - x[FLEXION]).abs() / CONTINUATION_STEP).ceil().max(1.0);
            let from = x[FLEXION];
            for k in 1..=steps as usize {
                x[FLEXION] = from + (flexion - from) * k as f64 / steps;
                assemble(knee, 0.0, &mut x)?;
            }
            settle_from(knee, flexion, x, s.drive, true)
        }
        None => {
            // The design's in vivo pose where it is at this flexion, then
            // each placement of the first guess in turn, by Newton's method;
            // only if none converges are they tried again in the same order,
            // relaxed by pseudo-transient continuation where Newton's method
            // fails (the bend's standing start of the representative
            // designs, whose patella Newton's method throws off the groove).
            // The first error is reported, the one from the most faithful
            // guess.
            let guesses = || {
                let in_vivo = knee.start_pose.filter(|x| (x[FLEXION] - flexion).abs() < 1e-12).map(Ok);
                in_vivo
                    .into_iter()
                    .chain(Placement::ALL.into_iter().map(|p| starting_guess(knee, flexion, p)))
            };
            let mut first_error = None;
            for relaxed in [false, true] {
                for guess in guesses() {
                    let attempt = guess.map_err(RunError::from).and_then(|mut x| {
                        let drive =
                            drive_array(knee.controller.flexion.initial_qt, &knee.controller.quadriceps.factors);
                        if relaxed {
                            relax_patella(knee, &mut x, &drive, EQUILIBRIUM_TOL)?;
                        } else {
                            settle_patella(knee, &mut x, &drive, EQUILIBRIUM_TOL)?;
                        }
                        settle_from(knee, flexion, x, drive, relaxed)
                    });
                    match attempt {
                        Ok(s) => return Ok(s),
                        // The allowance is the search's, not the guess's.
                        Err(e @ RunError::Start(PoseError::GaveUp(_))) => return Err(e),
                        Err(e) => {
                            first_error.get_or_insert(e);
                        }
                    }
                }
            }
            // A search that gave up inside a fallback is reported as such.
            budget::check().map_err(PoseError::GaveUp)?;
            Err(first_error.expect("at least one placement is tried"))
        }
    }
}

/// The rest state at `flexion` relaxed to from `(x, drive)`; `relaxed`, by
/// pseudo-transient continuation where Newton's method fails.
fn settle_from(knee: &Knee, flexion: f64, x: [f64; NX], drive: [f64; ND], relaxed: bool) -> Result<Start, RunError> {
    let (mut x, drive) = match knee.activity() {
        Activity::Extension => relax(knee, flexion, x, drive)?,
        // The relaxation's damping acts on the tibia and the patella
        // relative to the femur, which in the bend carries the trunk: at
        // 20° it swung the femur's rotation by 5° in 30 ms until a contact
        // left its surface. Newton's method converges from the standing
        // guess at 5-30° instead.
        Activity::DeepKneeBend => (x, drive),
    };
    // The controller holds the flexion only to within its error; the
    // equilibrium is wanted at the flexion asked for.
    x[FLEXION] = flexion;
    assemble(knee, 0.0, &mut x)?;
    let e = if relaxed {
        equilibrium_relaxed(knee, &x, &drive, EQUILIBRIUM_TOL)?
    } else {
        equilibrium(knee, &x, &drive, EQUILIBRIUM_TOL)?
    };
    Ok(Start {
        x: e.x,
        drive: e.drive,
        residual: e.residual,
    })
}

/// The largest flexion step, rad, between assemblies when a rest state
/// is carried to another flexion.
const CONTINUATION_STEP: f64 = 0.25 * std::f64::consts::PI / 180.0;

/// The accelerations a start is settled to, rad/s² and m/s².
pub const EQUILIBRIUM_TOL: f64 = 1e-6;

/// How long the start relaxes, s, and the time constant of the damping
/// that relaxes it: ten time constants bring the slowest body to rest.
/// (It was 1 s while the relaxation's acceleration feedback swung the knee;
/// over the eight designs at 90°, 60° and 30°, 0.2 s finds every rest
/// state 1 s found, the same to the printed digit, and the normal knee's at
/// 30°, which 1 s missed.)
const RELAX_TIME: f64 = 0.2;
const RELAX_TAU: f64 = 0.02;

/// The shortest control period of the relaxation, s. Only its end is
/// kept, so it need not follow the run's period: at 2 ms (the run's 1 ms
/// before) the start costs a quarter less, and over the eight designs at
/// 90°, 60° and 30° it finds every rest state the 1 ms relaxation found
/// and no other, with the same Q_T to 1e-6 N (2026-12-17; 4 ms does too,
/// at more right-hand sides).
const RELAX_PERIOD: f64 = 2e-3;

/// Lets the leg come to rest at `flexion` under the flexion
/// controller and artificial damping (dynamic relaxation), which finds the
/// stable rest state from guesses too far for Newton's method: the tibia's
/// rotation and AP position are held only by ligaments that may be slack.
fn relax(knee: &Knee, flexion: f64, x: [f64; NX], drive: [f64; ND]) -> Result<([f64; NX], [f64; ND]), RunError> {
    let leg = Leg::settling(knee, RELAX_TAU);
    let hold = Motion {
        start: flexion,
        rate: 0.0,
        hold: 0.0,
    };
    // Without the acceleration feedback: it answers the first guess's
    // transient (the normal knee's flexion accelerates at about 500 rad/s²
    // there), which raised Q_T to 670 N within 20 ms and swung the knee from
    // 90° to 46° before the relaxation brought it back; the Medial Pivot at
    // 50° came to no rest at all. Holding the flexion while the rest settles
    // needs only the PID terms (with them the knee stays within 3°).
    let mut holding = knee.controller.clone();
    holding.flexion.kfa = 0.0;
    if let Some(r) = knee.controller.relaxation {
        (holding.flexion.kp, holding.flexion.ki, holding.flexion.kd) = (r.kp, r.ki, r.kd);
    }
    let mut controller = FlexionController::new(&holding, hold, drive, knee.body_weight());
    let i = &knee.simulation.integrator;
    let mut last = (x, drive);
    let summary = Simulation::until(RELAX_TIME)
        .project(i.project_tol)
        .control(knee.controller.flexion.period.max(RELAX_PERIOD), |s| {
            controller.update(s.t, &s.x, &s.dx)
        })
        .interrupt_when(budget::spent)
        .run(&leg, &mut Stepper::adaptive(i), 0.0, x, drive, |s| last = (s.x, s.r))
        .map_err(|e| failed("relaxing to rest", &e))?;
    if summary.stopped_by.as_deref() == Some(INTERRUPTED) {
        budget::check().map_err(PoseError::GaveUp)?;
    }
    Ok(last)
}

/// A simulation error as a run error.
fn failed(during: &str, e: &SimError) -> RunError {
    RunError::Failed {
        t: e.t,
        flexion_deg: e.state.get(FLEXION).copied().unwrap_or(f64::NAN).to_degrees(),
        cause: format!("{during}: {}", e.cause),
        stats: None,
        state: e.state.clone(),
    }
}

/// The desired motion of the activity.
pub fn motion(knee: &Knee) -> Motion {
    let a = &knee.simulation.activity;
    let direction = (a.end_flexion_deg - a.start_flexion_deg).signum();
    Motion {
        start: a.start_flexion_deg.to_radians(),
        rate: direction * a.flexion_rate_deg_s.to_radians(),
        hold: 0.0,
    }
}

/// Runs the extension from `start`, handing every sample to `observe`,
/// until the flexion reaches the activity's end.
pub fn run(knee: &Knee, start: &Start, observe: impl FnMut(&LegSample)) -> Result<Summary, RunError> {
    drive(knee, start, &mut Stepper::of(&knee.simulation.integrator), observe)
}

fn drive(
    knee: &Knee,
    start: &Start,
    integrator: &mut impl Integrator<NX>,
    mut observe: impl FnMut(&LegSample),
) -> Result<Summary, RunError> {
    let leg = Leg::new(knee);
    let settings = &knee.simulation;
    let motion = motion(knee);
    let mut x0 = start.x;
    x0[NQ] = motion.rate;
    constrain_speeds(knee, 0.0, &mut x0)?;
    let mut controller = FlexionController::new(&knee.controller, motion, start.drive, knee.body_weight());
    let end = settings.activity.end_flexion_deg.to_radians();
    let direction = motion.rate.signum();
    let tensile = TENSILE_TOLERANCE_BW * knee.body_weight();
    let mut sim = Simulation::until(settings.integrator.max_time)
        .sample_every(settings.integrator.sample_every)
        .project(settings.integrator.project_tol)
        .max_residual(settings.integrator.max_residual)
        .control(knee.controller.flexion.period, |s| controller.update(s.t, &s.x, &s.dx))
        .stop_when(END, move |s| direction * (s.x[FLEXION] - end))
        .stop_when(TENSILE, |s| {
            // The driver reads an event's sign alone, and that is negative
            // while no force is tensile: the contact points, which cost
            // about two right-hand sides, are then not needed.
            if none_tensile(&s.lambda) {
                return -tensile;
            }
            let c = contacts(knee, s);
            let least = c.tf.iter().chain(&c.pf).fold(f64::INFINITY, |m, f| m.min(*f));
            -(least + tensile)
        })
        .interrupt_when(interrupt::requested);
    let mut last = (f64::NAN, [f64::NAN; NX]);
    let summary = sim
        .run(&leg, integrator, 0.0, x0, start.drive, |s| {
            last = (s.x[FLEXION].to_degrees(), s.x);
            observe(s);
        })
        .map_err(|e| {
            let mut failure = failed(if direction < 0.0 { "extending" } else { "flexing" }, &e);
            if let RunError::Failed { cause, .. } = &mut failure {
                cause.push_str(&fold_note(knee, e.t, &e.state));
            }
            failure
        })?;
    let (flexion_deg, state) = last;
    let cause = match summary.stopped_by.as_deref() {
        Some(END) => return Ok(summary),
        Some(INTERRUPTED) => {
            return Err(RunError::Interrupted {
                t: summary.t,
                flexion_deg,
                stats: Box::new(summary),
            });
        }
        Some(TENSILE) => format!(
            "a contact force turned tensile beyond {TENSILE_TOLERANCE_BW} BW{}",
            fold_note(knee, summary.t, &state)
        ),
        _ => format!(
            "the flexion did not reach {:.1}° by the time limit of {} s",
            settings.activity.end_flexion_deg, settings.integrator.max_time
        ),
    };
    Err(RunError::Failed {
        t: summary.t,
        flexion_deg,
        cause,
        stats: Some(Box::new(summary)),
        state: state.to_vec(),
    })
}

/// Below this [`crate::geometry::Foot::offset_area_ratio`] a condyle's
/// sphere is said to conform to its plateau: `det K` is the product of
/// `1 - r κ` over the two principal directions, so 0.05 is the plateau's
/// curvature within 5 % of the sphere's in one of them (the other flat),
/// where the foot's Hessian term `K⁻¹` has grown twentyfold.
const CONFORMING: f64 = 0.05;

/// Why a run that failed at `(t, x)` may have: a condyle's sphere sitting
/// where the plateau is about as concave as it, so that the contact's
/// forces there are ill-conditioned; empty otherwise.
fn fold_note(knee: &Knee, t: f64, x: &[f64]) -> String {
    let Ok(x) = <[f64; NX]>::try_from(x) else {
        return String::new();
    };
    let (q, _) = split(&x);
    // Evaluating the constraints there leaves each sphere's foot at that state.
    knee.equations.position_constraints(&knee.host, t, &q);
    ["medial", "lateral"]
        .iter()
        .enumerate()
        .filter_map(|(k, side)| {
            let ratio = knee.host.tibia_offset_area_ratio(k)?;
            (ratio < CONFORMING).then(|| {
                format!(
                    "; the {side} condyle's sphere conforms to its plateau there (offset area ratio {ratio:.3}, 1 over a plane): \
                     the plateau is about as concave as the sphere, where one contact point is ill-defined"
                )
            })
        })
        .collect()
}

/// The event ending a run normally.
const END: &str = "the end flexion";
/// The event failing a run on a contact opening.
const TENSILE: &str = "a tensile contact";
