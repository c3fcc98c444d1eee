//! `knee calibrate`'s parts: a known reference strain is recovered from the
//! force it causes, the best strains are written into the tissue file with
//! its comments kept, and a calibration file that does not fit the knee is
//! refused with its key named.

use knee_models::extension::calibrate::{Calibration, CalibrationError, write_shifts};
use knee_models::extension::{Files, Knee};
use knee_models::params::calibration::CalibrationFile;
use knee_models::params::{TissueFile, load, parse, shipped};

fn knee() -> Knee {
    Knee::load(&Files::extension_defaults()).expect("the shipped files load")
}

/// A calibration of the PCL's anterolateral bundle against its force at 90°.
fn pcl_calibration(force: [f64; 2]) -> CalibrationFile {
    let text = format!(
        r#"
strain_pose = "reference"
[sweep]
from_deg = 90.0
to_deg = 90.0
step_deg = 10.0
[search]
max_iterations = 60
initial_step = 0.25
[[parameter]]
name = "PCL_AL"
bundles = ["PCL_AL"]
range = [-0.24, -0.0133]
source = "test"
[[target]]
name = "PCL at 90"
column = "lig_PCL_bw"
at_deg = 90.0
range = [{}, {}]
source = "test"
"#,
        force[0], force[1]
    );
    parse("pcl.toml", &text).expect("a valid calibration file")
}

#[test]
fn a_known_reference_strain_is_recovered_from_the_force_it_causes() {
    let knee = knee();
    let truth = -0.03;
    let probe = pcl_calibration([0.0, 10.0]);
    let v = Calibration::new(&knee, &probe, "probe")
        .unwrap()
        .evaluate(&[truth])
        .unwrap();
    let force = v.values[0].expect("the rest state at 90 degrees");
    let at_zero = Calibration::new(&knee, &probe, "probe")
        .unwrap()
        .evaluate(&[0.0])
        .unwrap();
    // The shift matters: the PCL is looser by a visible amount.
    assert!(at_zero.values[0].unwrap() - force > 0.02, "{at_zero:?} against {force}");

    let file = pcl_calibration([force - 1e-4, force + 1e-4]);
    let (best, log) = Calibration::new(&knee, &file, "pcl").unwrap().run().unwrap();
    assert!(best.cost == 0.0, "{best:?}");
    assert!(
        (best.shifts[0] - truth).abs() < 1e-3,
        "found {} for {truth}",
        best.shifts[0]
    );
    assert!(log.len() >= 3 && log.iter().all(|e| e.reached == 1));
}

#[test]
fn the_best_strains_are_written_with_the_files_comments() {
    let shipped = Files::extension_defaults().tissues;
    let dir = std::env::temp_dir().join(format!("knee-calibrate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("tissues.toml");
    std::fs::write(&path, shipped::read_to_string(&shipped).expect("reads")).expect("copies");
    write_shifts(&path, &[("ACL_AM".into(), 0.01), ("LPFL_inf".into(), -0.02)]).expect("writes");

    let before: TissueFile = load(&shipped).unwrap();
    let after: TissueFile = load(&path).unwrap();
    for (b, a) in before.ligament.iter().zip(&after.ligament) {
        let shift = match b.name.as_str() {
            "ACL_AM" => 0.01,
            "LPFL_inf" => -0.02,
            _ => 0.0,
        };
        assert!(
            (a.reference_strain - b.reference_strain - shift).abs() < 1e-6,
            "{}",
            b.name
        );
        for (sb, sa) in b.split.iter().flatten().zip(a.split.iter().flatten()) {
            assert!(
                (sa.reference_strain - sb.reference_strain - shift).abs() < 1e-6,
                "{}",
                b.name
            );
        }
    }
    let (old, new) = (
        shipped::read_to_string(&shipped).unwrap(),
        std::fs::read_to_string(&path).unwrap(),
    );
    for line in old.lines().filter(|l| l.trim_start().starts_with('#')) {
        assert!(new.contains(line), "comment lost: {line}");
    }
    assert_eq!(old.lines().count(), new.lines().count());
    let e = write_shifts(&path, &[("ACL_XX".into(), 0.01)]).expect_err("no such bundle");
    assert!(e.to_string().contains("ACL_XX"), "{e}");
}

#[test]
fn a_calibration_that_does_not_fit_the_knee_is_refused() {
    let knee = knee();
    let mut file = pcl_calibration([0.0, 1.0]);
    file.parameter[0].bundles = vec!["PCL_XX".into()];
    let e = Calibration::new(&knee, &file, "c.toml").err().expect("unknown bundle");
    assert!(
        matches!(&e, CalibrationError::Mismatch { .. }) && e.to_string().contains("PCL_XX"),
        "{e}"
    );

    let mut file = pcl_calibration([0.0, 1.0]);
    file.target[0].column = "lig_XYZ_bw".into();
    let e = Calibration::new(&knee, &file, "c.toml").err().expect("unknown column");
    assert!(e.to_string().contains("target[0].column"), "{e}");

    let mut file = pcl_calibration([0.0, 1.0]);
    file.strain_pose = knee_models::params::tissues::StrainPose::Start;
    let e = Calibration::new(&knee, &file, "c.toml").err().expect("another pose");
    assert!(e.to_string().contains("strain_pose"), "{e}");

    // A target read two ways is refused on load, with its line.
    let text = std::fs::read_to_string(knee_models::params::data_dir().join("calibration/extension.toml")).unwrap();
    let bad = text.replacen("at_deg = 0.0\n", "at_deg = 0.0\nover = \"max\"\n", 1);
    let e = parse::<CalibrationFile>("bad.toml", &bad).expect_err("two ways");
    let shown = e.to_string();
    assert!(
        shown.contains("bad.toml") && shown.contains("target[0]") && shown.contains("exactly one"),
        "{shown}"
    );
}

#[test]
fn the_shipped_calibration_fits_the_shipped_knee() {
    let knee = knee();
    let file: CalibrationFile = load(knee_models::params::data_dir().join("calibration/extension.toml")).unwrap();
    let c = Calibration::new(&knee, &file, "extension.toml").expect("fits");
    assert_eq!(c.names().len(), file.parameter.len());
}
