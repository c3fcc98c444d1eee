//! Calibrating a knee's ligament reference strains: each candidate moves
//! the strains of the calibration file's parameters (inside their ranges),
//! sweeps the leg's rest states and scores the sweep against the file's
//! targets; Nelder–Mead (argmin) searches the box of ranges. The seed set
//! its slack lengths by hand "to get realistic results"; this does it
//! against stated targets, and says how far each one is met.

use std::cell::RefCell;
use std::path::Path;

use argmin::core::{CostFunction, Error as ArgminError, Executor};
use argmin::solver::neldermead::NelderMead;

use super::flexion_control::Motion;
use super::record::Recorder;
use super::setup::Knee;
use super::statics::{StaticsError, flexions, walk};
use crate::params::TissueFile;
use crate::params::calibration::{CalibrationFile, Extreme, Target};
use crate::params::write::{edit_toml, set_number};

/// The cost of a target the sweep did not reach: as if it were missed by
/// two of its ranges' widths.
const UNREACHED: f64 = 4.0;

/// The cost of each flexion of the sweep without a rest state: more than
/// any reached target can cost, so that reaching comes first.
const MISSING_ROW: f64 = 10.0;

/// The cost per unit of the normalised parameters outside [0, 1], squared:
/// the simplex is kept inside the box of ranges.
const OUTSIDE: f64 = 100.0;

/// Why a calibration cannot be set up or finished.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// The calibration file does not fit the knee's tissue file.
    #[error("{file}: {message}")]
    Mismatch {
        /// The calibration file.
        file: String,
        /// What does not fit.
        message: String,
    },
    /// The tissues could not be rebuilt for a candidate.
    #[error("{0}")]
    Tissues(#[from] crate::tissue::BuildError),
    /// The search failed.
    #[error("the search failed: {0}")]
    Search(String),
    /// The tissue file could not be read, parsed or written.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
}

/// One candidate, scored.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Each parameter's shift of its bundles' reference strains.
    pub shifts: Vec<f64>,
    /// The total cost.
    pub cost: f64,
    /// How many flexions of the sweep had a rest state.
    pub reached: usize,
    /// Each target's value, where the sweep reached it.
    pub values: Vec<Option<f64>>,
}

/// What hears each evaluation as it is made.
type Progress<'a> = Box<dyn FnMut(&Evaluation) + 'a>;

/// A calibration of one knee against one calibration file.
pub struct Calibration<'a> {
    knee: &'a Knee,
    file: &'a CalibrationFile,
    flexions: Vec<f64>,
    /// Each parameter's shifts allowed, lowest and highest.
    bounds: Vec<[f64; 2]>,
    /// Each target's columns in the sweep's rows.
    columns: Vec<Vec<usize>>,
    log: RefCell<Vec<Evaluation>>,
    progress: RefCell<Progress<'a>>,
}

impl<'a> Calibration<'a> {
    /// Checks `file` (named `name` in messages) against `knee`: every bundle
    /// is in its tissue file, the ranges leave room for every bundle, the
    /// strains are measured at the same pose, every target's column exists.
    pub fn new(knee: &'a Knee, file: &'a CalibrationFile, name: &str) -> Result<Self, CalibrationError> {
        let mismatch = |message: String| CalibrationError::Mismatch {
            file: name.to_owned(),
            message,
        };
        if file.strain_pose != knee.tissue_file.strain_pose {
            return Err(mismatch(format!(
                "strain_pose is {:?} but the tissue file measures its strains at {:?}",
                file.strain_pose, knee.tissue_file.strain_pose
            )));
        }
        let mut bounds = Vec::new();
        for (i, p) in file.parameter.iter().enumerate() {
            let mut b = [f64::NEG_INFINITY, f64::INFINITY];
            for name in &p.bundles {
                let bundle = knee.tissue_file.ligament.iter().find(|l| &l.name == name).ok_or_else(|| {
                    mismatch(format!(
                        "parameter[{i}].bundles: `{name}` is not a ligament bundle of the tissue file (or the design removes it)"
                    ))
                })?;
                b[0] = b[0].max(p.range[0] - bundle.reference_strain);
                b[1] = b[1].min(p.range[1] - bundle.reference_strain);
            }
            if b[0] >= b[1] {
                return Err(mismatch(format!(
                    "parameter[{i}] `{}`: its bundles' strains differ by more than its range, so no shift puts them all inside it",
                    p.name
                )));
            }
            bounds.push(b);
        }
        let at_rest = Motion {
            start: 0.0,
            rate: 0.0,
            hold: 0.0,
        };
        let names = Recorder::new(knee, at_rest).columns();
        let mut columns = Vec::new();
        for (i, t) in file.target.iter().enumerate() {
            let found: Vec<usize> = match t.column.strip_suffix('*') {
                Some(prefix) => (0..names.len()).filter(|k| names[*k].starts_with(prefix)).collect(),
                None => names.iter().position(|n| n == &t.column).into_iter().collect(),
            };
            if found.is_empty() {
                return Err(mismatch(format!(
                    "target[{i}].column: `{}` is not a column of the statics table",
                    t.column
                )));
            }
            columns.push(found);
        }
        let s = &file.sweep;
        let flexions = flexions(s.from_deg, s.to_deg, s.step_deg).map_err(|e| mismatch(format!("the sweep: {e}")))?;
        Ok(Calibration {
            knee,
            file,
            flexions,
            bounds,
            columns,
            log: RefCell::new(Vec::new()),
            progress: RefCell::new(Box::new(|_| {})),
        })
    }

    /// Calls `f` with every evaluation as it is made.
    pub fn on_evaluation(self, f: impl FnMut(&Evaluation) + 'a) -> Self {
        *self.progress.borrow_mut() = Box::new(f);
        self
    }

    /// The tissue file with each parameter's bundles moved by its shift.
    pub fn shifted(&self, shifts: &[f64]) -> TissueFile {
        let mut t = self.knee.tissue_file.clone();
        for (p, d) in self.file.parameter.iter().zip(shifts) {
            for b in t.ligament.iter_mut().filter(|b| p.bundles.contains(&b.name)) {
                b.reference_strain += d;
                for s in b.split.iter_mut().flatten() {
                    s.reference_strain += d;
                }
            }
        }
        t
    }

    /// Sweeps and scores the candidate `shifts`.
    pub fn evaluate(&self, shifts: &[f64]) -> Result<Evaluation, CalibrationError> {
        let mut knee = self.knee.clone();
        knee.tissue_file = self.shifted(shifts);
        knee.tissues = knee.build_tissues(&knee.tissue_file)?;
        let mut rows: Vec<(f64, Vec<f64>)> = Vec::new();
        // A flexion without a rest state ends the sweep; the cost counts it.
        let _: Result<_, StaticsError> = walk(&knee, &self.flexions, |deg, _, row| {
            rows.push((deg, row));
            Ok(())
        });
        let values: Vec<Option<f64>> = self
            .file
            .target
            .iter()
            .zip(&self.columns)
            .map(|(t, c)| value(t, c, &rows))
            .collect();
        let mut cost = MISSING_ROW * (self.flexions.len() - rows.len()) as f64;
        for (t, v) in self.file.target.iter().zip(&values) {
            cost += match v {
                Some(v) => miss(*v, t.range),
                None => UNREACHED,
            };
        }
        let e = Evaluation {
            shifts: shifts.to_vec(),
            cost,
            reached: rows.len(),
            values,
        };
        (self.progress.borrow_mut())(&e);
        self.log.borrow_mut().push(e.clone());
        Ok(e)
    }

    /// The shifts at normalised position `t` (0 and 1 the bounds).
    fn shifts_at(&self, t: &[f64]) -> Vec<f64> {
        t.iter()
            .zip(&self.bounds)
            .map(|(t, [lo, hi])| lo + t.clamp(0.0, 1.0) * (hi - lo))
            .collect()
    }

    /// Searches the box from the tissue file's own strains (moved into the
    /// box where they lie outside it), and returns the best evaluation and
    /// every one made, in order.
    pub fn run(self) -> Result<(Evaluation, Vec<Evaluation>), CalibrationError> {
        let start: Vec<f64> = self
            .bounds
            .iter()
            .map(|[lo, hi]| (-lo / (hi - lo)).clamp(0.0, 1.0))
            .collect();
        let step = self.file.search.initial_step;
        let mut simplex = vec![start.clone()];
        for k in 0..start.len() {
            let mut v = start.clone();
            v[k] += if v[k] + step <= 1.0 { step } else { -step };
            simplex.push(v);
        }
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(1e-6)
            .map_err(|e| CalibrationError::Search(e.to_string()))?;
        let iterations = self.file.search.max_iterations as u64;
        let problem = Problem { calibration: &self };
        Executor::new(problem, solver)
            .configure(|state| state.max_iters(iterations))
            .run()
            .map_err(|e| CalibrationError::Search(e.to_string()))?;
        let log = self.log.into_inner();
        let best = log
            .iter()
            .min_by(|a, b| a.cost.total_cmp(&b.cost))
            .cloned()
            .ok_or_else(|| CalibrationError::Search("no candidate was evaluated".into()))?;
        Ok((best, log))
    }

    /// The parameters' names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.file.parameter.iter().map(|p| p.name.as_str()).collect()
    }
}

/// The search's view of a calibration: the cost at a normalised point.
struct Problem<'c, 'a> {
    calibration: &'c Calibration<'a>,
}

impl CostFunction for Problem<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, t: &Self::Param) -> Result<f64, ArgminError> {
        let c = self.calibration;
        let outside: f64 = t.iter().map(|v| (v - v.clamp(0.0, 1.0)).powi(2)).sum();
        let e = c
            .evaluate(&c.shifts_at(t))
            .map_err(|e| ArgminError::msg(e.to_string()))?;
        Ok(e.cost + OUTSIDE * outside)
    }
}

/// How far `v` lies outside `range`, in widths of the range, squared.
fn miss(v: f64, [lo, hi]: [f64; 2]) -> f64 {
    ((lo - v).max(v - hi).max(0.0) / (hi - lo)).powi(2)
}

/// Target `t`'s value from the sweep's `rows`, its columns `columns` (the
/// largest of them where it names several).
fn value(t: &Target, columns: &[usize], rows: &[(f64, Vec<f64>)]) -> Option<f64> {
    let of = |row: &Vec<f64>| {
        columns
            .iter()
            .map(|c| row[*c])
            .filter(|v| v.is_finite())
            .max_by(f64::total_cmp)
    };
    let at = |deg: f64| {
        rows.iter()
            .find(|(d, _)| (d - deg).abs() < 1e-9)
            .and_then(|(_, r)| of(r))
    };
    if let Some(deg) = t.at_deg {
        return at(deg);
    }
    if let Some([a, b]) = t.change_deg {
        return Some(at(b)? - at(a)?);
    }
    let all = rows.iter().filter_map(|(_, r)| of(r));
    match t.over? {
        Extreme::Max => all.max_by(f64::total_cmp),
        Extreme::Min => all.min_by(f64::total_cmp),
    }
}

/// Adds each `(bundle, shift)` to the bundle's `reference_strain` and its
/// split elements' in the tissue file at `path`, keeping its comments and
/// layout, and replaces the file atomically.
pub fn write_shifts(path: &Path, shifts: &[(String, f64)]) -> Result<(), CalibrationError> {
    let fail = |message: String| CalibrationError::File {
        path: path.display().to_string(),
        message,
    };
    edit_toml(path, |doc| {
        let bundles = doc
            .get_mut("ligament")
            .and_then(|l| l.as_array_of_tables_mut())
            .ok_or("has no [[ligament]] tables")?;
        for (name, shift) in shifts {
            let table = bundles
                .iter_mut()
                .find(|t| t.get("name").and_then(|n| n.as_str()) == Some(name))
                .ok_or_else(|| format!("has no ligament bundle `{name}`"))?;
            let bundle_strain = table
                .get_mut("reference_strain")
                .and_then(|v| v.as_value_mut())
                .ok_or_else(|| format!("bundle `{name}` has no reference_strain"))?;
            shift_value(bundle_strain, *shift);
            let split = table.get_mut("split").and_then(|s| s.as_array_mut());
            let elements = split.into_iter().flat_map(|s| s.iter_mut());
            for t in elements.filter_map(|e| e.as_inline_table_mut()) {
                if let Some(v) = t.get_mut("reference_strain") {
                    shift_value(v, *shift);
                }
            }
        }
        Ok(())
    })
    .map_err(fail)
}

/// Adds `shift` to the number `v`, keeping its comment, rounded to 1e-6.
fn shift_value(v: &mut toml_edit::Value, shift: f64) {
    if let Some(old) = v.as_float() {
        set_number(v, ((old + shift) * 1e6).round() / 1e6);
    }
}
