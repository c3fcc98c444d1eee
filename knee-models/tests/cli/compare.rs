//! `knee compare`: runs read back from their folders and overlaid, one
//! figure per quantity, with each design's published values; the shipped
//! reference values load and each names a column a run writes.

use std::path::{Path, PathBuf};

use knee_models::extension::compare::{CompareError, compare, read_run};
use knee_models::extension::figures::{design_name, reference_file};
use knee_models::extension::record::FIXED_COLUMNS;
use knee_models::params::reference::ReferenceFile;
use knee_models::params::simulation::Activity;
use knee_models::params::{load, parse, shipped};
use knee_models::report::Timeseries;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("knee-compare-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A run's folder as `knee simulate` leaves it, with a quadriceps force of
/// `scale` times the flexion's cosine.
fn fake_run(dir: &Path, design: &str, implant: &str, scale: f64) {
    let mut t = Timeseries::create(dir, ["time_s", "flexion_deg", "quad_total_bw", "lig_ACL_bw"]).unwrap();
    for k in 0..=90 {
        let f = 90.0 - k as f64;
        t.push(&[k as f64 * 0.02, f, scale * f.to_radians().cos(), 0.01 * k as f64])
            .unwrap();
    }
    t.flush().unwrap();
    let summary = format!(r#"{{"design": "{design}", "files": {{"implant": "data/implants/{implant}.toml"}}}}"#);
    std::fs::write(dir.join("summary.json"), summary).unwrap();
}

#[test]
fn two_runs_are_overlaid_with_their_designs_reference_values() {
    let root = scratch("two");
    let (a, b, out) = (root.join("a"), root.join("b"), root.join("out"));
    fake_run(&a, "Normal knee", "normal", 1.0);
    fake_run(&b, "Medial Pivot", "medial_pivot", 0.85);
    let run = read_run(&a).unwrap();
    assert_eq!(
        (run.label.as_str(), run.design.as_str(), run.table.len()),
        ("Normal knee", "normal", 91)
    );

    let written = compare(&[a, b], &out).unwrap();
    assert_eq!(written, ["quad_total_bw", "lig_ACL_bw"]);
    let svg = std::fs::read_to_string(out.join("quad_total_bw.svg")).unwrap();
    for text in [
        "Normal knee",
        "Medial Pivot",
        "seed model: Normal knee",
        "seed model: Medial Pivot",
    ] {
        assert!(svg.contains(text), "{text}");
    }
    // The Medial Pivot has no ACL, so only the normal knee's value is there.
    let acl = std::fs::read_to_string(out.join("lig_ACL_bw.svg")).unwrap();
    assert!(acl.contains("seed model: Normal knee") && !acl.contains("seed model: Medial Pivot"));
    assert!(out.join("quad_total_bw.png").exists());
}

#[test]
fn runs_of_one_design_are_told_apart_by_their_folders() {
    let root = scratch("same");
    let (a, b) = (root.join("slow"), root.join("fast"));
    fake_run(&a, "Normal knee", "normal", 1.0);
    fake_run(&b, "Normal knee", "normal", 0.9);
    compare(&[a.clone(), b], &root.join("out")).unwrap();
    let svg = std::fs::read_to_string(root.join("out/quad_total_bw.svg")).unwrap();
    assert!(svg.contains(&format!("Normal knee ({})", a.display())), "{svg}");
}

#[test]
fn a_folder_without_a_run_is_named() {
    let root = scratch("missing");
    std::fs::create_dir_all(&root).unwrap();
    let e = compare(std::slice::from_ref(&root), &root.join("out")).unwrap_err();
    assert!(matches!(e, CompareError::Summary { .. }));
    assert!(e.to_string().contains("summary.json"), "{e}");
    assert!(matches!(compare(&[], &root), Err(CompareError::NoRuns)));
}

#[test]
fn every_shipped_reference_value_is_of_a_design_and_a_column_a_run_has() {
    let extension: ReferenceFile = load(reference_file(Activity::Extension)).unwrap();
    let bend: ReferenceFile = load(reference_file(Activity::DeepKneeBend)).unwrap();
    assert!(extension.value.len() >= 30 && bend.value.len() >= 100);
    let groups = ["PT_lateral", "PT_medial", "MCL", "LCL", "ACL", "PCL", "MPFL", "LPFL"];
    for v in extension.value.iter().chain(&bend.value) {
        let implant = knee_models::extension::Files::implant_path(&v.design);
        assert!(shipped::exists(&implant), "{}: no design {}", v.source, v.design);
        assert_eq!(design_name(&implant), v.design);
        let known =
            FIXED_COLUMNS.contains(&v.column.as_str()) || groups.iter().any(|g| v.column == format!("lig_{g}_bw"));
        assert!(known, "{}: no column {}", v.source, v.column);
        assert!(v.source.contains("seed") || v.source.contains("KD"), "{}", v.source);
    }
    let bad = "[[value]]\ndesign = \"normal\"\ncolumn = \"quad_total_bw\"\nvalue = 1.0\nrange = [0.5, 1.5]\nkind = \"in_vivo\"\nsource = \"x\"\n";
    let e = parse::<ReferenceFile>("ref.toml", bad).unwrap_err().to_string();
    assert!(
        e.contains("ref.toml") && e.contains("value[0]") && e.contains("exactly one"),
        "{e}"
    );
}
