//! A `knee` command stopped part way: Ctrl-C ends a run with the rows it
//! reached, put in place and marked interrupted; a kill leaves the earlier
//! result whole, and the next run clears the killed one's hidden folder.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use knee_models::params::data_dir;

/// Guards against a hang, far beyond what any step here takes.
const PATIENCE: Duration = Duration::from_secs(300);

/// An empty scratch folder for test `name`, and the output folder `out` in it.
fn scratch(name: &str, out: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("knee-interrupt-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join(out);
    (dir, out)
}

fn knee(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_knee"));
    c.args(args).stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

/// The shipped extension's simulation file ending at 89°: a run of 22 ms.
fn short_simulation(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(data_dir().join("simulation/extension.toml")).unwrap();
    assert!(text.contains("end_flexion_deg = 0.0"));
    let path = dir.join("short.toml");
    std::fs::write(
        &path,
        text.replacen("end_flexion_deg = 0.0", "end_flexion_deg = 89.0", 1),
    )
    .unwrap();
    path
}

/// The rows (lines less the header) of the first file `file` in a hidden
/// folder or file beside or in `place` whose name starts with `prefix`.
fn hidden_rows(place: &Path, prefix: &str, file: Option<&str>) -> usize {
    let Ok(entries) = std::fs::read_dir(place) else {
        return 0;
    };
    entries
        .flatten()
        .filter(|e| e.file_name().to_str().is_some_and(|n| n.starts_with(prefix)))
        .map(|e| match file {
            Some(f) => e.path().join(f),
            None => e.path(),
        })
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .map(|t| t.lines().count().saturating_sub(1))
        .max()
        .unwrap_or(0)
}

/// Waits until `ready` holds, failing the test if `child` ends first or
/// it takes longer than [`PATIENCE`].
fn wait_until(child: &mut Child, what: &str, mut ready: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ready() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the command ended ({status}) before {what}");
        }
        if start.elapsed() > PATIENCE {
            let _ = child.kill();
            panic!("no {what} within {PATIENCE:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Waits for `child` to end, killing it after [`PATIENCE`].
fn finish(mut child: Child) -> (ExitStatus, String) {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut stderr = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
            return (status, stderr);
        }
        if start.elapsed() > PATIENCE {
            let _ = child.kill();
            panic!("the command did not end within {PATIENCE:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn signal(child: &Child, name: &str) {
    let sent = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
}

fn hidden_beside(dir: &Path) -> Vec<String> {
    let prefix = format!(".{}.", dir.file_name().unwrap().to_str().unwrap());
    std::fs::read_dir(dir.parent().unwrap())
        .unwrap()
        .flatten()
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n.starts_with(&prefix))
        .collect()
}

/// Nothing of a run into `dir` is left beside it.
fn assert_cleared(dir: &Path) {
    let left = hidden_beside(dir);
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn ctrl_c_ends_a_run_with_its_rows_put_in_place_and_marked_interrupted() {
    let (root, out) = scratch("sigint", "run");
    let mut child = knee(&["simulate", "extension", "--quiet", "--out", out.to_str().unwrap()])
        .spawn()
        .unwrap();
    wait_until(&mut child, "40 rows", || {
        hidden_rows(&root, ".run.partial-", Some("timeseries.csv")) >= 40
    });
    signal(&child, "INT");
    let (status, stderr) = finish(child);
    assert_eq!(status.code(), Some(130), "{stderr}");
    assert!(
        stderr.contains("interrupted") && !stderr.contains("panicked"),
        "{stderr}"
    );

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["interrupted"], true, "{summary}");
    assert_eq!(summary["completed"], false, "{summary}");
    let failure = summary["failure"].as_str().unwrap();
    assert!(failure.starts_with("interrupted at t = "), "{failure}");
    let rows = std::fs::read_to_string(out.join("timeseries.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert!(rows >= 40, "{rows} rows");
    assert_eq!(summary["samples"], rows, "{summary}");
    assert_cleared(&out);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_killed_run_leaves_the_old_result_whole_and_the_next_run_clears_its_folder() {
    let (root, out) = scratch("sigkill", "run");
    let short = short_simulation(&root);
    let (o, s) = (out.to_str().unwrap(), short.to_str().unwrap());
    let complete = || {
        let (status, stderr) = finish(
            knee(&["simulate", "extension", "--quiet", "--simulation", s, "--out", o])
                .spawn()
                .unwrap(),
        );
        assert!(status.success(), "{stderr}");
    };
    complete();
    let read = |name: &str| std::fs::read(out.join(name)).unwrap();
    let old = (read("summary.json"), read("timeseries.csv"));

    let mut child = knee(&["simulate", "extension", "--quiet", "--out", o]).spawn().unwrap();
    wait_until(&mut child, "40 rows", || {
        hidden_rows(&root, ".run.partial-", Some("timeseries.csv")) >= 40
    });
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        old == (read("summary.json"), read("timeseries.csv")),
        "the old result changed"
    );
    let left = hidden_beside(&out);
    assert_eq!(left.len(), 1, "{left:?}");
    assert!(root.join(&left[0]).join("run.lock").exists());

    complete();
    assert_cleared(&out);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_killed_sweep_leaves_the_old_table_whole() {
    let (root, out) = scratch("statics", "statics");
    let o = out.to_str().unwrap();
    let (status, stderr) = finish(
        knee(&["statics", "--from", "90", "--to", "88", "--out", o])
            .spawn()
            .unwrap(),
    );
    assert!(status.success(), "{stderr}");
    let old = std::fs::read(out.join("statics.csv")).unwrap();

    let mut child = knee(&["statics", "--from", "90", "--to", "0", "--step", "1", "--out", o])
        .spawn()
        .unwrap();
    wait_until(&mut child, "four rows", || {
        hidden_rows(&out, ".statics.csv.", None) >= 4
    });
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        std::fs::read(out.join("statics.csv")).unwrap() == old,
        "the old table changed"
    );
    std::fs::remove_dir_all(&root).unwrap();
}
