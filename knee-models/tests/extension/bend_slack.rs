//! The bend's tibiofemoral slack lengths set at its standing rest
//! (`bend::slack`, a design's `[design.bend] strain_pose = "start"`).

use knee_models::extension::run::start;
use knee_models::extension::{Files, Knee};
use knee_models::geometry::GeometryFile;
use knee_models::params::Body;
use knee_models::tissue::{ElementKind, TissueSet};

fn bend_files(design: &str) -> Files {
    Files {
        implant: Files::implant_path(design),
        ..Files::bend_defaults()
    }
}

/// Each ligament element's name, slack length and whether it joins femur and tibia.
fn slack_lengths(tissues: &TissueSet) -> Vec<(String, f64, bool)> {
    tissues
        .elements
        .iter()
        .filter_map(|e| match &e.kind {
            ElementKind::Ligament { law, .. } => {
                let bodies = [e.path.origin.body, e.path.insertion.body];
                let tibiofemoral = bodies.contains(&Body::Femur) && bodies.contains(&Body::Tibia);
                Some((e.name.clone(), law.slack_length, tibiofemoral))
            }
            _ => None,
        })
        .collect()
}

#[test]
fn the_acl_retaining_bends_set_their_tibiofemoral_ligaments_at_the_standing_rest() {
    for design in ["axiom_aclr", "hermes_aclr", "preproduction_aclr"] {
        let files = bend_files(design);
        let knee = Knee::load(&files).unwrap_or_else(|e| panic!("{design} stands: {e}"));
        // The same knee without its design's bend settings: the upright slack lengths.
        let mut geometry = GeometryFile::load(&files.implant).expect("loads");
        geometry.raw.design.as_mut().expect("a design").bend = None;
        let upright = Knee::load_with(&files, geometry).expect("stands with the upright slack lengths");
        let first_rest = start(&upright).expect("rests");
        let at_rest = TissueSet::build_at(
            &upright.tissue_file,
            &upright.subject,
            &upright.body_states(&first_rest.x),
        )
        .expect("builds");
        let (set, before, there) = (
            slack_lengths(&knee.tissues),
            slack_lengths(&upright.tissues),
            slack_lengths(&at_rest),
        );
        for ((name, l0, tibiofemoral), ((_, l_upright, _), (_, l_rest, _))) in set.iter().zip(before.iter().zip(&there))
        {
            // Between femur and tibia the reference strain holds at the
            // first rest; the patella's ligaments keep their upright lengths.
            let expected = if *tibiofemoral { l_rest } else { l_upright };
            assert!(
                (l0 - expected).abs() < 1e-12,
                "{design} {name}: slack {l0} m, expected {expected} m"
            );
        }
        // The seed loosened the ACL for its bend to begin (L1130): the
        // placed femur had stretched it at the rest.
        let acl = |tissues: &[(String, f64, bool)]| -> f64 {
            tissues
                .iter()
                .filter(|(n, ..)| n.starts_with("ACL"))
                .map(|(_, l, _)| l)
                .sum()
        };
        assert!(acl(&set) > acl(&before), "{design}: the ACL is not loosened");
    }
}

#[test]
fn the_extension_keeps_the_upright_slack_lengths() {
    let extension = Files {
        implant: Files::implant_path("axiom_aclr"),
        ..Files::extension_defaults()
    };
    let knee = Knee::load(&extension).expect("loads");
    let upright = TissueSet::build(&knee.tissue_file, &knee.subject).expect("builds");
    assert_eq!(slack_lengths(&knee.tissues), slack_lengths(&upright));
}
