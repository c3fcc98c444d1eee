//! `summary.json` of a run, and the few lines `kane simulate` prints.

use super::Failure;
use super::args::Method;
use super::energy::{Drift, Energy};
use kane_codegen::model::Built;
use kane_runtime::{Residuals, Summary};
use serde_json::{Map, Value, json};
use std::io::Write;
use std::path::Path;

/// A run that did not finish: when, where and why.
pub struct Failed {
    /// When: the last good state's time.
    pub t: f64,
    /// The last good state.
    pub state: Vec<f64>,
    /// Why.
    pub reason: String,
}

/// What a run cost.
pub struct Cost {
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by error control.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs: usize,
    /// Rows of `states.csv`.
    pub rows: usize,
    /// Wall time, s.
    pub wall: f64,
}

/// Everything the summary reports.
pub struct Outcome<'a> {
    /// The model.
    pub model: &'a Built,
    /// Its file.
    pub file: &'a Path,
    /// The integrator.
    pub method: Method,
    /// `rtol`, `atol` (Dormand-Prince, Radau) and the step (RK4).
    pub tolerances: (f64, f64, f64),
    /// The end time asked for.
    pub until: f64,
    /// The sampling interval.
    pub sample_every: f64,
    /// How the run ended.
    pub result: &'a Result<Summary, Failed>,
    /// What it cost.
    pub cost: Cost,
    /// The largest residuals seen at the rows, for a model with constraints.
    pub residuals: Option<Residuals>,
    /// The energy watched and its drift, or why none is.
    pub energy: Result<(Energy, Drift), &'static str>,
    /// The figures written.
    pub files: &'a [String],
    /// The state's names, for a failure's state.
    pub state_names: Vec<&'a str>,
}

/// The summary's keys, in the order `docs/kane-language.md` §5.2 lists them.
pub fn summary(o: &Outcome) -> Map<String, Value> {
    let mut summary = Map::new();
    summary.insert("model".into(), json!(o.model.name));
    summary.insert("file".into(), json!(o.file.display().to_string()));
    summary.insert("completed".into(), json!(o.result.is_ok()));
    summary.insert("method".into(), json!(o.method.name()));
    match o.method {
        Method::Dopri5 | Method::Radau5 => {
            summary.insert("rtol".into(), json!(o.tolerances.0));
            summary.insert("atol".into(), json!(o.tolerances.1));
        }
        Method::Rk4 => {
            summary.insert("step".into(), json!(o.tolerances.2));
        }
    }
    summary.insert("until".into(), json!(o.until));
    summary.insert("sample_every".into(), json!(o.sample_every));
    let final_time = match o.result {
        Ok(done) => done.t,
        Err(e) => e.t,
    };
    summary.insert("final_time".into(), json!(final_time));
    summary.insert(
        "stopped_by".into(),
        json!(o.result.as_ref().ok().and_then(|d: &Summary| d.stopped_by.clone())),
    );
    summary.insert("steps".into(), json!(o.cost.steps));
    summary.insert("rejected_steps".into(), json!(o.cost.rejected));
    summary.insert("rhs_evaluations".into(), json!(o.cost.rhs));
    summary.insert("rows".into(), json!(o.cost.rows));
    summary.insert("wall_seconds".into(), json!(o.cost.wall));
    if let Some(seen) = o.residuals {
        let worst = match o.result {
            Ok(done) => Residuals {
                position: seen.position.max(done.worst_residuals.position),
                velocity: seen.velocity.max(done.worst_residuals.velocity),
            },
            Err(_) => seen,
        };
        summary.insert(
            "max_constraint_residuals".into(),
            json!({"position": worst.position, "velocity": worst.velocity}),
        );
    }
    summary.insert(
        "energy".into(),
        match o.energy {
            Ok((e, drift)) => json!({
                "source": e.source(),
                "initial": drift.initial(),
                "relative_drift": drift.relative(),
            }),
            Err(why) => json!({ "not_watched": why }),
        },
    );
    summary.insert(
        "files".into(),
        json!(
            std::iter::once("states.csv")
                .chain(o.files.iter().map(String::as_str))
                .collect::<Vec<_>>()
        ),
    );
    if let Err(e) = o.result {
        let state: Map<String, Value> = o
            .state_names
            .iter()
            .zip(&e.state)
            .map(|(n, v)| ((*n).to_owned(), json!(v)))
            .collect();
        summary.insert(
            "failure".into(),
            json!({"time": e.t, "reason": e.reason, "state": state}),
        );
    }
    summary
}

/// The summary on `out`: JSON, or a few lines of text.
pub fn report(place: &Path, summary: &Map<String, Value>, as_json: bool, out: &mut dyn Write) -> Result<(), Failure> {
    let text = if as_json {
        format!("{}\n", Value::Object(summary.clone()))
    } else {
        let get = |k: &str| summary.get(k).map_or(String::from("-"), |v| v.to_string());
        let mut text = format!(
            "model {}: {} to t = {} s ({} steps, {} right-hand sides, {} rejected)\n",
            summary["model"].as_str().unwrap_or(""),
            if summary["completed"] == json!(true) {
                "ran"
            } else {
                "failed"
            },
            get("final_time"),
            get("steps"),
            get("rhs_evaluations"),
            get("rejected_steps"),
        );
        if let Some(by) = summary["stopped_by"].as_str() {
            text.push_str(&format!("stopped by {by}\n"));
        }
        if let Some(r) = summary.get("max_constraint_residuals") {
            text.push_str(&format!(
                "max constraint residuals: position {}, velocity {}\n",
                r["position"], r["velocity"]
            ));
        }
        if let Some(drift) = summary["energy"].get("relative_drift") {
            text.push_str(&format!(
                "energy drift ({}): {drift}\n",
                summary["energy"]["source"].as_str().unwrap_or("")
            ));
        }
        text.push_str(&format!("wrote {}\n", place.display()));
        text
    };
    out.write_all(text.as_bytes())
        .map_err(|e| Failure::Model(format!("cannot write the output: {e}")))
}
