//! The search for a rest state spends at most the simulation file's
//! `[start]` allowance, and when it gives up says how far it got.

use std::sync::{Arc, Mutex};

use knee_models::extension::budget::{self, GaveUp, Limit, Progress};
use knee_models::extension::run::{RunError, start};
use knee_models::extension::{Files, Knee, PoseError};
use knee_models::params::{SimulationFile, data_dir, parse};

fn knee() -> Knee {
    Knee::load(&Files::extension_defaults()).expect("the shipped files load")
}

fn gave_up(knee: &Knee) -> GaveUp {
    match start(knee) {
        Err(RunError::Start(PoseError::GaveUp(g))) => g,
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_search_stops_at_its_iterations_with_the_best_residual() {
    let mut knee = knee();
    knee.simulation.start.max_iterations = 3;
    let g = gave_up(&knee);
    assert_eq!(g.limit, Limit::Iterations);
    assert_eq!(g.progress.iterations, 3);
    assert!(
        g.progress.best_residual.is_finite() && g.progress.best_residual > 0.0,
        "{g:?}"
    );
    let shown = RunError::Start(PoseError::GaveUp(g)).to_string();
    assert!(
        shown.contains("3 iterations (the simulation file's start.max_iterations)")
            && shown.contains("smallest acceleration residual reached was"),
        "{shown}"
    );
}

#[test]
fn the_search_stops_at_its_time() {
    let mut knee = knee();
    knee.simulation.start.max_seconds = 1e-9;
    let g = gave_up(&knee);
    assert_eq!(g.limit, Limit::Seconds);
    assert!(g.to_string().contains("start.max_seconds"), "{g}");
}

#[test]
fn a_search_reports_its_progress_and_the_shipped_start_is_within_the_default() {
    let knee = knee();
    let heard: Arc<Mutex<Vec<Progress>>> = Arc::default();
    let sink = heard.clone();
    let found = budget::reporting(move |p| sink.lock().unwrap().push(*p), || start(&knee));
    found.expect("a start");
    let heard = heard.lock().unwrap();
    let last = heard.last().expect("the search's end is reported");
    assert!(last.iterations > 0, "{last:?}");
    assert!(last.iterations < knee.simulation.start.max_iterations / 10, "{last:?}");
}

#[test]
fn the_allowance_is_checked_where_it_is_written() {
    let src = std::fs::read_to_string(data_dir().join("simulation/extension.toml")).unwrap();
    for (extra, key) in [
        ("[start]\nmax_seconds = -1.0\n", "start.max_seconds"),
        ("[start]\nmax_iterations = 0\n", "start.max_iterations"),
        ("[start]\nmax_seconds = nan\n", "start.max_seconds"),
        ("[start]\nmax_iterations = -5\n", "start.max_iterations"),
    ] {
        let text = format!("{src}\n{extra}");
        let e = parse::<SimulationFile>("sim.toml", &text).unwrap_err();
        assert_eq!(e.key.to_string(), key, "{e}");
        let line = text.lines().count();
        assert_eq!(e.line_col.map(|(l, _)| l), Some(line), "{e}");
    }
    let e = parse::<SimulationFile>("sim.toml", &format!("{src}\n[start]\nmax_minutes = 2\n")).unwrap_err();
    assert!(e.to_string().contains("max_minutes"), "{e}");
    let file = parse::<SimulationFile>("sim.toml", &format!("{src}\n[start]\nmax_seconds = 5\n")).unwrap();
    assert_eq!(file.start.max_seconds, 5.0);
    assert_eq!(file.start.max_iterations, 50_000, "the other key keeps its default");
}
