//! Gap balancing: where a representative design's component and insert go
//! so that a collateral ligament is as tight at full extension and at 90° as
//! in the native knee.
//!
//! A surgeon balances the extension and flexion gaps: a thinner or thicker
//! insert changes both, moving the femoral component forward or back (or
//! resizing it) changes the flexion gap alone. [`Balance`] does the same to a
//! description. It starts from the placement that restores the native
//! condyles' distal and posterior offsets ([`restoring_shift`]), then finds
//! the insert's change `t` and the femoral component's further anterior shift
//! `a` (mm) at which the ligament's strain in the rest states at 0° and 90°
//! equals the native knee's there, by Newton's method on finite differences.
//! The targets are the native knee's own rests, not any run's outcome.

use std::path::PathBuf;

use nalgebra::{Matrix2, Vector2};

use super::record::Recorder;
use super::setup::{Files, Knee, SetupError};
use super::statics::{StaticsError, hold, walk};
use crate::geometry::placement::{MAX_SHIFT_MM, PlacementDims, restoring_shift};
use crate::geometry::representative::Description;
use crate::geometry::{GeometryError, GeometryFile};
use crate::params::shipped;

/// The flexions (degrees) whose gaps are balanced: full extension and 90°.
pub const FLEXIONS_DEG: [f64; 2] = [0.0, 90.0];

/// How close (strain) each balanced strain comes to its target.
pub const TOLERANCE: f64 = 2e-4;

/// The most Newton steps.
const MAX_STEPS: usize = 12;

/// The finite-difference steps in `t` and `a` (mm), each the way that opens
/// the gaps: a start found where the rest at 90° has only just appeared
/// loses it the other way.
const DIFFERENCE_MM: [f64; 2] = [-0.2, 0.3];

/// The longest Newton step (mm): the rest states are found from a guess, and
/// a placement far from the last may have none the guess reaches.
const MAX_STEP_MM: f64 = 3.0;

/// How far the start may open the flexion gap (mm) looking for a rest at 90°.
const MAX_OPENING_MM: f64 = 10.0;

impl From<GeometryError> for BalanceError {
    fn from(e: GeometryError) -> Self {
        BalanceError::Geometry(Box::new(e))
    }
}

/// Why a design could not be balanced.
#[derive(Debug, thiserror::Error)]
pub enum BalanceError {
    /// The native knee or a trial placement could not be assembled.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// A trial placement's geometry is invalid, or the native geometry lacks
    /// a condyle's path.
    #[error(transparent)]
    Geometry(Box<GeometryError>),
    /// The ligament group is not one both knees have.
    #[error("`{group}` is not a ligament group of {tissues} that the design keeps")]
    Ligament {
        /// The group asked for.
        group: String,
        /// The tissue file.
        tissues: String,
    },
    /// The native knee has no rest at a balanced flexion.
    #[error("the native knee ({file}): {cause}")]
    NativeRest {
        /// The native geometry file.
        file: String,
        /// Why.
        cause: StaticsError,
    },
    /// No opening of the flexion gap gives the design a rest at 90°.
    #[error(
        "no rest state with the flexion gap opened by up to {MAX_OPENING_MM} mm beyond the native condyles' ({cause})"
    )]
    NoStart {
        /// Why the last try failed.
        cause: StaticsError,
    },
    /// A Newton step found no placement with rests closer to the targets.
    #[error("stuck at insert {insert_mm:+.2} mm, femur {femur_mm:+.2} mm: strains off by {off:?} ({cause})")]
    Stuck {
        /// The insert's change there.
        insert_mm: f64,
        /// The femoral component's further anterior shift there.
        femur_mm: f64,
        /// The strains' distance from the targets.
        off: [f64; 2],
        /// Why the shorter steps failed.
        cause: String,
    },
}

/// A balanced placement and how it was found.
#[derive(Debug, Clone, PartialEq)]
pub struct Balanced {
    /// The placement, as the description's `[placement]`.
    pub placement: PlacementDims,
    /// The restoring shift of each condyle, medial then lateral, `[anterior, proximal]` (mm).
    pub restoring: [[f64; 2]; 2],
    /// The insert's change in thickness (mm).
    pub insert_mm: f64,
    /// The femoral component's anterior shift beyond the restoring one (mm).
    pub femur_mm: f64,
    /// The native knee's strains at [`FLEXIONS_DEG`].
    pub targets: [f64; 2],
    /// The balanced design's.
    pub strains: [f64; 2],
    /// How many trial placements were assembled.
    pub trials: usize,
}

/// One design's balancing against the native knee of `files`.
pub struct Balance<'a> {
    files: &'a Files,
    description: Description,
    name: String,
    ligament: String,
    restoring: [[f64; 2]; 2],
    targets: [f64; 2],
    trials: std::cell::Cell<usize>,
}

impl<'a> Balance<'a> {
    /// The balancing of `description` (named `name` in messages) on the
    /// ligament group `ligament`, against the knee of `files` (its implant
    /// the native geometry), whose rests give the targets.
    pub fn new(files: &'a Files, description: &Description, name: &str, ligament: &str) -> Result<Self, BalanceError> {
        let native_file = shipped::shown(&files.implant);
        let native = Knee::load(files)?;
        if !(description.design.keeps(ligament) && native.tissue_file.ligament.iter().any(|b| b.group == ligament)) {
            return Err(BalanceError::Ligament {
                group: ligament.into(),
                tissues: shipped::shown(&files.tissues),
            });
        }
        let mut targets = [0.0; 2];
        for (t, deg) in targets.iter_mut().zip(FLEXIONS_DEG) {
            *t = strain_at(&native, deg, ligament).map_err(|cause| BalanceError::NativeRest {
                file: native_file.clone(),
                cause,
            })?;
        }
        let drawn = Description {
            placement: None,
            ..description.clone()
        }
        .to_representative();
        let path = |name: &str| native.implant.path(name).map(|p| p.path.clone());
        let mm = |s: [f64; 2]| s.map(|v| v * 1e3);
        let restoring = [
            mm(restoring_shift(&drawn.femur_medial, &path("femur_medial")?)),
            mm(restoring_shift(&drawn.femur_lateral, &path("femur_lateral")?)),
        ];
        Ok(Balance {
            files,
            description: description.clone(),
            name: name.into(),
            ligament: ligament.into(),
            restoring,
            targets,
            trials: std::cell::Cell::new(0),
        })
    }

    /// The native knee's strains at [`FLEXIONS_DEG`].
    pub fn targets(&self) -> [f64; 2] {
        self.targets
    }

    /// The placement with the insert changed by `t` and the femoral component
    /// moved `a` further forward (mm) than the restoring shift; each
    /// compartment is raised with its condyle's proximal shift, so that the
    /// restored component's extension gap is the native one before `t`.
    pub fn placement(&self, [t, a]: [f64; 2]) -> PlacementDims {
        let [m, l] = self.restoring;
        let r = |v: f64| (v * 1e3).round() / 1e3;
        PlacementDims {
            source: format!(
                "`knee implant balance` on the {}: the condyles' distal and posterior lowest points \
                 restored to the native knee's ({}), each compartment raised with its condyle, then \
                 the insert changed by {:+.3} mm and the femoral component moved {:+.3} mm \
                 anteriorly, so that the {} is as strained at 0 and 90 deg as in the native knee \
                 ({:.4} and {:.4})",
                self.ligament,
                self.files.implant.file_name().unwrap_or_default().to_string_lossy(),
                t,
                a,
                self.ligament,
                self.targets[0],
                self.targets[1]
            ),
            femur_medial_mm: [r(m[0] + a), r(m[1])],
            femur_lateral_mm: [r(l[0] + a), r(l[1])],
            tibia_medial_mm: r(m[1] + t),
            tibia_lateral_mm: r(l[1] + t),
        }
    }

    /// The description placed at `u`.
    pub fn placed(&self, u: [f64; 2]) -> Description {
        Description {
            placement: Some(self.placement(u)),
            ..self.description.clone()
        }
    }

    /// The ligament's strains at [`FLEXIONS_DEG`] with the design placed at `u`.
    pub fn strains(&self, u: [f64; 2]) -> Result<Result<[f64; 2], StaticsError>, BalanceError> {
        self.trials.set(self.trials.get() + 1);
        let text = self.placed(u).geometry_text(&self.name);
        let geometry = GeometryFile::parse(&text, &self.name)?;
        let files = Files {
            implant: PathBuf::from(&self.name),
            ..self.files.clone()
        };
        let knee = Knee::load_with(&files, geometry)?;
        let mut out = [0.0; 2];
        for (s, deg) in out.iter_mut().zip(FLEXIONS_DEG) {
            match strain_at(&knee, deg, &self.ligament) {
                Ok(v) => *s = v,
                Err(e) => return Ok(Err(e)),
            }
        }
        Ok(Ok(out))
    }

    /// Balances the design: from the restoring placement, opened in flexion
    /// a millimetre at a time until it has rests at both flexions, Newton's
    /// method on `(t, a)`, each step shortened while its placement has none.
    pub fn run(&self) -> Result<Balanced, BalanceError> {
        let mut u = [0.0, 0.0];
        let mut s = loop {
            match self.strains(u)? {
                Ok(s) => break s,
                Err(cause) if u[1] >= MAX_OPENING_MM => return Err(BalanceError::NoStart { cause }),
                Err(_) => u[1] += 1.0,
            }
        };
        let off = |s: [f64; 2]| Vector2::new(s[0] - self.targets[0], s[1] - self.targets[1]);
        for _ in 0..MAX_STEPS {
            let r = off(s);
            if r.amax() < TOLERANCE {
                return Ok(self.balanced(u, s));
            }
            let stuck = |cause: String| BalanceError::Stuck {
                insert_mm: u[0],
                femur_mm: u[1],
                off: [r[0], r[1]],
                cause,
            };
            let mut jacobian = Matrix2::zeros();
            for (k, h) in DIFFERENCE_MM.into_iter().enumerate() {
                let mut v = u;
                v[k] += h;
                let sv = self.strains(v)?.map_err(|e| stuck(e.to_string()))?;
                jacobian.set_column(k, &((off(sv) - r) / h));
            }
            let mut step = jacobian
                .lu()
                .solve(&-r)
                .ok_or_else(|| stuck("the strains do not depend on the placement".into()))?;
            if step.amax() > MAX_STEP_MM {
                step *= MAX_STEP_MM / step.amax();
            }
            let mut last = String::new();
            let mut next = None;
            for _ in 0..5 {
                let v = [u[0] + step[0], u[1] + step[1]];
                if v.iter().any(|x| x.abs() > MAX_SHIFT_MM) {
                    last = format!("a step to {v:?} mm leaves ±{MAX_SHIFT_MM} mm");
                } else {
                    match self.strains(v)? {
                        Ok(sv) if off(sv).amax() < r.amax() => {
                            next = Some((v, sv));
                            break;
                        }
                        Ok(_) => last = "no shorter step came closer".into(),
                        Err(e) => last = e.to_string(),
                    }
                }
                step /= 2.0;
            }
            (u, s) = next.ok_or_else(|| stuck(last))?;
        }
        let r = off(s);
        Err(BalanceError::Stuck {
            insert_mm: u[0],
            femur_mm: u[1],
            off: [r[0], r[1]],
            cause: format!("not within {TOLERANCE} after {MAX_STEPS} steps"),
        })
    }

    fn balanced(&self, u: [f64; 2], strains: [f64; 2]) -> Balanced {
        Balanced {
            placement: self.placement(u),
            restoring: self.restoring,
            insert_mm: u[0],
            femur_mm: u[1],
            targets: self.targets,
            strains,
            trials: self.trials.get(),
        }
    }
}

/// The largest element strain of ligament group `group` in `knee`'s rest
/// at `deg` flexion, found afresh (not walked from another flexion), as the
/// statics table reports it.
pub fn strain_at(knee: &Knee, deg: f64, group: &str) -> Result<f64, StaticsError> {
    let column = format!("strain_{group}");
    let k = Recorder::new(knee, hold(deg.to_radians()))
        .columns()
        .iter()
        .position(|c| *c == column);
    let mut strain = f64::NAN;
    walk(knee, &[deg], |_, _, row| {
        if let Some(k) = k {
            strain = row[k];
        }
        Ok(())
    })?;
    Ok(strain)
}
