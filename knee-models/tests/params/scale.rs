//! Rescaling a subject and its tissues to another height and body weight.

use approx::assert_relative_eq;
use knee_models::params::scale::ScaleFactors;
use knee_models::params::{Body, ControllerFile, Subject, TissueFile, data_dir};
use knee_models::tissue::{BodyStates, Drive, ElementKind, TissueSet};

fn subject() -> Subject {
    Subject::load(data_dir().join("subjects/normal.toml")).unwrap()
}

fn tissues() -> TissueFile {
    TissueFile::load(data_dir().join("tissues/normal.toml")).unwrap()
}

#[test]
fn lengths_go_with_height_masses_with_weight_inertias_with_both() {
    let s = subject();
    let t = s.scaled(1.62, 600.0);
    let f = ScaleFactors::between(&s, 1.62, 600.0);
    assert_relative_eq!(f.length, 0.9, epsilon = 1e-15);
    assert_relative_eq!(f.mass, 2.0 / 3.0, epsilon = 1e-15);
    assert_eq!(f.inertia(), f.mass * f.length * f.length);
    for b in Body::ALL {
        let (a, c) = (s.segment(b).unwrap(), t.segment(b).unwrap());
        assert_relative_eq!(c.mass, a.mass * f.mass, max_relative = 1e-15);
        assert_relative_eq!(c.com(), a.com() * f.length, epsilon = 1e-15);
        assert_relative_eq!(c.origin(), a.origin() * f.length, epsilon = 1e-15);
        for (name, i) in &a.inertia {
            for (scaled, original) in c.inertia[name].iter().zip(i) {
                // Exactly the factor r_m r_L², to rounding.
                assert_relative_eq!(scaled / original, f.inertia(), max_relative = 1e-14);
            }
        }
    }
    assert_eq!(t.subject.height, 1.62);
    assert_eq!(t.subject.body_weight, 600.0);
}

#[test]
fn scaled_then_unscaled_is_the_original() {
    let s = subject();
    let back = s.scaled(1.95, 1200.0).scaled(1.80, 900.0);
    for b in Body::ALL {
        let (a, c) = (s.segment(b).unwrap(), back.segment(b).unwrap());
        assert_relative_eq!(a.mass, c.mass, max_relative = 1e-14);
        assert_relative_eq!(a.com(), c.com(), epsilon = 1e-15);
        for (name, i) in &a.inertia {
            for (original, back) in i.iter().zip(&c.inertia[name]) {
                assert_relative_eq!(original, back, max_relative = 1e-14);
            }
        }
    }
    let t = tissues();
    let t_back = t.scaled(1.95 / 1.80).scaled(1.80 / 1.95);
    for (k, v) in &t.source_scale {
        assert_relative_eq!(*v, t_back.source_scale[k], max_relative = 1e-15);
    }
}

#[test]
fn scaled_tissues_keep_their_strains_and_scale_lengths_and_stiffness() {
    let (s, t) = (subject(), tissues());
    let r = 1.95 / 1.80;
    let big = s.scaled(1.95, 1100.0);
    let base = TissueSet::build(&t, &s).unwrap();
    let scaled = TissueSet::build(&t.scaled(r), &big).unwrap();
    let ctrl = ControllerFile::load(data_dir().join("controller/extension.toml")).unwrap();
    let d = Drive::from_controller(&ctrl);
    let a = base.evaluate(&BodyStates::at_rest(base.reference, 0.0), &d);
    let b = scaled.evaluate(&BodyStates::at_rest(scaled.reference, 0.0), &d);
    for ((ea, eb), (ra, rb)) in base
        .elements
        .iter()
        .zip(&scaled.elements)
        .zip(a.reports.iter().zip(&b.reports))
    {
        assert_eq!(ea.name, eb.name);
        assert_relative_eq!(rb.length, ra.length * r, max_relative = 1e-12);
        assert_relative_eq!(ea.path.origin.point * r, eb.path.origin.point, epsilon = 1e-15);
        if let (ElementKind::Ligament { law: la, .. }, ElementKind::Ligament { law: lb, .. }) = (&ea.kind, &eb.kind) {
            assert_relative_eq!(ra.strain.unwrap(), rb.strain.unwrap(), epsilon = 1e-12);
            assert_relative_eq!(lb.slack_length, la.slack_length * r, max_relative = 1e-12);
            // Per unit strain the stiffness goes with cross-section, r².
            assert_relative_eq!(
                lb.stiffness * lb.slack_length,
                la.stiffness * la.slack_length * r * r,
                max_relative = 1e-12
            );
        }
    }
}
