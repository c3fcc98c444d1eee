//! The integrator a simulation file names, as one type the run, the
//! relaxation to rest and the drift comparison can each be handed.

use kane_runtime::integrate::Method as Stepping;
use kane_runtime::integrate::{Dopri5, Radau5, Rk4, StepError, Tolerance};

use crate::model::extension::{COORDINATES, NQ, NX, SECOND_ORDER, SPEEDS};
use crate::params::simulation::{IntegratorSettings, Method};
use crate::params::{Invalid, KeyPath};

/// Radau IIA keeps its finite-difference Jacobian (24 right-hand sides)
/// while its Newton iteration contracts by this or better (RADAU5's advice
/// for costly Jacobians). On the normal knee's run it is renewed 47 times,
/// and the run takes 15,044 right-hand sides; keeping it to a contraction
/// of 0.03 takes 16,914, and to 0.2, 0.3 or 0.5 from 16,328 to 17,829, the
/// extra Newton iterations costing more than the Jacobians saved.
const KEEP_JACOBIAN: f64 = 0.1;

// Both extension models take their coordinates and speeds from
// `extension_leg.kane`, so Radau's second-order solve fits either.
const _: () = assert!(crate::model::extension_normal_angle::SECOND_ORDER == SECOND_ORDER);

/// One of the runtime's integrators.
#[derive(Clone, Debug)]
pub enum Stepper {
    /// Fixed-step RK4.
    Rk4(Rk4),
    /// Adaptive Dormand-Prince 5(4).
    Dopri5(Dopri5),
    /// Adaptive, implicit Radau IIA of order 5.
    Radau5(Box<Radau5<NX>>),
}

impl Stepper {
    /// The integrator the settings name.
    pub fn of(i: &IntegratorSettings) -> Stepper {
        Stepper::with(i.method, i)
    }

    /// Integrator `method` with the settings' step or tolerances.
    pub fn with(method: Method, i: &IntegratorSettings) -> Stepper {
        match method {
            Method::Rk4 => Stepper::Rk4(Rk4 { h: i.step }),
            Method::Dopri5 => Stepper::Dopri5(dopri5(i)),
            Method::Radau5 => Stepper::Radau5(Box::new(
                Radau5::new(tolerance(i), KEEP_JACOBIAN).second_order(SECOND_ORDER),
            )),
        }
    }

    /// An adaptive integrator for the settings: the one they name, or
    /// Dormand-Prince in place of the fixed-step RK4 (a relaxation to rest
    /// runs for a second, ten thousand of the seed's steps).
    pub fn adaptive(i: &IntegratorSettings) -> Stepper {
        Stepper::with(adaptive_method(i), i)
    }
}

/// The method [`Stepper::adaptive`] takes for the settings.
pub fn adaptive_method(i: &IntegratorSettings) -> Method {
    match i.method {
        Method::Rk4 => Method::Dopri5,
        m => m,
    }
}

/// The settings' tolerances, the speeds' (the state's second half) their own
/// when the settings give them one, and each state named in `atol_of` its
/// own.
fn tolerance(i: &IntegratorSettings) -> Tolerance {
    Tolerance::uniform(i.rtol, i.atol, i.min_step)
        .with_speeds(NQ, i.speed_atol.unwrap_or(i.atol))
        .with_own(
            i.atol_of
                .iter()
                .filter_map(|(name, atol)| Some((state_index(name)?, *atol))),
        )
}

/// The position in the knee's state of its coordinate or speed `name`
/// (every knee model has the same: `crate::model::Equations`).
fn state_index(name: &str) -> Option<usize> {
    let at = |names: &[&str]| names.iter().position(|n| *n == name);
    at(&COORDINATES).or_else(|| at(&SPEEDS).map(|i| NQ + i))
}

/// The first name in the settings' `atol_of` that is not a coordinate or
/// speed of the knee, as a broken rule of the simulation file.
pub fn check_tolerances(i: &IntegratorSettings) -> Result<(), Invalid> {
    match i.atol_of.keys().find(|name| state_index(name).is_none()) {
        Some(name) => Err(Invalid::new(
            KeyPath::root().key("integrator").key("atol_of").key(name),
            format!(
                "is not a coordinate or speed of the knee; they are {}",
                COORDINATES
                    .iter()
                    .chain(&SPEEDS)
                    .copied()
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
        None => Ok(()),
    }
}

/// Dormand-Prince with the settings' tolerances.
fn dopri5(i: &IntegratorSettings) -> Dopri5 {
    Dopri5::new(tolerance(i))
}

impl Stepping<[f64; NX]> for Stepper {
    fn step<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64; NX]) -> Result<[f64; NX], E>,
        t: f64,
        x: &[f64; NX],
        dx: &[f64; NX],
        t_max: f64,
    ) -> Result<(f64, [f64; NX]), StepError<E>> {
        match self {
            Stepper::Rk4(m) => m.step(f, t, x, dx, t_max),
            Stepper::Dopri5(m) => m.step(f, t, x, dx, t_max),
            Stepper::Radau5(m) => m.step(f, t, x, dx, t_max),
        }
    }

    fn step_exact<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64; NX]) -> Result<[f64; NX], E>,
        t: f64,
        x: &[f64; NX],
        dx: &[f64; NX],
        h: f64,
    ) -> Result<[f64; NX], StepError<E>> {
        match self {
            Stepper::Rk4(m) => m.step_exact(f, t, x, dx, h),
            Stepper::Dopri5(m) => m.step_exact(f, t, x, dx, h),
            Stepper::Radau5(m) => m.step_exact(f, t, x, dx, h),
        }
    }

    fn rejected(&self) -> usize {
        match self {
            Stepper::Rk4(m) => Stepping::<[f64; NX]>::rejected(m),
            Stepper::Dopri5(m) => Stepping::<[f64; NX]>::rejected(m),
            Stepper::Radau5(m) => m.rejected(),
        }
    }
}
