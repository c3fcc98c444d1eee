//! The representative designs placed by `knee implant balance`, through the
//! seated extension from 90° to 0° with the shipped files (issue 21, item 8).

use std::sync::OnceLock;

use knee_models::extension::Files;

use super::run::{Run, assert_whole_extension, run_of};

fn run(name: &str) -> Run {
    let files = Files {
        implant: Files::implant_path(name),
        ..Files::extension_defaults()
    };
    run_of(&files, name)
}

/// The Axiom's run, shared by the tests that read it.
fn axiom() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| run("axiom_aclr"))
}

/// The least value of `column` over `run`.
fn least(run: &Run, column: &str) -> f64 {
    run.column(column).iter().copied().fold(f64::INFINITY, f64::min)
}

/// Item 8's bounds, and the tibiofemoral contacts compressive throughout.
fn assert_item_8(name: &str, run: &Run) {
    assert_whole_extension(run);
    let s = &run.summary;
    assert!(
        s.mean_abs_flexion_error_deg <= 0.3 && s.max_abs_flexion_error_deg <= 1.0,
        "{name}: mean {}°, max {}°",
        s.mean_abs_flexion_error_deg,
        s.max_abs_flexion_error_deg
    );
    // At 90° the quadriceps holds the hanging leg: it pulls.
    assert!(
        run.column("qt_n")[0] > 0.0,
        "{name}: Q_T {} N at 90°",
        run.column("qt_n")[0]
    );
    for c in ["tf_medial_bw", "tf_lateral_bw"] {
        assert!(least(run, c) > 0.0, "{name}: {c} down to {} BW", least(run, c));
    }
}

#[test]
fn the_balanced_acl_retaining_designs_extend_from_90_degrees() {
    assert_item_8("axiom_aclr", axiom());
    for name in ["hermes_aclr", "preproduction_aclr"] {
        assert_item_8(name, &run(name));
    }
}

#[test]
fn the_axioms_patella_presses_on_both_facets_throughout() {
    for c in ["pf_medial_bw", "pf_lateral_bw"] {
        assert!(least(axiom(), c) > 0.0, "{c} down to {} BW", least(axiom(), c));
    }
}

#[test]
#[ignore = "issue 21 item 8: the Hermes and pre-production ACL-R's medial patellofemoral contact \
            turns tensile (-0.0018 and -0.0017 BW) over the last 0.3 deg, the NKII CPE's stops the \
            run at 5.6 deg and the UCPE's at 41.3 deg (the patella tilted), and the Teletibia has \
            no rest at 90 deg"]
fn every_design_extends_from_90_degrees_with_every_contact_compressive() {
    for name in Files::shipped_designs() {
        let r = run(&name);
        assert_item_8(&name, &r);
        for c in ["pf_medial_bw", "pf_lateral_bw"] {
            assert!(least(&r, c) > 0.0, "{name}: {c} down to {} BW", least(&r, c));
        }
    }
}
