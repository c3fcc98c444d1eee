//! The shipped parameter files load, and the normal subject's numbers agree with the data note.

use approx::assert_relative_eq;
use knee_models::params::{Body, ControllerFile, Muscle, SimulationFile, Subject, TissueFile, data_dir};
use knee_models::tissue::{ElementKind, TissueSet};

fn subject() -> Subject {
    Subject::load(data_dir().join("subjects/normal.toml")).unwrap()
}

fn tissues() -> TissueFile {
    TissueFile::load(data_dir().join("tissues/normal.toml")).unwrap()
}

/// 900 N / g.
const BODY_MASS: f64 = 900.0 / 9.80665;

#[test]
fn normal_subject_masses_are_de_leva_fractions_of_91_77_kg() {
    let s = subject();
    assert_relative_eq!(s.body_mass(), 91.7745, epsilon = 1e-4);
    // de Leva male fractions (knee-data §2.1): thigh, shank + foot, head-arms-trunk.
    assert_relative_eq!(s.segment(Body::Femur).unwrap().mass, 0.1416 * BODY_MASS, epsilon = 1e-3);
    assert_relative_eq!(
        s.segment(Body::Tibia).unwrap().mass,
        (0.0433 + 0.0137) * BODY_MASS,
        epsilon = 1e-3
    );
    assert_relative_eq!(
        s.segment(Body::Pelvis).unwrap().mass,
        0.6028 * BODY_MASS,
        epsilon = 1e-3
    );
    // Lenhart's 0.40 kg patella with the geometry x 1.12.
    assert_relative_eq!(
        s.segment(Body::Pat).unwrap().mass,
        0.40 * 1.12f64.powi(3),
        epsilon = 1e-4
    );
    let total: f64 = Body::ALL.iter().map(|b| s.segment(*b).unwrap().mass).sum();
    assert!(
        total < BODY_MASS,
        "one leg and the upper body weigh less than the whole body"
    );
}

#[test]
fn femur_inertia_defaults_to_de_leva_and_offers_the_seed_value() {
    let s = subject();
    let thigh: f64 = 0.4222 * 1.80 / 1.741;
    let m = 0.1416 * BODY_MASS;
    let femur = s.segment(Body::Femur).unwrap();
    assert_eq!(femur.inertia_use, "de_leva");
    assert_relative_eq!(femur.inertia().z, m * (0.329 * thigh).powi(2), max_relative = 1e-4);
    assert_relative_eq!(femur.inertia().z, 0.268, epsilon = 5e-4); // knee-data §2.2
    assert_relative_eq!(femur.inertia().y, m * (0.149 * thigh).powi(2), max_relative = 1e-4);
    let seed = s.clone().with_inertia(Body::Femur, "seed").unwrap();
    assert_eq!(seed.segment(Body::Femur).unwrap().inertia().z, 0.0645);
    assert!(s.with_inertia(Body::Femur, "nonsense").is_err());
}

#[test]
fn femur_mass_centre_is_0_4095_of_the_thigh_below_the_hip() {
    let s = subject();
    let hip = nalgebra::Vector3::<f64>::new(0.00555, 0.37418, 0.00117);
    let thigh: f64 = 0.4222 * 1.80 / 1.741;
    let hip = hip * (thigh / hip.norm());
    assert_relative_eq!(
        (hip - s.segment(Body::Femur).unwrap().com()).norm(),
        0.4095 * thigh,
        epsilon = 1e-5
    );
    assert_relative_eq!(hip.norm(), 0.4365, epsilon = 1e-4);
}

#[test]
fn normal_tissues_have_the_seed_topology() {
    let t = tissues();
    let set = TissueSet::build(&t, &subject()).unwrap();
    let count = |group: &str| {
        t.ligament
            .iter()
            .filter(|b| b.group == group)
            .map(|b| (1, b.elements))
            .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
    };
    assert_eq!(count("PT_lateral"), (1, 2));
    assert_eq!(count("PT_medial"), (1, 2));
    assert_eq!(count("MCL"), (3, 6));
    assert_eq!(count("LCL"), (1, 2));
    assert_eq!(count("ACL"), (2, 4));
    assert_eq!(count("PCL"), (2, 4));
    assert_eq!(count("MPFL"), (3, 6));
    assert_eq!(count("LPFL"), (3, 6));
    assert!(t.ligament.iter().filter(|b| b.group == "MCL").all(|b| b.via.is_some()));
    let ligaments = set
        .elements
        .iter()
        .filter(|e| matches!(e.kind, ElementKind::Ligament { .. }))
        .count();
    assert_eq!(ligaments, 32);
    for m in Muscle::ALL {
        let n = set
            .elements
            .iter()
            .filter(|e| matches!(e.kind, ElementKind::Quadriceps { muscle, .. } if muscle == m))
            .count();
        assert_eq!(n, 4, "{m}");
    }
    use knee_models::params::tissues::Side;
    let side = |s: Side| {
        set.elements
            .iter()
            .filter(|e| matches!(e.kind, ElementKind::Hamstring { side } if side == s))
            .count()
    };
    assert_eq!((side(Side::Medial), side(Side::Lateral)), (4, 4));
}

#[test]
fn normal_ligaments_are_scaled_and_slack_lengths_follow_the_reference_strain() {
    let t = tissues();
    let s = subject();
    let set = TissueSet::build(&t, &s).unwrap();
    let at_ref = knee_models::tissue::BodyStates::at_rest(set.reference, 0.0);
    let loads = set.evaluate(&at_ref, &knee_models::tissue::Drive::from_controller(&ctrl()));
    // LCL.1: straight, strands LCL1-2 (knee-data Appendix A): k 1200 N/strain, eps_ref 0.060.
    let (i, lcl) = set.element("LCL.1").unwrap();
    let ElementKind::Ligament { law, .. } = &lcl.kind else {
        panic!()
    };
    assert_relative_eq!(loads.reports[i].strain.unwrap(), 0.060, epsilon = 1e-12);
    assert_relative_eq!(law.slack_length, loads.reports[i].length / 1.06, epsilon = 1e-15);
    assert_relative_eq!(law.stiffness * law.slack_length, 1200.0 * 1.12 * 1.12, epsilon = 1e-9);
    // The two LCL elements together are about the knee-data §4.2 bundle, scaled: L_ext 0.0573 m.
    let (j, _) = set.element("LCL.2").unwrap();
    let mean = (loads.reports[i].length + loads.reports[j].length) / 2.0;
    assert_relative_eq!(mean, 0.0573 * 1.12, epsilon = 5e-4);
    // Every element sits at its reference strain at the reference pose, wrapped or not.
    for (e, r) in set.elements.iter().zip(&loads.reports) {
        if let ElementKind::Ligament { bundle, .. } = &e.kind {
            let b = t.ligament.iter().find(|b| &b.name == bundle).unwrap();
            let n: usize = e.name.rsplit('.').next().unwrap().parse().unwrap();
            let eps = b
                .split
                .as_ref()
                .map_or(b.reference_strain, |s| s[n - 1].reference_strain);
            assert_relative_eq!(r.strain.unwrap(), eps, epsilon = 1e-12);
        }
    }
    // Each bundle's halves add up to the bundle.
    for b in &t.ligament {
        let split = b.split.as_ref().unwrap();
        assert_eq!(split.len(), 2, "{}", b.name);
        assert_relative_eq!(
            split.iter().map(|s| s.stiffness).sum::<f64>(),
            b.stiffness,
            epsilon = 1e-9
        );
    }
    // The superficial MCL wraps at full extension, the deep one does not.
    let wrapped = |n: &str| loads.reports[set.element(n).unwrap().0].wrapped;
    assert!(wrapped("sMCL.1"));
    assert!(!wrapped("dMCL.1"));
}

fn ctrl() -> ControllerFile {
    ControllerFile::load(data_dir().join("controller/extension.toml")).unwrap()
}

#[test]
fn controller_and_simulation_files_load() {
    let c = ctrl();
    assert_relative_eq!(c.factor_sum(), 0.5 + 4.0 + 0.9 + 0.5, epsilon = 1e-12);
    assert_eq!(c.flexion.period, 1e-3);
    let sim = SimulationFile::load(data_dir().join("simulation/extension.toml")).unwrap();
    assert_relative_eq!(sim.motion_time(), 2.0, epsilon = 1e-12);
    SimulationFile::load(data_dir().join("simulation/deep_knee_bend.toml")).unwrap();
}

#[test]
fn millimetre_point_sets_give_the_same_elements() {
    let s = subject();
    let t = tissues();
    let mut mm = t.clone();
    for b in &mut mm.ligament {
        b.units = knee_models::params::LengthUnit::Millimetre;
        for p in [&mut b.origin.point, &mut b.insertion.point] {
            *p = p.map(|v| v * 1000.0);
        }
        if let Some(v) = &mut b.via {
            v.point = v.point.map(|x| x * 1000.0);
        }
        for sb in b.split.iter_mut().flatten() {
            sb.origin = sb.origin.map(|v| v * 1000.0);
            sb.insertion = sb.insertion.map(|v| v * 1000.0);
        }
    }
    let (a, b) = (TissueSet::build(&t, &s).unwrap(), TissueSet::build(&mm, &s).unwrap());
    for (ea, eb) in a.elements.iter().zip(&b.elements) {
        assert_relative_eq!(ea.path.origin.point, eb.path.origin.point, epsilon = 1e-15);
        assert_relative_eq!(ea.path.insertion.point, eb.path.insertion.point, epsilon = 1e-15);
        if let (ElementKind::Ligament { law: la, .. }, ElementKind::Ligament { law: lb, .. }) = (&ea.kind, &eb.kind) {
            assert_relative_eq!(la.slack_length, lb.slack_length, max_relative = 1e-12);
            assert_relative_eq!(la.stiffness, lb.stiffness, max_relative = 1e-12);
        }
    }
}
