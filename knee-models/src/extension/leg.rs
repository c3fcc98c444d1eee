//! The leg as the runtime integrates it: the generated equations with the
//! tissue forces evaluated at every right-hand side from the state and the
//! controller's held drive.
//!
//! The runtime holds a model's inputs between controller updates. What the
//! controller holds here is the muscle drive (Q_T and the four quadriceps
//! factors); the ligament forces depend on the state and are recomputed at
//! every stage, so they are not inputs of the leg but of the equations.

use std::cell::Cell;
use std::collections::BTreeMap;

use kane_runtime::{Dynamics, ProjectError, Residuals, SolveError};

use super::setup::Knee;
use crate::model::{NC, NX, Resultants, Wrenches};
use crate::params::{Body, Muscle};
use crate::tissue::{BodyStates, Drive, QuadDrive, TissueLoads};

/// The held drive: Q_T (N), then the factors of VL, VI, RF and VM.
pub const ND: usize = 5;

/// The patellar ligament's preload groups: its force is theirs.
pub(crate) const PATELLAR_LIGAMENT: [&str; 2] = ["PT_medial", "PT_lateral"];

/// The drive array from a Q_T and the factors of `Muscle::ALL`.
pub fn drive_array(qt: f64, factors: &BTreeMap<Muscle, f64>) -> [f64; ND] {
    let f = QuadDrive::new(qt, factors).factors;
    [qt, f[0], f[1], f[2], f[3]]
}

/// The tissues' drive of a held drive array.
pub fn drive_of(d: &[f64; ND]) -> Drive {
    Drive {
        quadriceps: QuadDrive {
            qt: d[0],
            factors: [d[1], d[2], d[3], d[4]],
        },
    }
}

/// The knee's leg: `Dynamics` over the knee model's state, driven by the
/// muscle drive.
///
/// The inputs are linear in the drive: the ligaments, the hamstrings and
/// the quadriceps' passive fibres do not depend on it, and each quadriceps
/// muscle's drive pulls with Q_T times its factor.
/// So the leg keeps the last state's tissue resultants split that way, and
/// the right-hand side after a control update, at the same state under the
/// new drive, needs no tissue evaluation (nor, with the contacts' own
/// caches, any contact geometry). Its fields are private because they
/// key that memory: a leg is made for one knee and one damping.
#[derive(Debug, Clone)]
pub struct Leg<'a> {
    knee: &'a Knee,
    /// Artificial damping of the moving bodies, for settling into a rest
    /// state only: each body's velocity and angular velocity decay with
    /// this time constant (s) under forces `-m v / τ` and torques `-I ω / τ`.
    settling: Option<f64>,
    last: Cell<Option<([f64; NX], TissueParts)>>,
}

/// The tissue resultants at one state, split by what the drive scales.
#[derive(Debug, Clone, Copy)]
struct TissueParts {
    /// Of the ligaments, hamstrings and passive fibres, less any settling damping.
    passive: Wrenches,
    /// Of each quadriceps muscle (in the order of `Muscle::ALL`) per newton
    /// of Q_T times its factor.
    muscles: [Wrenches; 4],
}

impl<'a> Leg<'a> {
    /// The leg of `knee`, with no artificial damping.
    pub fn new(knee: &'a Knee) -> Self {
        Leg {
            knee,
            settling: None,
            last: Cell::new(None),
        }
    }

    /// The knee.
    pub fn knee(&self) -> &'a Knee {
        self.knee
    }

    /// The leg of `knee` damped with time constant `tau` (s), for settling.
    pub fn settling(knee: &'a Knee, tau: f64) -> Self {
        Leg {
            settling: Some(tau),
            ..Leg::new(knee)
        }
    }
}

impl Leg<'_> {
    /// The body states and every element's report and loads at `x` under
    /// `drive` (what a record reports; the right-hand side needs only
    /// [`Leg::wrenches`]).
    pub fn tissue_loads(&self, x: &[f64; NX], drive: &[f64; ND]) -> (BodyStates, TissueLoads) {
        let states = self.knee.body_states(x);
        let loads = self.knee.tissues.evaluate(&states, &drive_of(drive));
        (states, loads)
    }
}

impl Leg<'_> {
    /// The tissue resultants at `x` under `drive`, less the settling
    /// damping when there is one: what the equations take as inputs.
    pub fn wrenches(&self, x: &[f64; NX], drive: &[f64; ND]) -> Wrenches {
        let parts = match self.last.get() {
            Some((at, parts)) if at == *x => parts,
            _ => {
                let parts = self.tissue_parts(x);
                self.last.set(Some((*x, parts)));
                parts
            }
        };
        let mut w = parts.passive;
        for (k, unit) in parts.muscles.iter().enumerate() {
            let pull = drive[0] * drive[1 + k];
            for (w, u) in w.iter_mut().flatten().zip(unit.iter().flatten()) {
                *w += pull * u;
            }
        }
        w
    }

    /// The inputs at `x`, split by what the drive scales.
    fn tissue_parts(&self, x: &[f64; NX]) -> TissueParts {
        let tissues = &self.knee.tissues;
        let states = self.knee.body_states(x);
        let unit = Drive {
            quadriceps: QuadDrive {
                qt: 1.0,
                factors: [1.0; 4],
            },
        };
        let mut passive = Resultants::new(&states);
        let mut muscles = [passive; 4];
        tissues.each_load(&states, &unit, |l, driven| match driven {
            Some(muscle) => muscles[muscle.index()].add(&l),
            None => passive.add(&l),
        });
        let mut w = passive.wrenches;
        if let Some(tau) = self.settling {
            // Relative to the femur: every degree of freedom of either
            // model is a coordinate of the knee, so this damps them all.
            let k = self.knee.equations.knee();
            for (body, (m, i)) in [(Body::Tibia, k.tibia), (Body::Pat, k.patella)] {
                let b = states.get(body);
                let w = &mut w[body.index()];
                w[0] -= m * b.velocity / tau;
                w[1] -= i.max() * b.angular_velocity / tau;
            }
        }
        TissueParts {
            passive: w,
            muscles: muscles.map(|m| m.wrenches),
        }
    }
}

impl Dynamics<NX, NC, ND> for Leg<'_> {
    fn rhs(&self, t: f64, x: &[f64; NX], drive: &[f64; ND]) -> Result<([f64; NX], [f64; NC]), SolveError> {
        self.knee.equations.rhs(&self.knee.host, t, x, &self.wrenches(x, drive))
    }

    fn residuals(&self, t: f64, x: &[f64; NX], _: &[f64; ND]) -> Residuals {
        // The constraints do not depend on the loads.
        self.knee.equations.residuals(&self.knee.host, t, x)
    }

    fn project(&self, t: f64, x: &mut [f64; NX], _: &[f64; ND], tol: f64) -> Result<Residuals, ProjectError> {
        self.knee.equations.project(&self.knee.host, t, x, tol)
    }
}
