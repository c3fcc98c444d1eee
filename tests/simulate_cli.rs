//! `kane simulate`: the run folder's files and what they hold, stop
//! conditions, the errors of bad options and bad files, and a diverging
//! run that keeps its rows and says when it failed.

mod common;

use common::{kane, states};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn model(name: &str) -> String {
    format!("{}/models/{name}.kane", env!("CARGO_MANIFEST_DIR"))
}

/// A fresh scratch folder for one test.
fn scratch(test: &str) -> PathBuf {
    common::scratch("simulate", test)
}

fn summary(run: &Path) -> Value {
    let text = std::fs::read_to_string(run.join("summary.json")).expect("summary.json");
    serde_json::from_str(&text).expect("JSON")
}

#[test]
fn a_run_writes_its_states_summary_and_figures() {
    let dir = scratch("files");
    let run = dir.join("dp");
    let (code, out, err) = kane(&[
        "simulate",
        &model("double_pendulum"),
        "--until",
        "2",
        "--set",
        "q1=1.2",
        "--set",
        "q2=-0.5",
        "--sample-every",
        "0.1",
        "-o",
        run.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("ran to t = 2"), "{out}");
    let (header, rows) = states(&run);
    assert_eq!(
        header,
        [
            "t", "q1", "q2", "u1", "u2", "energy", "tip.x", "tip.y", "tip.z", "T", "V"
        ]
    );
    assert_eq!(rows.len(), 21, "every 0.1 s from 0 to 2");
    assert_eq!((rows[0][0], rows[0][1], rows[0][2], rows[0][3]), (0.0, 1.2, -0.5, 0.0));
    for (k, row) in rows.iter().enumerate() {
        assert!((row[0] - 0.1 * k as f64).abs() < 1e-12, "row {k} at {}", row[0]);
        // The tip is where the angles put it: l1 = l2 = 1.
        let (x, y) = (row[1].sin() + row[2].sin(), -row[1].cos() - row[2].cos());
        assert!((row[6] - x).abs() < 1e-12 && (row[7] - y).abs() < 1e-12, "row {k}");
        // And the energy output stays what it was.
        assert!(
            (row[5] - rows[0][5]).abs() < 1e-6 * rows[0][5].abs(),
            "row {k}: {}",
            row[5]
        );
    }
    let s = summary(&run);
    assert_eq!(s["completed"], true);
    assert_eq!(s["method"], "dopri5");
    assert_eq!(s["final_time"], 2.0);
    assert_eq!(s["rows"], 21);
    assert!(s["steps"].as_u64().expect("steps") > 20, "{s}");
    assert!(s["rhs_evaluations"].as_u64().expect("rhs") >= 6 * s["steps"].as_u64().expect("steps"));
    assert_eq!(s["energy"]["source"], "output energy");
    assert!(s["energy"]["relative_drift"].as_f64().expect("drift") < 1e-7, "{s}");
    assert!(s.get("max_constraint_residuals").is_none(), "no constraints");
    for stem in ["coordinates", "speeds", "outputs"] {
        let svg = std::fs::read_to_string(run.join(format!("{stem}.svg"))).expect(stem);
        assert!(svg.starts_with("<svg") && svg.contains("<text"), "{stem}.svg");
        let png = std::fs::read(run.join(format!("{stem}.png"))).expect(stem);
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png is a PNG");
        // IHDR: width and height, big-endian, after the chunk's length and type.
        let size = |at: usize| u32::from_be_bytes(png[at..at + 4].try_into().expect("4 bytes"));
        assert_eq!(
            (&png[12..16], size(16), size(20)),
            (&b"IHDR"[..], 960, 540),
            "{stem}.png"
        );
        // A blank 960 x 540 PNG compresses to well under 10 kB; curves, labels and a legend do not.
        assert!(png.len() > 10_000, "{stem}.png is {} bytes", png.len());
    }
    assert!(!run.join("multipliers.svg").exists(), "no multipliers, no figure");
    assert!(!run.join("multipliers.png").exists(), "no multipliers, no figure");
    // A second run replaces the first whole, and leaves no hidden folder.
    let (code, _, err) = kane(&[
        "simulate",
        &model("double_pendulum"),
        "--until",
        "1",
        "--sample-every",
        "0.5",
        "-o",
        run.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(states(&run).1.len(), 3);
    let left: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(left, ["dp"], "{left:?}");
}

#[test]
fn the_rolling_disk_keeps_its_constraints_and_reports_its_multipliers() {
    let dir = scratch("disk");
    let run = dir.join("disk");
    let (code, _, err) = kane(&[
        "simulate",
        &model("rolling_disk"),
        "--until",
        "2",
        "--set",
        "lean=0.3",
        "--set",
        "yaw_rate=0.4",
        "--set",
        "spin_rate=5",
        "--method",
        "rk4",
        "--step",
        "1e-3",
        "-o",
        run.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 0, "{err}");
    let s = summary(&run);
    assert_eq!((s["method"].as_str(), s["step"].as_f64()), (Some("rk4"), Some(1e-3)));
    assert_eq!(s["steps"], 2000);
    let residuals = &s["max_constraint_residuals"];
    assert!(residuals["position"].as_f64().expect("position") < 1e-9, "{s}");
    assert!(residuals["velocity"].as_f64().expect("velocity") < 1e-9, "{s}");
    // Rolling without slip does no work: the disk conserves T + V.
    assert_eq!(s["energy"]["source"], "kinetic plus potential (gravity and springs)");
    assert!(s["energy"]["relative_drift"].as_f64().expect("drift") < 1e-8, "{s}");
    let (header, rows) = states(&run);
    let normal = header.iter().position(|h| h == "normal").expect("a normal column");
    assert!(header.iter().any(|h| h == "friction_x") && header.iter().any(|h| h == "friction_y"));
    assert!(rows.iter().all(|r| r[normal] > 0.0), "the ground pushes up");
    assert!(run.join("multipliers.svg").exists() && run.join("multipliers.png").exists());
}

#[test]
fn a_stop_condition_ends_the_run_where_it_is_met() {
    let dir = scratch("stop");
    let run = dir.join("p");
    let (code, out, err) = kane(&[
        "simulate",
        &model("pendulum"),
        "--until",
        "10",
        "--set",
        "q=0.5",
        "--stop-when",
        "q<0",
        "--json",
        "--rtol",
        "1e-12",
        "--atol",
        "1e-12",
        "-o",
        run.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 0, "{err}");
    let s: Value = serde_json::from_str(&out).expect("--json prints the summary");
    assert_eq!(s, summary(&run));
    assert_eq!(s["stopped_by"], "q<0");
    // A quarter of the exact period 4 K(sin(q0/2)) √(l/g); K by the AGM.
    let (mut a, mut b) = (1.0f64, (1.0 - 0.25f64.sin().powi(2)).sqrt());
    for _ in 0..10 {
        (a, b) = ((a + b) / 2.0, (a * b).sqrt());
    }
    let quarter = std::f64::consts::PI / (2.0 * a) / 9.81f64.sqrt();
    let t = s["final_time"].as_f64().expect("time");
    assert!((t - quarter).abs() < 1e-9, "{t} vs {quarter}");
    let rows = states(&run).1;
    assert_eq!(rows.last().expect("rows")[0], t, "the stopping state is the last row");
    assert!(rows.last().expect("rows")[1].abs() < 1e-9);
}

#[test]
fn bad_options_are_usage_errors_that_name_the_option() {
    let dir = scratch("usage");
    let out = dir.join("never");
    let o = out.to_str().expect("utf-8");
    let p = model("pendulum");
    let cases: [(&[&str], &str); 7] = [
        (&["--set", "qq=1"], "`qq` is not a constant, coordinate, speed or input"),
        (&["--set", "q=fast"], "`fast` is not a number"),
        (&["--set", "Q=1"], "did you mean `q`?"),
        (&["--stop-when", "height=0"], "expected NAME<VALUE or NAME>VALUE"),
        (
            &["--stop-when", "hieght<0"],
            "`hieght` is not a coordinate, speed, multiplier or scalar output",
        ),
        (&["--sample-every=-1"], "--sample-every must be a positive number"),
        (&["--rtol", "0"], "--rtol must be a positive number"),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["simulate", p.as_str(), "--until", "1", "-o", o];
        args.extend_from_slice(extra);
        let (code, _, err) = kane(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(expected), "{extra:?}: {err}");
    }
    assert!(!out.exists(), "a usage error writes nothing");
    let (code, _, err) = kane(&["simulate", &p, "--until", "inf", "-o", o]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--until must be a positive number"), "{err}");
    // A folder that is not a run's is never replaced.
    std::fs::create_dir_all(&out).expect("dir");
    std::fs::write(out.join("notes.txt"), "mine").expect("write");
    let (code, _, err) = kane(&["simulate", &p, "--until", "1", "-o", o]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is not a run folder"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).expect("kept"), "mine");
}

#[test]
fn a_bad_model_file_is_reported_at_file_line_col() {
    let dir = scratch("bad");
    let file = dir.join("bad.kane");
    std::fs::write(
        &file,
        "model bad\nnewtonian N\ncoordinate q\nspeed u\nframe A = rotate(N, z, qq)\n",
    )
    .expect("write");
    let run = dir.join("run");
    let (code, _, err) = kane(&[
        "simulate",
        file.to_str().expect("utf-8"),
        "--until",
        "1",
        "-o",
        run.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("bad.kane:5:24"), "{err}");
    assert!(!run.exists());
    // External functions are the host's code: refused at their declaration.
    let (code, _, err) = kane(&[
        "simulate",
        &model("planar_knee"),
        "--until",
        "1",
        "-o",
        run.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("planar_knee.kane:") && err.contains("cannot run external function"),
        "{err}"
    );
    assert!(!run.exists());
    let (code, _, err) = kane(&["simulate", "/no/such/model.kane", "--until", "1"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read /no/such/model.kane"), "{err}");
}

#[test]
fn a_diverging_run_keeps_its_rows_and_says_when_it_failed() {
    // x'' = x² from x = v = 1 runs away to infinity in finite time, at
    // t = ∫₁^∞ dx / √(1/3 + 2x³/3) = 2.3759 (energy v²/2 - x³/3 = 1/6):
    // the step size collapses there.
    let dir = scratch("diverge");
    let file = dir.join("runaway.kane");
    std::fs::write(
        &file,
        "model runaway\nnewtonian N\ncoordinate x\nspeed v\npoint P = No + x*N.x\nparticle P mass 1\n\
         force on P = x^2*N.x\ninitial x = 1\ninitial v = 1\n",
    )
    .expect("write");
    let run = dir.join("run");
    let (code, out, err) = kane(&[
        "simulate",
        file.to_str().expect("utf-8"),
        "--until",
        "5",
        "--sample-every",
        "0.05",
        "-o",
        run.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("the run failed at t = 2.3") && err.contains("diverged"),
        "{err}"
    );
    let s = summary(&run);
    assert_eq!(s["completed"], false);
    let failure = &s["failure"];
    let t = failure["time"].as_f64().expect("time");
    assert!((t - 2.3759).abs() < 1e-3, "{s}");
    assert!(failure["reason"].as_str().expect("reason").contains("diverged"), "{s}");
    assert!(failure["state"]["x"].as_f64().expect("x") > 100.0, "{s}");
    let rows = states(&run).1;
    assert!(rows.len() > 20, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r[1].is_finite()) && rows.last().expect("rows")[0] <= t);
    // The force is not a spring: no energy is watched, and the summary says why.
    assert!(
        s["energy"]["not_watched"].as_str().expect("why").contains("forces"),
        "{s}"
    );
}

#[test]
fn a_run_past_its_step_budget_fails_with_its_rows_kept() {
    let dir = scratch("budget");
    let run = dir.join("run");
    let (code, _, err) = kane(&[
        "simulate",
        &model("pendulum"),
        "--until",
        "10",
        "--set",
        "q=1",
        "--method",
        "rk4",
        "--step",
        "0.01",
        "--sample-every",
        "0.01",
        "--max-steps",
        "25",
        "-o",
        run.to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("the run failed at t = 0.25") && err.contains("--max-steps"),
        "{err}"
    );
    let s = summary(&run);
    assert_eq!((s["completed"].as_bool(), s["steps"].as_u64()), (Some(false), Some(25)));
    assert_eq!(s["failure"]["time"], 0.25);
    let rows = states(&run).1;
    assert_eq!(rows.len(), 26, "from 0 to 0.25 s");
    let last = rows.last().expect("rows");
    assert_eq!(s["failure"]["state"]["q"].as_f64(), Some(last[1]));
}
