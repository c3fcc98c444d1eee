//! Quadriceps and hamstring element forces, and the whole tissue set's loads.

use std::collections::BTreeMap;

use approx::assert_relative_eq;
use knee_models::params::{Body, ControllerFile, Muscle, Subject, TissueFile, data_dir};
use knee_models::tissue::{BodyStates, CoContraction, Drive, ElementKind, QuadDrive, Role, TissueSet};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn normal() -> (TissueSet, Subject, ControllerFile) {
    let subject = Subject::load(data_dir().join("subjects/normal.toml")).unwrap();
    let tissues = TissueFile::load(data_dir().join("tissues/normal.toml")).unwrap();
    let ctrl = ControllerFile::load(data_dir().join("controller/extension.toml")).unwrap();
    (TissueSet::build(&tissues, &subject).unwrap(), subject, ctrl)
}

/// The reference pose with the tibia and patella flexed about FEMUR z by `deg`
/// and moving, the femur and pelvis fixed: a stand-in for a model state.
fn flexed(set: &TissueSet, deg: f64) -> BodyStates {
    let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, -deg.to_radians()));
    let mut s = BodyStates::at_rest(set.reference, deg.to_radians());
    let tib = s.get_mut(Body::Tibia);
    tib.pose = Isometry3::from_parts(Translation3::new(-0.002, 0.001, 0.0005), q);
    tib.velocity = Vector3::new(0.01, -0.02, 0.003);
    tib.angular_velocity = Vector3::new(0.05, -0.1, -1.5);
    let pat_origin = set.reference[Body::Pat.index()].translation.vector;
    let pat = s.get_mut(Body::Pat);
    pat.pose = Isometry3::from_parts(
        Translation3::from(q * pat_origin * 0.95),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, -0.7 * deg.to_radians())),
    );
    pat.velocity = Vector3::new(-0.03, -0.04, 0.001);
    pat.angular_velocity = Vector3::new(0.0, 0.02, -1.0);
    s
}

#[test]
fn quadriceps_forces_add_up_to_q_tot() {
    let drive = QuadDrive::new(
        50.0,
        &BTreeMap::from([
            (Muscle::VL, 0.5),
            (Muscle::VI, 4.0),
            (Muscle::RF, 0.9),
            (Muscle::VM, 0.5),
        ]),
    );
    // Eq 1.21.
    assert_relative_eq!(drive.total(), 50.0 * 5.9, epsilon = 1e-12);
    assert_relative_eq!(drive.muscle_force(Muscle::VI), 200.0, epsilon = 1e-12);
    assert_relative_eq!(drive.element_force(Muscle::VI, 4), 50.0, epsilon = 1e-12);

    let (set, _, ctrl) = normal();
    let mut d = Drive::from_controller(&ctrl);
    d.quadriceps.qt = 50.0;
    let s = flexed(&set, 30.0);
    let out = set.evaluate(&s, &d);
    let mut per_muscle = BTreeMap::new();
    for (e, r) in set.elements.iter().zip(&out.reports) {
        if let ElementKind::Quadriceps { muscle, .. } = e.kind {
            *per_muscle.entry(muscle).or_insert(0.0) += r.tension;
        }
    }
    for m in Muscle::ALL {
        assert_relative_eq!(per_muscle[&m], ctrl.quadriceps.factors[&m] * 50.0, epsilon = 1e-12);
    }
    assert_relative_eq!(
        per_muscle.values().sum::<f64>(),
        50.0 * ctrl.factor_sum(),
        epsilon = 1e-10
    );
}

#[test]
fn quadriceps_wrap_over_the_femur_in_deep_flexion_without_a_jump() {
    let (set, _, ctrl) = normal();
    let d = Drive::from_controller(&ctrl);
    let quadriceps = |deg: f64| {
        let out = set.evaluate(&flexed(&set, deg), &d);
        set.elements
            .iter()
            .zip(out.reports)
            .filter(|(e, _)| matches!(e.kind, ElementKind::Quadriceps { .. }))
            .map(|(_, r)| r)
            .collect::<Vec<_>>()
    };
    assert!(quadriceps(30.0).iter().all(|r| !r.wrapped));
    assert!(quadriceps(100.0).iter().all(|r| r.wrapped));
    // Each element engages where its straight line meets the via point, so its
    // length has no jump: the length's change per 0.5° step itself changes
    // by micrometres, where a switch at a fixed flexion would add the whole
    // detour in one step.
    let mut engaged = vec![None; 16];
    let lengths = |deg: f64| quadriceps(deg).iter().map(|r| r.length).collect::<Vec<_>>();
    let (mut before, mut last) = (lengths(0.0), quadriceps(0.5));
    for k in 2..=240 {
        let deg = 0.5 * k as f64;
        let now = quadriceps(deg);
        for (i, (a, b)) in last.iter().zip(&now).enumerate() {
            let bend = (b.length - 2.0 * a.length + before[i]).abs();
            assert!(bend < 2e-5, "element {i}: its length jumps by {bend:e} m at {deg}°");
            if b.wrapped && !a.wrapped {
                engaged[i] = Some(deg);
            }
        }
        before = last.iter().map(|r| r.length).collect();
        last = now;
    }
    // The seed wraps beyond about 70-90° (KNEE-SPEC Muscles).
    for (i, at) in engaged.iter().enumerate() {
        let at = at.unwrap_or_else(|| panic!("element {i} never wraps"));
        assert!((40.0..=100.0).contains(&at), "element {i} wraps from {at}°");
    }
    // Once wrapped, the femur takes the via-point loads.
    let out = set.evaluate(&flexed(&set, 100.0), &d);
    let via_loads: Vec<_> = out
        .loads
        .iter()
        .filter(|l| l.role == Role::Via && l.element >= 32 && l.element < 48)
        .collect();
    assert_eq!(via_loads.len(), 16);
    assert!(via_loads.iter().all(|l| l.body == Body::Femur));
}

#[test]
fn hamstring_co_contraction_follows_its_table() {
    let c = CoContraction {
        flexion: vec![0.0, 1.0, 2.0],
        force: vec![40.0, 20.0, 30.0],
    };
    assert_eq!(c.total(-0.5), 40.0);
    assert_eq!(c.total(0.0), 40.0);
    assert_relative_eq!(c.total(0.25), 35.0, epsilon = 1e-12);
    assert_eq!(c.total(1.0), 20.0);
    assert_relative_eq!(c.total(1.5), 25.0, epsilon = 1e-12);
    assert_eq!(c.total(3.0), 30.0);
    // A diverged state's NaN flexion is passed on, not an index before the table.
    assert!(c.total(f64::NAN).is_nan());

    let (set, subject, ctrl) = normal();
    let bw = subject.subject.body_weight;
    for (deg, bw_fraction) in [(0.0, 0.05), (15.0, 0.05), (45.0, 0.055), (75.0, 0.08), (120.0, 0.10)] {
        let out = set.evaluate(&flexed(&set, deg), &Drive::from_controller(&ctrl));
        let ham: Vec<f64> = set
            .elements
            .iter()
            .zip(&out.reports)
            .filter(|(e, _)| matches!(e.kind, ElementKind::Hamstring { .. }))
            .map(|(_, r)| r.tension)
            .collect();
        assert_eq!(ham.len(), 8);
        assert_relative_eq!(ham.iter().sum::<f64>(), bw_fraction * bw, epsilon = 1e-9);
        assert!(ham.iter().all(|t| (t - ham[0]).abs() < 1e-12), "shared equally");
    }
}

#[test]
fn all_tissue_loads_balance_and_do_the_work_of_the_tensions() {
    let (set, _, ctrl) = normal();
    let mut d = Drive::from_controller(&ctrl);
    d.quadriceps.qt = 40.0;
    for deg in [0.0, 20.0, 45.0, 90.0, 120.0] {
        let s = flexed(&set, deg);
        let out = set.evaluate(&s, &d);
        assert!(!out.loads.is_empty());
        // Internal forces: zero net force and moment over all bodies together.
        let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
        for b in Body::ALL {
            let (fb, mb) = out.resultant(b, &s);
            f += fb;
            m += mb;
        }
        let scale = out.reports.iter().map(|r| r.tension).fold(0.0, f64::max);
        assert!(f.norm() < 1e-9 * scale.max(1.0), "{deg}: {f}");
        assert!(m.norm() < 1e-9 * scale.max(1.0), "{deg}: {m}");
        // The loads' power equals −Σ T dL/dt: each element does work only by changing length.
        let power: f64 = out
            .loads
            .iter()
            .map(|l| {
                l.force.dot(&s.velocity(knee_models::tissue::Anchor {
                    body: l.body,
                    point: l.point,
                }))
            })
            .sum();
        let expected: f64 = -out.reports.iter().map(|r| r.tension * r.rate).sum::<f64>();
        assert_relative_eq!(power, expected, epsilon = 1e-9 * scale.max(1.0));
    }
}

#[test]
fn ligament_reports_carry_force_length_strain_and_rate() {
    let (set, _, ctrl) = normal();
    let s = flexed(&set, 10.0);
    let out = set.evaluate(&s, &Drive::from_controller(&ctrl));
    for (e, r) in set.elements.iter().zip(&out.reports) {
        if let ElementKind::Ligament { law, .. } = &e.kind {
            let lf = r.ligament.unwrap();
            assert_relative_eq!(
                lf.strain,
                (r.length - law.slack_length) / law.slack_length,
                epsilon = 1e-12
            );
            assert_eq!(lf.length, r.length);
            assert_eq!(lf.rate, r.rate);
            assert_eq!(lf.force, r.tension);
            assert!(r.tension >= 0.0);
        }
    }
    // Something is taut: the patellar ligament holds the patella to the tibia.
    assert!(out.reports.iter().any(|r| r.tension > 0.0 && r.strain.is_some()));
}

mod random_poses {
    use super::*;
    use proptest::prelude::*;

    fn shared() -> &'static (TissueSet, Subject, ControllerFile) {
        static SET: std::sync::OnceLock<(TissueSet, Subject, ControllerFile)> = std::sync::OnceLock::new();
        SET.get_or_init(normal)
    }

    fn vec3(r: f64) -> impl Strategy<Value = Vector3<f64>> {
        (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vector3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Whatever the poses and velocities, the tissue loads are internal
        /// (no net force or moment) and their power is −Σ T dL/dt.
        #[test]
        fn loads_balance_in_any_state(
            t in proptest::collection::vec(vec3(0.05), 4),
            rot in proptest::collection::vec(vec3(1.0), 4),
            v in proptest::collection::vec(vec3(0.5), 4),
            w in proptest::collection::vec(vec3(3.0), 4),
            flexion in -0.2f64..2.4,
            qt in 0.0f64..200.0,
        ) {
            let (set, _, ctrl) = shared();
            let mut d = Drive::from_controller(ctrl);
            d.quadriceps.qt = qt;
            let mut s = BodyStates::at_rest(set.reference, flexion);
            for b in Body::ALL {
                let i = b.index();
                let st = s.get_mut(b);
                st.pose = Isometry3::from_parts(
                    Translation3::from(st.pose.translation.vector + t[i]),
                    UnitQuaternion::from_scaled_axis(rot[i]),
                );
                st.velocity = v[i];
                st.angular_velocity = w[i];
            }
            let out = set.evaluate(&s, &d);
            let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
            for b in Body::ALL {
                let (fb, mb) = out.resultant(b, &s);
                f += fb;
                m += mb;
            }
            let scale = out.reports.iter().map(|r| r.tension).fold(1.0, f64::max);
            prop_assert!(f.norm() < 1e-9 * scale, "{}", f);
            prop_assert!(m.norm() < 1e-9 * scale, "{}", m);
            let power: f64 = out
                .loads
                .iter()
                .map(|l| l.force.dot(&s.velocity(knee_models::tissue::Anchor { body: l.body, point: l.point })))
                .sum();
            let expected: f64 = -out.reports.iter().map(|r| r.tension * r.rate).sum::<f64>();
            prop_assert!((power - expected).abs() < 1e-9 * scale, "{} vs {}", power, expected);
            prop_assert!(out.reports.iter().all(|r| r.tension >= 0.0 && r.tension.is_finite()));
        }
    }
}
