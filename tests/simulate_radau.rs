//! `kane simulate --method radau5`: on a stiff model, steps set by accuracy
//! where Dormand-Prince's are set by stability, and the analytic solution;
//! on a non-stiff gallery model, Dormand-Prince's solution.

mod common;

use common::{kane, states};
use serde_json::Value;
use std::path::Path;

fn stiff_model() -> String {
    format!("{}/tests/fixtures/stiff_spring_damper.kane", env!("CARGO_MANIFEST_DIR"))
}

/// `kane simulate` with `args`, into `run`: its summary and the rows of
/// its `states.csv`.
fn simulate(args: &[&str], run: &Path) -> (Value, Vec<Vec<f64>>) {
    let mut all = vec!["simulate"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["-o", run.to_str().expect("utf-8")]);
    let (code, _, err) = kane(&all);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(run.join("summary.json")).expect("summary.json");
    let summary = serde_json::from_str(&text).expect("JSON");
    (summary, states(run).1)
}

/// The deflection `x - L` and its rate from 0.1 m at rest, with the roots
/// `-1` and `-a` (`a = 1e5`): `0.1 (a e^(-t) - e^(-a t)) / (a - 1)`.
fn analytic(t: f64) -> (f64, f64) {
    let a = 1e5;
    let y = 0.1 * (a * (-t).exp() - (-a * t).exp()) / (a - 1.0);
    let v = 0.1 * a * ((-a * t).exp() - (-t).exp()) / (a - 1.0);
    (y, v)
}

#[test]
fn a_stiff_spring_damper_takes_few_radau_steps_and_follows_its_solution() {
    // `kane lin` at rest confirms the modes: -1e5 and -1 rad/s, real.
    let (code, out, err) = kane(&["lin", &stiff_model(), "--set", "x=1", "--json"]);
    assert_eq!(code, 0, "{err}");
    let lin: Value = serde_json::from_str(&out).expect("JSON");
    let eig = |k: usize, part: usize| lin["eigenvalues"][k][part].as_f64().expect("a number");
    common::close(eig(0, 0), -1e5, 1e-9, "the fast mode");
    common::close(eig(1, 0), -1.0, 1e-9, "the slow mode");
    assert_eq!((eig(0, 1), eig(1, 1)), (0.0, 0.0), "overdamped");

    let dir = common::scratch("radau", "stiff");
    let common_args = ["--until", "2", "--sample-every", "0.25"];
    let (radau, rows) = simulate(
        &[&[stiff_model().as_str(), "--method", "radau5"][..], &common_args].concat(),
        &dir.join("radau"),
    );
    assert_eq!(radau["method"], "radau5");
    assert_eq!(
        (radau["rtol"].as_f64(), radau["atol"].as_f64()),
        (Some(1e-8), Some(1e-10))
    );
    assert_eq!(rows.len(), 9, "every 0.25 s from 0 to 2");
    for row in &rows {
        // Columns t, x, v; held to the tolerances, rtol 1e-8 of 0.1 m
        // (1.5e-11 off, at most).
        let (y, v) = analytic(row[0]);
        assert!(
            (row[1] - 1.0 - y).abs() < 1e-9,
            "x at {}: {} against {}",
            row[0],
            row[1] - 1.0,
            y
        );
        assert!((row[2] - v).abs() < 1e-9, "v at {}: {} against {v}", row[0], row[2]);
    }

    let (dopri, rows) = simulate(
        &[&[stiff_model().as_str(), "--method", "dopri5"][..], &common_args].concat(),
        &dir.join("dopri"),
    );
    let (y, _) = analytic(2.0);
    assert!(
        (rows[8][1] - 1.0 - y).abs() < 1e-8,
        "Dormand-Prince at 2 s: {}",
        rows[8][1] - 1.0
    );
    // Stability holds Dormand-Prince's steps near 3.3/1e5 s: 2 s in 60,501
    // of them (432,778 right-hand sides), where Radau's accuracy allows 81
    // (390), the 8 rows included.
    let steps = |s: &Value| s["steps"].as_u64().expect("steps");
    assert!(steps(&dopri) > 50_000, "{dopri}");
    assert!(steps(&radau) < 100, "{radau}");
    let rhs = |s: &Value| s["rhs_evaluations"].as_u64().expect("rhs");
    assert!(
        100 * rhs(&radau) < rhs(&dopri),
        "{} against {}",
        rhs(&radau),
        rhs(&dopri)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn radau_agrees_with_dormand_prince_on_the_double_pendulum_at_tight_tolerances() {
    let dir = common::scratch("radau", "pendulum");
    let model = format!("{}/models/double_pendulum.kane", env!("CARGO_MANIFEST_DIR"));
    let run = |method: &str| {
        let args = [
            model.as_str(),
            "--until",
            "3",
            "--set",
            "q1=1.2",
            "--set",
            "q2=-0.5",
            "--sample-every",
            "0.1",
            "--rtol",
            "1e-11",
            "--atol",
            "1e-13",
            "--method",
            method,
        ];
        simulate(&args, &dir.join(method))
    };
    let (radau, ours) = run("radau5");
    let (_, theirs) = run("dopri5");
    assert_eq!(ours.len(), 31);
    for (a, b) in ours.iter().zip(&theirs) {
        assert_eq!(a[0], b[0], "the same instants");
        for i in 1..=4 {
            // 2.4e-10 apart at most; at the default tolerances, 9.5e-8.
            assert!(
                (a[i] - b[i]).abs() < 1e-9,
                "column {i} at {}: {} against {}",
                a[0],
                a[i],
                b[i]
            );
        }
    }
    let drift = radau["energy"]["relative_drift"].as_f64().expect("drift");
    assert!(drift < 1e-9, "{radau}");
    let _ = std::fs::remove_dir_all(&dir);
}
