//! The seed's velocity-level contacts (`models/extension_normal_angle.kane`):
//! their normals are the surfaces' unit normals, they move the leg as the
//! gap contacts do, and integrated without projection they drift off the
//! surfaces by an amount that falls with the step as the integrator's order.

use kane_runtime::Dynamics;
use knee_models::extension::drift::{ContactForm, NormalAngleLeg, Stepping, measure};
use knee_models::extension::run::{contacts, start};
use knee_models::extension::{Files, Knee, Leg, constrain_speeds};
use knee_models::model::extension::{Host as GapHost, NQ};
use knee_models::model::extension_normal_angle::Host as NormalHost;
use knee_models::params::shipped;

fn normal_knee() -> Knee {
    Knee::load(&Files::extension_defaults()).expect("the shipped files load")
}

/// Checks that `normal` at `p` (its value and gradient) is the unit
/// gradient of the gap whose gradient is `gap` and that its first partials
/// are its central differences.
fn check_normal(
    normal: impl Fn([f64; 3]) -> ([f64; 3], [[f64; 3]; 3]),
    gap: impl Fn([f64; 3]) -> [f64; 3],
    p: [f64; 3],
) {
    let (n, partials) = normal(p);
    let grad = gap(p);
    let length = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
    for i in 0..3 {
        assert!((n[i] - grad[i] / length).abs() < 1e-14, "{n:?} against {grad:?}");
    }
    let e = 1e-6;
    for (j, d) in partials.iter().enumerate() {
        let shifted = |s: f64| {
            let mut q = p;
            q[j] += s;
            normal(q).0
        };
        let (plus, minus) = (shifted(e), shifted(-e));
        for i in 0..3 {
            let fd = (plus[i] - minus[i]) / (2.0 * e);
            assert!(
                (d[i] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "∂n{i}/∂x{j}: {} against {fd}",
                d[i]
            );
        }
    }
}

#[test]
fn the_normals_are_the_unit_gap_gradients_and_their_partials_are_theirs() {
    let h = normal_knee().host;
    // Where a medial condyle's centre stands (a sphere's radius above the
    // plateau, scaled), and near the medial facet at mid-flexion.
    check_normal(
        |p| {
            let j = h.tibia_medial_normal(p[0], p[1], p[2]);
            (j.value, j.gradient)
        },
        |p| h.tibia_medial_gap(p[0], p[1], p[2]).gradient,
        [-0.004, -0.004, -0.0213],
    );
    check_normal(
        |p| {
            let j = h.trochlea_medial_normal(p[0], p[1], p[2]);
            (j.value, j.gradient)
        },
        |p| h.trochlea_medial_gap(p[0], p[1], p[2]).gradient,
        [0.03, 0.0, -0.015],
    );
}

/// The normal knee without its joints' dampers, which only the gap model
/// has (the seed's model had none), so that the two differ in their
/// contacts alone.
fn undamped_knee() -> Knee {
    let files = Files::extension_defaults();
    let src = shipped::read_to_string(&files.subject).expect("reads");
    let mut undamped = src.clone();
    for key in [
        "tibiofemoral_flexion",
        "tibiofemoral_rotation",
        "tibiofemoral_translation",
        "patellofemoral_rotation",
        "patellofemoral_translation",
    ] {
        let line = src
            .lines()
            .find(|l| l.starts_with(&format!("{key} = ")))
            .unwrap_or_else(|| panic!("the shipped subject's {key}"));
        let comment = line.find('#').map_or("", |i| &line[i..]);
        undamped = undamped.replacen(line, &format!("{key} = 0.0 {comment}"), 1);
    }
    let dir = std::env::temp_dir().join(format!("knee-undamped-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let subject = dir.join("subject.toml");
    std::fs::write(&subject, undamped).expect("writes");
    let knee = Knee::load(&Files { subject, ..files }).expect("loads");
    let _ = std::fs::remove_dir_all(&dir);
    knee
}

#[test]
fn at_a_consistent_start_both_contact_forms_move_the_leg_alike() {
    let knee = undamped_knee();
    let s = start(&knee).expect("the normal knee starts");
    let mut x = s.x;
    x[NQ] = -0.5;
    constrain_speeds(&knee, 0.0, &mut x).expect("the speeds follow the constraints");
    let (gaps, variant) = (Leg::new(&knee), NormalAngleLeg::new(&knee).expect("the extension"));
    // The gap's velocity row is its gradient dotted with the relative
    // velocity, the normal's the unit gradient: one holds where the other does.
    let r = variant.residuals(0.0, &x, &s.drive);
    assert!(r.position < 1e-12 && r.velocity < 1e-12, "{r:?}");
    let (dx_gap, lambda_gap) = gaps.rhs(0.0, &x, &s.drive).expect("solves");
    let (dx_normal, lambda_normal) = variant.rhs(0.0, &x, &s.drive).expect("solves");
    for (a, b) in dx_gap.iter().zip(&dx_normal) {
        assert!((a - b).abs() < 1e-8 * (1.0 + a.abs()), "{dx_gap:?}\n{dx_normal:?}");
    }
    // A unit normal's multiplier is the normal force itself.
    let c = contacts(
        &knee,
        &knee_models::extension::run::LegSample {
            t: 0.0,
            x,
            dx: dx_gap,
            lambda: lambda_gap,
            r: s.drive,
        },
    );
    for (force, lambda) in c.tf.iter().chain(&c.pf).zip(
        ["tf_medial", "tf_lateral", "pf_medial", "pf_lateral"]
            .map(|n| lambda_normal[knee_models::model::index_of(&knee_models::model::extension::MULTIPLIERS, n)]),
    ) {
        assert!(*force > 0.0, "the contacts push at rest");
        assert!(
            (force - lambda).abs() < 1e-8 * force.abs(),
            "{force} N against λ = {lambda}"
        );
    }
}

#[test]
fn velocity_contacts_drift_as_the_step_to_the_fourth_while_the_gaps_hold() {
    let knee = normal_knee();
    let s = start(&knee).expect("the normal knee starts");
    let until = 0.1;
    let run = |form, step| measure(&knee, &s, form, Stepping::Rk4 { step }, until).expect("runs");
    // The seed's step and twice it: at five times it the patella's contact
    // (its flexion lagging at 0.65) is no longer resolved, and the drift
    // grows faster than h⁴ (3^4.8 from 1e-4 to 3e-4, measured).
    let (fine, coarse) = (run(ContactForm::NormalAngle, 1e-4), run(ContactForm::NormalAngle, 2e-4));
    for d in [&fine, &coarse] {
        assert_eq!(d.failure, None);
        assert!((d.t - until).abs() < 1e-12);
        // Held at acceleration level, the normal velocities stay near zero.
        assert!(d.velocity < 1e-6, "{d:?}");
    }
    assert!(fine.max_gap() > 1e-14 && fine.max_gap() < 1e-10, "{fine:?}");
    // RK4's global error goes as h⁴: 2⁴ = 16 for twice the step.
    let ratio = coarse.max_gap() / fine.max_gap();
    assert!((8.0..32.0).contains(&ratio), "{ratio}: {coarse:?} against {fine:?}");
    let held = run(ContactForm::Gap, 5e-4);
    assert!(
        held.max_gap() <= knee.simulation.integrator.project_tol,
        "the projected gaps: {held:?}"
    );
}

#[test]
fn knee_drift_tabulates_both_forms_and_writes_them() {
    let json = std::env::temp_dir().join(format!("knee-drift-{}.json", std::process::id()));
    let knee = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_knee"))
            .arg("drift")
            .args(args)
            .output()
            .expect("runs")
    };
    let o = knee(&[
        "--until",
        "0.02",
        "--step",
        "2e-4",
        "--json",
        json.to_str().expect("a UTF-8 path"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let runs: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&json).expect("written")).expect("JSON");
    std::fs::remove_file(&json).expect("removes the scratch file");
    let forms: Vec<_> = runs
        .iter()
        .map(|r| (r["form"].as_str(), r["stepping"]["method"].as_str()))
        .collect();
    assert_eq!(
        forms,
        [
            (Some("gap"), Some("rk4")),
            (Some("normal_angle"), Some("rk4")),
            (Some("gap"), Some("adaptive")),
            (Some("normal_angle"), Some("adaptive")),
        ]
    );
    // The adaptive rows run the integrator the simulation file names.
    assert!(runs[2..].iter().all(|r| r["stepping"]["integrator"] == "radau5"));
    // A step that is not positive is a usage error.
    let o = knee(&["--step", "0"]);
    assert_eq!(o.status.code(), Some(2));
    let message = String::from_utf8_lossy(&o.stderr);
    assert!(
        message.contains("--step") && message.contains("not positive"),
        "{message}"
    );
}
