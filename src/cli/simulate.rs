//! `kane simulate`: integrates a model from its file with the runtime's
//! integrators and driver on its compiled tapes ([`crate::interpreted`]),
//! and writes the run folder: `states.csv`, `summary.json` and a figure
//! per group of columns.

use super::args::{Method, Simulate};
use super::energy::{Drift, Energy, watched};
use super::progress::Progress;
use super::run_folder::{RunFolder, SUMMARY};
use super::run_record::{Columns, Record};
use super::run_summary::{self, Cost, Failed, Outcome};
use super::stop::{Condition, Quantity, Watchable};
use super::{Failure, report};
use crate::interpreted::Interpreted;
use kane_codegen::model::Built;
use kane_dsl::{Diagnostic, SourceMap, render_all};
use kane_runtime::integrate::{Dopri5, DynRadau5, Method as Stepping, Rk4, StepError, Tolerance};
use kane_runtime::{
    DynSample, DynSimulation, INTERRUPTED, ProjectError, Residuals, SimError, SolveError, Summary, System,
};
use serde_json::Value;
use std::cell::Cell;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Radau keeps its Jacobian while the Newton iteration contracts by this
/// or better: a Jacobian costs a right-hand side per state, and knee-models
/// measured 0.1 cheapest on its leg (RADAU5's default, 0.001, renews it
/// far more often).
const KEEP_JACOBIAN: f64 = 0.1;

/// A model whose right-hand sides are counted, so that a failed run still
/// reports its cost.
struct Tally<'m> {
    model: &'m Interpreted,
    rhs: Cell<usize>,
}

impl System<Vec<f64>, Vec<f64>, Vec<f64>> for Tally<'_> {
    fn rhs(&self, t: f64, x: &Vec<f64>, r: &Vec<f64>) -> Result<(Vec<f64>, Vec<f64>), SolveError> {
        self.rhs.set(self.rhs.get() + 1);
        self.model.rhs(t, x, r)
    }
    fn residuals(&self, t: f64, x: &Vec<f64>, r: &Vec<f64>) -> Residuals {
        self.model.residuals(t, x, r)
    }
    fn project(&self, t: f64, x: &mut Vec<f64>, r: &Vec<f64>, tol: f64) -> Result<Residuals, ProjectError> {
        self.model.project(t, x, r, tol)
    }
}

/// A method whose accepted steps are counted.
struct Steps<'c, M> {
    method: M,
    accepted: &'c Cell<usize>,
}

impl<M: Stepping<Vec<f64>>> Stepping<Vec<f64>> for Steps<'_, M> {
    fn step<E>(
        &mut self,
        f: &mut impl FnMut(f64, &Vec<f64>) -> Result<Vec<f64>, E>,
        t: f64,
        x: &Vec<f64>,
        dx: &Vec<f64>,
        t_max: f64,
    ) -> Result<(f64, Vec<f64>), StepError<E>> {
        let next = self.method.step(f, t, x, dx, t_max)?;
        self.accepted.set(self.accepted.get() + 1);
        Ok(next)
    }
    fn step_exact<E>(
        &mut self,
        f: &mut impl FnMut(f64, &Vec<f64>) -> Result<Vec<f64>, E>,
        t: f64,
        x: &Vec<f64>,
        dx: &Vec<f64>,
        h: f64,
    ) -> Result<Vec<f64>, StepError<E>> {
        self.method.step_exact(f, t, x, dx, h)
    }
    fn rejected(&self) -> usize {
        self.method.rejected()
    }
}

/// The column names of `b`'s rows.
fn columns(b: &Built) -> Columns {
    let eq = &b.equations;
    Columns {
        coordinates: eq.coordinates.iter().map(|s| s.name()).collect(),
        speeds: eq.speeds.iter().map(|s| s.name()).collect(),
        multipliers: eq.constraints.iter().map(|c| c.multiplier.clone()).collect(),
        outputs: b
            .outputs
            .iter()
            .flat_map(|o| match &o.frame {
                None => vec![o.name.clone()],
                Some(_) => ["x", "y", "z"].iter().map(|c| format!("{}.{c}", o.name)).collect(),
            })
            .collect(),
    }
}

/// Checks that `x` is positive and finite.
fn positive(what: &str, x: f64) -> Result<f64, Failure> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(Failure::Usage(format!("{what} must be a positive number, not {x}")))
    }
}

/// The run's settings, checked.
struct Settings {
    until: f64,
    sample: f64,
    method: Method,
    step: f64,
}

fn settings(s: &Simulate) -> Result<Settings, Failure> {
    let until = positive("--until", s.until)?;
    let sample = positive("--sample-every", s.sample_every.unwrap_or(until / 500.0))?;
    positive("--rtol", s.rtol)?;
    positive("--atol", s.atol)?;
    positive("--project", s.project)?;
    positive("--max-residual", s.max_residual)?;
    let step = positive("--step", s.step.unwrap_or(sample.min(until / 1000.0)))?;
    Ok(Settings {
        until,
        sample,
        method: s.method,
        step,
    })
}

/// The run folder `-o` names, or `./MODEL-run`.
fn target(s: &Simulate) -> PathBuf {
    s.out.clone().unwrap_or_else(|| {
        let stem = s.file.file_stem().map_or("model".into(), |n| n.to_string_lossy());
        PathBuf::from(format!("{stem}-run"))
    })
}

/// What the observer gathers besides the rows.
#[derive(Default)]
struct Watch {
    drift: Drift,
    residuals: Residuals,
    /// The last state observed.
    last: Vec<f64>,
}

/// Refuses a model with external functions at their declaration: their
/// code is the host program's, which a model read from its file lacks.
fn no_host_code(b: &Built, sources: &SourceMap, err: &mut dyn Write) -> Result<(), Failure> {
    let Some(first) = b.declared.externals.first() else {
        return Ok(());
    };
    let d = Diagnostic::error(
        "host-code",
        first.span,
        format!("`kane simulate` cannot run external function `{}`", first.name),
    )
    .label("its values come from the host program's code")
    .help("generate the model with `kane gen` and run it with kane-runtime, implementing its `Host` trait");
    let _ = write!(err, "{}", render_all(&[d], sources));
    Err(Failure::Model(String::new()))
}

/// `kane simulate`.
pub fn simulate(
    b: &Built,
    sources: &SourceMap,
    s: &Simulate,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> Result<(), Failure> {
    let set = settings(s)?;
    no_host_code(b, sources, err)?;
    let (values, _) = report::state(b, &s.point)?;
    let eq = &b.equations;
    let constants: Vec<f64> = b.constants.iter().map(|c| values.0[c]).collect();
    let x0: Vec<f64> = eq.coordinates.iter().chain(&eq.speeds).map(|q| values.0[q]).collect();
    let r0: Vec<f64> = b.inputs.iter().map(|r| values.0[r]).collect();
    let model = Interpreted::new(b, &constants)?;
    let columns = columns(b);
    let (nq, nc) = (eq.coordinates.len(), eq.constraints.len());
    let names: Vec<(&str, Quantity)> = columns
        .coordinates
        .iter()
        .chain(&columns.speeds)
        .enumerate()
        .map(|(i, n)| (n.as_str(), Quantity::State(i)))
        .chain(
            columns
                .multipliers
                .iter()
                .enumerate()
                .map(|(k, n)| (n.as_str(), Quantity::Multiplier(k))),
        )
        .chain(
            columns
                .outputs
                .iter()
                .enumerate()
                .map(|(j, n)| (n.as_str(), Quantity::Output(j))),
        )
        .collect();
    let watchable = Watchable { names };
    let conditions: Vec<Condition> = s
        .stop_when
        .iter()
        .map(|c| watchable.parse(c))
        .collect::<Result<_, _>>()?;
    let energy = watched(b);

    let folder = RunFolder::create(&target(s))?;
    let mut record = Record::create(&folder.file("states.csv"), columns.clone()).map_err(Failure::Model)?;
    let outputs_at = |x: &DynSample| model.outputs(x.t, &x.x, &x.r, &x.dx[nq..]);
    let mut watch = Watch::default();
    let mut progress = Progress::new(set.until);
    let clock = Instant::now();
    let tally = Tally {
        model: &model,
        rhs: Cell::new(0),
    };
    let steps_taken = Cell::new(0);
    let (result, rejected) = {
        let mut driver = DynSimulation::until(set.until).sample_every(set.sample);
        if nc > 0 {
            driver = driver.project(s.project).max_residual(s.max_residual);
        }
        let taken = &steps_taken;
        driver = driver.interrupt_when(move || taken.get() >= s.max_steps);
        for c in &conditions {
            let c = c.clone();
            driver = driver.stop_when(&c.text.clone(), move |x| {
                let v = match c.quantity {
                    Quantity::State(i) => x.x[i],
                    Quantity::Multiplier(k) => x.lambda[k],
                    Quantity::Output(j) => outputs_at(x)[j],
                };
                c.g(v)
            });
        }
        let observe = |x: &DynSample| {
            let outputs = outputs_at(x);
            let (kinetic, potential) = model.energy(x.t, &x.x, &x.r);
            match energy {
                Ok(Energy::Output(j)) => watch.drift.record(outputs[j], kinetic),
                Ok(Energy::Mechanical) => watch.drift.record(kinetic + potential, kinetic),
                Err(_) => {}
            }
            if nc > 0 {
                let r = model.residuals(x.t, &x.x, &x.r);
                watch.residuals.position = watch.residuals.position.max(r.position);
                watch.residuals.velocity = watch.residuals.velocity.max(r.velocity);
            }
            let row = x.x.iter().chain(&x.lambda).chain(&outputs).copied().collect();
            record.row(x.t, row);
            progress.at(x.t);
            watch.last.clone_from(&x.x);
        };
        let tol = Tolerance::uniform(s.rtol, s.atol, 1e-12 * set.until.max(1.0));
        match set.method {
            Method::Dopri5 => run(&mut driver, &tally, Dopri5::new(tol), &steps_taken, (x0, r0), observe),
            // The kinematical equations need not be `q' = u`, so the Newton
            // systems are solved on every state (no `second_order`).
            Method::Radau5 => run(
                &mut driver,
                &tally,
                DynRadau5::new(model.nx(), tol, KEEP_JACOBIAN),
                &steps_taken,
                (x0, r0),
                observe,
            ),
            Method::Rk4 => run(
                &mut driver,
                &tally,
                Rk4 { h: set.step },
                &steps_taken,
                (x0, r0),
                observe,
            ),
        }
    };
    // The step budget stops the driver as an interruption: a failure here.
    let result = match result {
        Ok(done) if done.stopped_by.as_deref() == Some(INTERRUPTED) => Err(Failed {
            t: done.t,
            state: watch.last.clone(),
            reason: format!("the run took {} steps, the most --max-steps allows", s.max_steps),
        }),
        Ok(done) => Ok(done),
        Err(e) => Err(Failed {
            t: e.t,
            state: e.state,
            reason: e.cause.to_string(),
        }),
    };
    progress.finish();
    let wall = clock.elapsed().as_secs_f64();
    record.finish().map_err(Failure::Model)?;
    let figures = record.figures(&folder.file("")).map_err(Failure::Model)?;

    let summary = run_summary::summary(&Outcome {
        model: b,
        file: &s.file,
        method: set.method,
        tolerances: (s.rtol, s.atol, set.step),
        until: set.until,
        sample_every: set.sample,
        result: &result,
        cost: Cost {
            steps: steps_taken.get(),
            rejected,
            rhs: tally.rhs.get(),
            rows: record.rows(),
            wall,
        },
        residuals: (nc > 0).then_some(watch.residuals),
        energy: energy.map(|e| (e, watch.drift)),
        files: &figures,
        state_names: columns
            .coordinates
            .iter()
            .chain(&columns.speeds)
            .map(String::as_str)
            .collect(),
    });
    let text = serde_json::to_string_pretty(&Value::Object(summary.clone())).expect("JSON of numbers and strings");
    std::fs::write(folder.file(SUMMARY), format!("{text}\n"))
        .map_err(|e| Failure::Model(format!("cannot write {SUMMARY}: {e}")))?;
    let place = folder.finish()?;
    run_summary::report(&place, &summary, s.point.json, out)?;
    match result {
        Ok(_) => Ok(()),
        Err(e) => {
            let _ = writeln!(
                err,
                "error: the run failed at t = {} s: {} (its rows up to then are in {})",
                e.t,
                e.reason,
                place.display()
            );
            Err(Failure::Model(String::new()))
        }
    }
}

/// The driver's run with `method` from `(x0, r0)`, counting its steps
/// into `accepted`; the rejected steps.
fn run<M: Stepping<Vec<f64>>>(
    driver: &mut DynSimulation<'_>,
    model: &Tally<'_>,
    method: M,
    accepted: &Cell<usize>,
    (x0, r0): (Vec<f64>, Vec<f64>),
    observe: impl FnMut(&DynSample),
) -> (Result<Summary, SimError>, usize) {
    let mut steps = Steps { method, accepted };
    let result = driver.integrate(model, &mut steps, 0.0, x0, r0, observe);
    (result, steps.rejected())
}
