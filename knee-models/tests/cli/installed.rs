//! The `knee` command carries its shipped files: a copy of it run from an
//! empty folder, far from the source tree, finds its designs and parameter
//! files, and `--data DIR` reads another folder in their place, errors
//! naming the file where it is.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use knee_models::params::data_dir;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("knee-installed-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A copy of the built `knee` in a folder of its own.
fn installed(root: &Path) -> PathBuf {
    let bin = root.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let copy = bin.join("knee");
    std::fs::copy(env!("CARGO_BIN_EXE_knee"), &copy).unwrap();
    copy
}

/// Runs `knee` from the folder `cwd`.
fn run(knee: &Path, cwd: &Path, args: &[&str]) -> Output {
    // A child another test thread forks while `installed` has its copy open
    // for writing holds that file until the child execs, and for that
    // instant the kernel refuses to run the copy (ETXTBSY).
    const TEXT_FILE_BUSY: i32 = 26;
    for _ in 0..100 {
        match Command::new(knee).args(args).current_dir(cwd).output() {
            Err(e) if e.raw_os_error() == Some(TEXT_FILE_BUSY) => std::thread::sleep(Duration::from_millis(10)),
            other => return other.unwrap(),
        }
    }
    panic!("{} stayed busy for a second", knee.display())
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_tree(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

#[test]
fn a_copied_knee_run_from_an_empty_folder_finds_its_shipped_files() {
    let root = scratch("copy");
    let knee = installed(&root);
    let cwd = root.join("work");
    std::fs::create_dir_all(&cwd).unwrap();

    let list = run(&knee, &cwd, &["implant", "list"]);
    assert!(list.status.success(), "{}", stderr(&list));
    let listed = String::from_utf8_lossy(&list.stdout);
    for design in ["normal", "medial_pivot", "nkii_cpe"] {
        assert!(listed.lines().any(|l| l.starts_with(design)), "{listed}");
    }

    let statics = run(
        &knee,
        &cwd,
        &["statics", "--from", "90", "--to", "88", "--implant", "medial_pivot"],
    );
    assert!(statics.status.success(), "{}", stderr(&statics));
    let table = std::fs::read_to_string(cwd.join("statics-out/statics.csv")).unwrap();
    assert_eq!(table.lines().count(), 3, "{table}");

    let unknown = run(&knee, &cwd, &["statics", "--implant", "no_such_design"]);
    assert!(
        stderr(&unknown).contains("medial_pivot"),
        "the shipped designs are listed: {}",
        stderr(&unknown)
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_carried_file_is_named_by_its_path_under_data() {
    let root = scratch("named");
    let knee = installed(&root);
    let o = run(
        &knee,
        &root,
        &["statics", "--simulation", "<embedded>/simulation/walking.toml"],
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("<embedded>/simulation/walking.toml") && !stderr(&o).contains("panicked"),
        "{}",
        stderr(&o)
    );
    let help = run(&knee, &root, &["statics", "--help"]);
    assert!(
        String::from_utf8_lossy(&help.stdout).contains("<embedded>/subjects/normal.toml"),
        "the defaults are the carried files"
    );
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn data_reads_another_folder_and_its_errors_name_the_file_there() {
    let root = scratch("data");
    let knee = installed(&root);
    let data = root.join("mydata");
    copy_tree(&data_dir(), &data);
    let sim = data.join("simulation/extension.toml");
    let text = std::fs::read_to_string(&sim).unwrap();
    std::fs::write(&sim, text.replacen("sample_every = 1e-3", "sample_every = -1e-3", 1)).unwrap();
    let line = text[..text.find("sample_every = 1e-3").unwrap()].matches('\n').count() + 1;

    let o = run(
        &knee,
        &root,
        &["--data", "mydata", "statics", "--from", "90", "--to", "88"],
    );
    assert!(!o.status.success());
    let shown = stderr(&o);
    assert!(
        shown.contains(&format!("mydata/simulation/extension.toml:{line}:")) && shown.contains("sample_every"),
        "{shown}"
    );

    // Messages from assembling the knee name the files read, not the carried ones.
    std::fs::write(&sim, &text).unwrap();
    let implant = data.join("implants/normal.toml");
    let design = std::fs::read_to_string(&implant).unwrap();
    std::fs::write(
        &implant,
        design.replacen("removed_ligaments = []", "removed_ligaments = [\"NOPE\"]", 1),
    )
    .unwrap();
    let o = run(
        &knee,
        &root,
        &["--data", "mydata", "statics", "--from", "90", "--to", "88"],
    );
    let shown = stderr(&o);
    assert!(
        !o.status.success()
            && shown.contains("mydata/implants/normal.toml: design.removed_ligaments names `NOPE`")
            && shown.contains("mydata/tissues/normal.toml")
            && !shown.contains("<embedded>"),
        "{shown}"
    );

    let empty = root.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = run(&knee, &root, &["--data", "empty", "implant", "list"]);
    assert!(
        !o.status.success() && stderr(&o).contains("empty/implants"),
        "{}",
        stderr(&o)
    );
    let o = run(&knee, &root, &["--data", "nowhere", "implant", "list"]);
    assert!(
        !o.status.success() && stderr(&o).contains("--data nowhere"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&root).unwrap();
}
