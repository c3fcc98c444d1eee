//! The quadriceps' passive fibre tension: Millard's curve as OpenSim builds
//! it, the rigid-tendon fibre along a path, and the tissue set's use of it.

use approx::assert_relative_eq;
use knee_models::params::{Body, Muscle, Subject, TissueFile, data_dir};
use knee_models::tissue::fibre_curve::{CurveError, STIFFNESS_AT_LOW_FORCE};
use knee_models::tissue::{BodyStates, Drive, ElementKind, FibreForceLength, PassiveFibre, QuadDrive, TissueSet};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// Lenhart's (ε1 = 2, lenhart2015.osim) and OpenSim's default (ε1 = 0.7).
const STRAINS: [(f64, f64); 3] = [(0.0, 2.0), (0.0, 0.7), (-0.1, 0.5)];

#[test]
fn the_curve_meets_opensim_s_knots() {
    for (e0, e1) in STRAINS {
        let c = FibreForceLength::new(e0, e1).unwrap();
        let k1 = 2.0 / (e1 - e0);
        // Zero force and slope at 1 + ε0 and below; one at 1 + ε1 with the
        // slope 2 / (ε1 − ε0), and that line beyond.
        assert_eq!(c.eval(1.0 + e0), (0.0, 0.0));
        assert_eq!(c.eval(0.5 + e0), (0.0, 0.0));
        let (f1, d1) = c.eval(1.0 + e1);
        assert_relative_eq!(f1, 1.0, epsilon = 1e-12);
        assert_relative_eq!(d1, k1, epsilon = 1e-12);
        assert_relative_eq!(c.eval(1.5 + e1).0, 1.0 + 0.5 * k1, epsilon = 1e-12);
        // The knee between the two corners: Δ = min(0.1 / k1, 0.1 (ε1 − ε0))
        // past 1 + ε0, at height 0.2 Δ / 2, slope 0.2.
        let dx = (0.1 / k1).min(0.1 * (e1 - e0));
        let (fk, dk) = c.eval(1.0 + e0 + dx);
        assert_relative_eq!(fk, STIFFNESS_AT_LOW_FORCE * dx / 2.0, epsilon = 1e-12);
        assert_relative_eq!(dk, STIFFNESS_AT_LOW_FORCE, epsilon = 1e-9);
    }
}

#[test]
fn the_curve_rises_smoothly_and_its_slope_is_its_derivative() {
    for (e0, e1) in STRAINS {
        let c = FibreForceLength::new(e0, e1).unwrap();
        let (a, b) = (1.0 + e0 - 0.05, 1.0 + e1 + 0.05);
        let n = 400;
        let mut last = (-1.0, -1.0);
        for i in 0..=n {
            let x = a + (b - a) * i as f64 / n as f64;
            let (f, d) = c.eval(x);
            assert!(f >= last.0 && d >= 0.0, "at {x}: {f}, {d}");
            // C¹: no jump of the slope from one sample to the next.
            assert!(
                last.1 < 0.0 || (d - last.1).abs() < 0.05 * c.stiffness,
                "slope jumps at {x}"
            );
            let h = 1e-6;
            let fd = (c.eval(x + h).0 - c.eval(x - h).0) / (2.0 * h);
            assert_relative_eq!(d, fd, epsilon = 1e-6, max_relative = 1e-5);
            last = (f, d);
        }
    }
}

#[test]
fn curves_opensim_refuses_are_refused() {
    assert_eq!(FibreForceLength::new(0.5, 0.5), Err(CurveError::Order));
    assert_eq!(FibreForceLength::new(0.0, f64::NAN), Err(CurveError::Order));
    assert_eq!(FibreForceLength::new(0.0, 5.0), Err(CurveError::TooCompliant));
}

fn fibre() -> PassiveFibre {
    // Lenhart's vastus lateralis, unscaled (lenhart2015.osim lines 10328-10360).
    PassiveFibre {
        max_force: 2255.4,
        optimal_length: 0.091523,
        height: 0.091523 * 0.320792f64.sin(),
        tendon_path: 0.131024,
        curve: FibreForceLength::new(0.0, 2.0).unwrap(),
    }
}

#[test]
fn no_passive_tension_while_the_fibre_is_not_longer_than_optimal() {
    let f = fibre();
    // The fibre reaches its optimal length where its projection is l_opt cos α_opt.
    let at_optimal = f.tendon_path + f.optimal_length * 0.320792f64.cos();
    assert_relative_eq!(f.at(at_optimal).normalised_length, 1.0, epsilon = 1e-12);
    for l in [0.0, f.tendon_path, f.tendon_path + 0.03, at_optimal] {
        assert_eq!(f.tension(l), 0.0, "at {l}");
    }
    assert!(f.tension(at_optimal + 0.005) > 0.0);
}

/// The fibre's stored energy at path length `l`: F_max l_opt ∫ f dλ from
/// zero force to the fibre's normalised length, by Simpson's rule.
fn energy(f: &PassiveFibre, l: f64) -> f64 {
    let (a, b) = (f.curve.x0, f.at(l).normalised_length);
    if b <= a {
        return 0.0;
    }
    let n = 2000;
    let h = (b - a) / n as f64;
    let sum: f64 = (0..=n)
        .map(|i| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * f.curve.eval(a + h * i as f64).0
        })
        .sum();
    f.max_force * f.optimal_length * sum * h / 3.0
}

#[test]
fn the_tension_along_the_path_is_the_derivative_of_the_fibre_s_energy() {
    // A rigid tendon and constant-thickness pennation: dl_f / dL = cos α, so
    // the path tension F_max f cos α is conservative.
    let f = fibre();
    for l in [0.23, 0.25, 0.28, 0.33] {
        let h = 1e-5;
        let de = (energy(&f, l + h) - energy(&f, l - h)) / (2.0 * h);
        assert!(f.tension(l) > 0.0);
        assert_relative_eq!(f.tension(l), de, max_relative = 1e-5);
    }
}

fn set(passive: bool) -> (TissueSet, TissueFile) {
    let subject = Subject::load(data_dir().join("subjects/normal.toml")).unwrap();
    let mut tissues = TissueFile::load(data_dir().join("tissues/normal.toml")).unwrap();
    tissues.quadriceps_passive = passive;
    (TissueSet::build(&tissues, &subject).unwrap(), tissues)
}

#[test]
fn at_the_reference_pose_each_fibre_is_as_long_as_in_lenhart_s_model() {
    // The element's path leaves out a fixed part of Lenhart's; referred to
    // Lenhart's whole path there, every element's fibre has Lenhart's
    // normalised length at the reference pose.
    let (set, tissues) = set(true);
    let at = BodyStates::at_rest(set.reference, 0.0);
    let mut seen = 0;
    for e in &set.elements {
        let ElementKind::Quadriceps {
            muscle,
            passive: Some(p),
            ..
        } = &e.kind
        else {
            continue;
        };
        let spec = tissues.quadriceps.iter().find(|q| q.muscle == *muscle).unwrap();
        let s = spec.passive.as_ref().unwrap();
        let along = s.reference_length - s.tendon_slack_length;
        let height = s.optimal_fiber_length * s.pennation_angle_at_optimal.sin();
        let lenhart = along.hypot(height) / s.optimal_fiber_length;
        let ours = p.at(e.path.state(&at).length).normalised_length;
        assert_relative_eq!(ours, lenhart, epsilon = 1e-12);
        // Lenhart's vasti are short of optimal there, its rectus nearer it.
        assert!(
            lenhart < if *muscle == Muscle::RF { 0.9 } else { 0.75 },
            "{muscle}: {lenhart}"
        );
        seen += 1;
    }
    assert_eq!(seen, 16);
}

/// The tibia and patella turned about FEMUR z by `deg`, the patella kept
/// on a circle about the femur's origin.
fn flexed(set: &TissueSet, deg: f64) -> BodyStates {
    let q = UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, -deg.to_radians()));
    let mut s = BodyStates::at_rest(set.reference, deg.to_radians());
    s.get_mut(Body::Tibia).pose = Isometry3::from_parts(Translation3::identity(), q);
    let pat_origin = set.reference[Body::Pat.index()].translation.vector;
    s.get_mut(Body::Pat).pose = Isometry3::from_parts(Translation3::from(q * pat_origin), q);
    s
}

#[test]
fn passive_tension_adds_to_the_drive_and_the_loads_split_by_what_sets_them() {
    let (on, _) = set(true);
    let (off, _) = set(false);
    let drive = Drive {
        quadriceps: QuadDrive {
            qt: 40.0,
            factors: [1.0, 2.0, 0.5, 1.5],
        },
    };
    let s = flexed(&on, 100.0);
    let (with, without) = (on.evaluate(&s, &drive), off.evaluate(&s, &drive));
    let mut passive_total = 0.0;
    for (k, e) in on.elements.iter().enumerate() {
        if let ElementKind::Quadriceps {
            passive: Some(p), of, ..
        } = &e.kind
        {
            let share = p.tension(with.reports[k].length) / *of as f64;
            assert_relative_eq!(
                with.reports[k].tension,
                without.reports[k].tension + share,
                epsilon = 1e-9
            );
            passive_total += share;
        }
    }
    assert!(passive_total > 0.0, "the fibres are stretched at 100 degrees");
    // The loads the equations take: the drive's part goes with its muscle,
    // the passive part with the state's; together they are the evaluation's.
    let mut driven = Vector3::zeros();
    let mut state = Vector3::zeros();
    on.each_load(&s, &drive, |l, muscle| {
        if l.body == Body::Pat {
            match muscle {
                Some(_) => driven += l.force,
                None => state += l.force,
            }
        }
    });
    let (total, _) = with.resultant(Body::Pat, &s);
    assert_relative_eq!(driven + state, total, epsilon = 1e-9);
    let (drive_only, _) = without.resultant(Body::Pat, &s);
    let mut off_state = Vector3::zeros();
    off.each_load(&s, &drive, |l, muscle| {
        if l.body == Body::Pat && muscle.is_none() {
            off_state += l.force;
        }
    });
    assert_relative_eq!(driven, drive_only - off_state, epsilon = 1e-9);
}
