//! The tibia's moment budget at rest (`knee moments`): every tissue group's,
//! contact's and the weight's moment, with the constraints' generalized
//! forces on the flexion coordinate, balance to round-off about either axis.
//! The entries are found apart (the forces from the tissues and the
//! multipliers, the path terms from the constraint Jacobian), so a sum of
//! zero checks each.

use knee_models::extension::moments::{Axis, budget};
use knee_models::extension::run::{rest_at, start};
use knee_models::extension::{Files, Knee};

fn knee() -> Knee {
    Knee::load(&Files::extension_defaults()).expect("the shipped files load")
}

#[test]
fn the_budget_balances_about_both_axes_at_rest() {
    let knee = knee();
    let at90 = start(&knee).expect("a rest state at 90 degrees");
    let at80 = rest_at(&knee, 80f64.to_radians(), Some(&at90)).expect("and at 80");
    for s in [&at90, &at80] {
        let sample = s.sample(&knee).unwrap();
        for axis in [Axis::Flexion, Axis::Axial] {
            let b = budget(&knee, &sample, axis).unwrap();
            let scale = b.moments.values().map(|v| v.abs()).fold(0.0, f64::max);
            // Something to balance: the axial moments are under 1 N m at 80 degrees.
            assert!(scale > 0.1, "{axis:?}: {:?}", b.moments);
            // Accelerations of 1e-6 at rest leave about that much unbalanced.
            assert!(
                b.sum().abs() < 1e-4 * scale,
                "{axis:?} at {}: {:?}",
                s.x[0].to_degrees(),
                b.moments
            );
        }
        let flexion = budget(&knee, &sample, Axis::Flexion).unwrap();
        // The patellar ligament extends the knee on a 4-6 cm arm (in vivo
        // 2-5 cm, rising towards extension; KD §6.2).
        let arm = flexion.patellar_ligament_arm();
        assert!((0.035..0.065).contains(&arm), "{arm} m");
        assert!(flexion.moments["PT"] > 0.0 && flexion.moments["SM"] < 0.0);
        // The path terms exist only about the flexion axis.
        let axial = budget(&knee, &sample, Axis::Axial).unwrap();
        for k in ["TFpath", "PFpath", "drive"] {
            assert_eq!(axial.moments[k], 0.0);
        }
    }
}

#[test]
fn the_weight_s_moment_is_the_shank_s_weight_times_its_horizontal_lever() {
    let knee = knee();
    let p = knee.extension_params().unwrap();
    let s = start(&knee).unwrap();
    let b = budget(&knee, &s.sample(&knee).unwrap(), Axis::Flexion).unwrap();
    // Hanging at 90 degrees the mass centre is nearly under the knee: the
    // lever is the tibia's AP offset and the small flexion error's.
    let weight = p.m_tibia * p.g;
    assert!(
        b.moments["weight"].abs() < 0.05 * weight * p.com_tibia_y.abs(),
        "{:?}",
        b.moments
    );
}
