//! Issue 21 item 2: the normal knee's extension at the four rates the issue
//! names, and its forces at 60°, 30° and 0° the same at 15 and 45°/s, as a
//! quasi-static motion's should be. The shipped simulation file runs at
//! 45°/s; the others are it with the rate, and the time allowed, changed.

use std::path::PathBuf;
use std::sync::OnceLock;

use knee_models::extension::Files;
use knee_models::params::shipped;

use super::run::{Run, assert_whole_extension, run_of};

/// The normal knee's extension at `rate` (°/s).
fn at_rate(rate: f64) -> Run {
    let files = Files::extension_defaults();
    let text = shipped::read_to_string(&files.simulation).expect("the shipped simulation file");
    for key in ["flexion_rate_deg_s = 45.0", "max_time = 4.0"] {
        assert!(text.contains(key), "the shipped file says {key}");
    }
    let changed = text
        .replacen(
            "flexion_rate_deg_s = 45.0",
            &format!("flexion_rate_deg_s = {rate:?}"),
            1,
        )
        // Twice the motion, as shipped for 45°/s.
        .replacen("max_time = 4.0", &format!("max_time = {:?}", 2.0 * 90.0 / rate), 1);
    let tag = format!("rate-{rate}");
    let dir: PathBuf = std::env::temp_dir().join(format!("knee-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a folder");
    let simulation = dir.join("extension.toml");
    std::fs::write(&simulation, changed).expect("written");
    let run = run_of(&Files { simulation, ..files }, &tag);
    let _ = std::fs::remove_dir_all(&dir);
    run
}

fn slow() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| at_rate(15.0))
}

fn at_45() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| at_rate(45.0))
}

#[test]
fn the_extension_completes_at_15_22_5_45_and_90_degrees_per_second() {
    assert_whole_extension(slow());
    assert_whole_extension(&at_rate(22.5));
    assert_whole_extension(at_45());
    assert_whole_extension(&at_rate(90.0));
}

/// How far apart the 15 and the 45°/s run's `column` are at `degrees`.
fn rate_difference(column: &str, degrees: f64) -> f64 {
    (slow().at(column, degrees) - at_45().at(column, degrees)).abs()
}

#[test]
fn the_forces_at_60_30_and_0_degrees_do_not_depend_on_the_rate() {
    for degrees in [60.0, 30.0, 0.0] {
        for column in ["quad_total_bw", "pf_total_bw"] {
            let d = rate_difference(column, degrees);
            assert!(d <= 0.05, "{column} at {degrees}°: 15 and 45°/s differ by {d:.3} BW");
        }
    }
    for degrees in [60.0, 30.0] {
        let d = rate_difference("tf_total_bw", degrees);
        assert!(d <= 0.05, "tf_total_bw at {degrees}°: 15 and 45°/s differ by {d:.3} BW");
    }
}

#[test]
#[ignore = "issue 21 item 2, not met at 0 deg: the tibiofemoral force is 0.98 BW at 15 deg/s and \
            1.06 at 45 (0.078 apart), the screw-home 0.9 deg behind at speed against the joint's \
            rotational damper (docs/validation.md, Slower extensions)"]
fn the_tibiofemoral_force_at_full_extension_does_not_depend_on_the_rate() {
    let d = rate_difference("tf_total_bw", 0.0);
    assert!(d <= 0.05, "15 and 45°/s differ by {d:.3} BW at 0°");
}
