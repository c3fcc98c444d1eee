//! The deep knee bend's standing start (`models/dkb.kane`, `bend::stance`):
//! the reactions it reports, checked against the same forces reached by
//! another route, and the pelvis it places for the tissues.

use knee_models::extension::run::{Start, contacts, start};
use knee_models::extension::{Files, Knee, Leg};
use knee_models::model::{Equations, NQ, NU, NX, dkb, index_of, resultant_wrenches, split};
use knee_models::params::Body;
use nalgebra::{Rotation3, Vector3};

fn bend() -> (Knee, Start) {
    let knee = Knee::load(&Files::bend_defaults()).expect("the shipped bend loads");
    let s = start(&knee).expect("the normal knee stands at the bend's first flexion");
    (knee, s)
}

/// The tibia's orientation in N at knee flexion `flexion` from the
/// motions the knee prescribes: a forward lean about N.z, then adduction
/// about its anterior axis, then its axial turn about its long axis.
fn tibia_in_n(knee: &Knee, flexion: f64) -> Rotation3<f64> {
    let Equations::Bend(_, p) = &knee.equations else {
        panic!("the bend's equations")
    };
    Rotation3::from_axis_angle(&Vector3::z_axis(), -p.tibia_lean.eval(flexion, 0))
        * Rotation3::from_axis_angle(&Vector3::x_axis(), p.tibia_adduction.eval(flexion, 0))
        * Rotation3::from_axis_angle(&Vector3::y_axis(), p.tibia_rotation.eval(flexion, 0))
}

/// The model's outputs at the start, with its accelerations and tissue loads.
fn outputs(knee: &Knee, s: &Start) -> Vec<f64> {
    let sample = s.sample(knee).expect("solves");
    let (q, u) = split(&s.x);
    let ud: [f64; NU] = std::array::from_fn(|i| sample.dx[NQ + i]);
    let (states, loads) = Leg::new(knee).tissue_loads(&s.x, &s.drive);
    knee.equations
        .outputs(&knee.host, 0.0, &q, &u, &ud, &resultant_wrenches(&loads.loads, &states))
}

fn vector(out: &[f64], name: &str) -> Vector3<f64> {
    let k = index_of(&dkb::OUTPUTS, name);
    Vector3::new(out[k], out[k + 1], out[k + 2])
}

#[test]
fn at_rest_the_ground_carries_the_modelled_weight_and_the_other_leg_nothing() {
    let (knee, s) = bend();
    let c = contacts(&knee, &s.sample(&knee).unwrap());
    let bw = knee.body_weight();
    assert!(c.ml.abs() < 1e-5 * bw, "the other leg pushes with {} N", c.ml);
    // The weight of what the model carries, from the subject file: the
    // tibia with the foot, the patella, the femur, and the activity's share
    // of the head, arms and trunk.
    let mass = |b: Body| knee.subject.segment(b).unwrap().mass;
    let share = knee.simulation.activity.load_share;
    let weight = knee.subject.subject.gravity
        * (mass(Body::Tibia) + mass(Body::Pat) + mass(Body::Femur) + share * mass(Body::Pelvis));
    let external = vector(&outputs(&knee, &s), "external_force.x in N");
    assert!((external.y - weight).abs() < 1e-4, "{external:?} against {weight} N");
    assert!(external.x.abs() < 1e-4 && external.z.abs() < 1e-4, "{external:?}");
}

#[test]
fn the_ground_balances_what_the_knee_passes_to_the_tibia() {
    let (knee, s) = bend();
    ground_balances(&knee, &s);
}

/// Checks the ground's force on the ankle of `knee` resting at `s` two ways.
fn ground_balances(knee: &Knee, s: &Start) {
    // Two routes to the ground's force on the ankle: the model's, from the
    // momentum of every body (the `external_force` output less the other
    // leg's support at the hip); and the tibia's own balance at rest, from
    // the contact multipliers and the tissue loads on it.
    let sample = s.sample(knee).unwrap();
    let c = contacts(knee, &sample);
    let (states, loads) = Leg::new(knee).tissue_loads(&s.x, &s.drive);
    let tibia = states.get(Body::Tibia).pose;
    // Components in the femur frame.
    let mut on_tibia: Vector3<f64> = loads
        .loads
        .iter()
        .filter(|l| l.body == Body::Tibia)
        .map(|l| l.force)
        .sum();
    for k in 0..2 {
        on_tibia -= c.tf[k] * (tibia.rotation * Vector3::from(c.tf_normals[k]));
    }
    // The tibia is turned in N by its prescribed lean, adduction and axial
    // turn, in that order.
    let n_from_tibia = tibia_in_n(knee, s.x[0]);
    let n_from_femur = n_from_tibia * tibia.rotation.to_rotation_matrix().inverse();
    let p = knee.equations.bend().unwrap();
    let weight = -p.g * p.m_tibia * Vector3::y();
    let by_tibia = -(n_from_femur * on_tibia) - weight;
    let out = outputs(knee, s);
    let by_momentum = vector(&out, "external_force.x in N") - c.ml * Vector3::z();
    let bw = knee.body_weight();
    assert!(by_tibia.norm() > 0.3 * bw, "the knee is loaded: {by_tibia:?}");
    assert!(
        (by_tibia - by_momentum).norm() < 1e-6 * bw,
        "tibia: {by_tibia:?}, momentum: {by_momentum:?}"
    );
}

#[test]
fn the_mass_centre_stands_over_the_foot() {
    // The trunk's prescribed lean keeps the mass centre over the same point
    // of the foot as standing; the foot reaches about 5 cm behind the ankle
    // centre and 20 cm ahead of it (de Leva's 0.267 m foot, KD §2.1).
    let (knee, s) = bend();
    let centre = vector(&outputs(&knee, &s), "mass_centre.x in N");
    assert!((-0.05..0.20).contains(&centre.x), "{centre:?}");
}

#[test]
fn upright_with_no_lean_the_trunk_sits_where_the_reference_pose_puts_it() {
    let (knee, _) = bend();
    let mut x = [0.0; NX];
    // The patella where the reference puts it; the knee straight.
    let pat = knee.tissues.reference[Body::Pat.index()].translation.vector;
    x[9..12].copy_from_slice(pat.as_slice());
    let placed = knee.body_states(&x).get(Body::Pelvis).pose;
    let reference = knee.tissues.reference[Body::Pelvis.index()];
    // The two hip centres of the subject file, in FEMUR and in PELVIS, meet
    // at the reference pose to 0.04 mm.
    assert!(
        (placed.translation.vector - reference.translation.vector).norm() < 1e-4,
        "{placed:?} against {reference:?}"
    );
    assert!(placed.rotation.angle_to(&reference.rotation) < 1e-12);
}

/// The rest of each of `designs` standing at the bend's first flexion, with
/// the other leg pushing on nothing, every contact pressing and the
/// patella seated.
fn assert_stands_seated(designs: &[&str]) {
    use knee_models::model::extension::coordinate;
    for &design in designs {
        let files = Files {
            implant: Files::implant_path(design),
            ..Files::bend_defaults()
        };
        let knee = Knee::load(&files).unwrap_or_else(|e| panic!("{design} stands: {e}"));
        let s = start(&knee).expect("rests");
        let bw = knee.body_weight();
        let c = contacts(&knee, &s.sample(&knee).unwrap());
        assert!(c.ml.abs() < 1e-5 * bw, "{design}: the other leg pushes with {} N", c.ml);
        assert!(c.tf.iter().chain(&c.pf).all(|f| *f > 0.0), "{design}: {c:?}");
        // Seated: tilted no more than the seed's designs tilt in the bend
        // (-2..5°, seed L1076) give or take 5°, and in its groove; the
        // quadriceps pull.
        let tilt = s.x[coordinate::patella_tilt].to_degrees();
        assert!((-7.0..10.0).contains(&tilt), "{design}: patella tilt {tilt}°");
        let shift = (knee
            .body_states(&s.x)
            .get(knee_models::params::Body::Pat)
            .pose
            .translation
            .vector
            - knee.tissues.reference[knee_models::params::Body::Pat.index()]
                .translation
                .vector)
            .z;
        assert!(
            shift.abs() < 5e-3,
            "{design}: the patella {} mm off its groove",
            1e3 * shift
        );
        assert!(s.drive[0] > 0.0, "{design}: Q_T {} N", s.drive[0]);
    }
}

#[test]
fn the_acl_retaining_designs_stand_with_the_patella_seated() {
    // Newton's method throws their patella off the groove from the first
    // guess (its spin and ML shift nearly singular there); relaxed by
    // pseudo-transient continuation it seats, and the leg stands with the
    // other leg pushing on nothing.
    assert_stands_seated(&["axiom_aclr", "hermes_aclr", "preproduction_aclr"]);
}

#[test]
fn the_teletibia_stands_seated_at_its_designs_first_flexion() {
    // Without its cruciates it has no standing rest below about 7.1°; its
    // `[design.bend]` starts the bend at 10° instead of the simulation's 5°.
    assert_stands_seated(&["teletibia"]);
    let knee = Knee::load(&Files {
        implant: Files::implant_path("teletibia"),
        ..Files::bend_defaults()
    })
    .expect("the Teletibia stands");
    let s = start(&knee).expect("rests");
    assert!(
        (s.x[0].to_degrees() - 10.0).abs() < 1e-9,
        "starts at {}°",
        s.x[0].to_degrees()
    );
}

#[test]
#[ignore = "issue 22: placed by `knee implant balance`, the NKII designs stand with a tensile \
            patellofemoral contact (CPE medial -0.005 BW, since the stand walks up from 4 deg; \
            UCPE -0.037 BW); drawn on the joint line they stood"]
fn the_natural_knee_ii_designs_stand_with_the_patella_seated() {
    assert_stands_seated(&["nkii_cpe", "nkii_ucpe"]);
}

#[test]
fn the_hips_rotational_stiffness_restores_the_femurs_turn() {
    // Upright with no lean the trunk is square to the foot, so turning the
    // knee by θ turns the femur by -θ relative to the trunk, and the hip's
    // generalized force on the knee's rotation is -k θ at any θ (the model
    // measures the turn by atan2 of the turned axes, exactly θ).
    use knee_models::model::BendHost;
    let (knee, _) = bend();
    let Equations::Bend(p, pre) = &knee.equations else {
        panic!("the bend's equations")
    };
    let host = BendHost::new(&knee.host, pre);
    let rotation = knee_models::model::extension::coordinate::rotation;
    let pat = knee.tissues.reference[Body::Pat.index()].translation.vector;
    for theta in [-0.2f64, 0.05, 0.3] {
        let mut q = [0.0; NQ];
        q[9..12].copy_from_slice(pat.as_slice());
        q[rotation] = theta;
        let u = [0.0; NU];
        let force = |k: f64| {
            let p = dkb::Params {
                k_hip_rotation: k,
                ..(**p).clone()
            };
            dkb::mass_forcing(&p, &host, 0.0, &q, &u, &[0.0; dkb::NR]).1[rotation]
        };
        let k = p.k_hip_rotation;
        let by_hip = force(k) - force(0.0);
        assert!(
            (by_hip + k * theta).abs() < 1e-9 * k,
            "θ = {theta}: {by_hip} against {}",
            -k * theta
        );
    }
}

#[test]
fn a_foot_turned_for_a_neutral_hip_starts_the_thigh_facing_the_trunk() {
    // The normal knee rests with its tibia turned on the femur, so with the
    // foot pointing forward the thigh starts turned on the trunk; turned
    // for a neutral hip, the foot takes that turn and the femur faces the
    // trunk, with the other leg still pushing on nothing.
    use knee_models::params::simulation::FootTurn;
    let dir = std::env::temp_dir().join(format!("kane-bend-foot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let defaults = Files::bend_defaults();
    let text = knee_models::params::shipped::read_to_string(&defaults.simulation).unwrap();
    let simulation = dir.join("simulation.toml");
    std::fs::write(
        &simulation,
        text.replace("hip_ml = [0.0]", "hip_ml = [0.0]\nfoot_turn = \"hip_neutral\""),
    )
    .unwrap();
    let turned = Knee::load(&Files {
        simulation,
        ..defaults.clone()
    })
    .expect("stands with the foot turned");
    assert_eq!(
        turned.simulation.prescribed.as_ref().unwrap().foot_turn,
        FootTurn::HipNeutral
    );
    let hip_rotation = |knee: &Knee, s: &Start| outputs(knee, s)[index_of(&dkb::OUTPUTS, "hip_rotation")];
    let (forward, s) = bend();
    let before = hip_rotation(&forward, &s);
    assert!(
        before.abs() > 1f64.to_radians(),
        "the thigh starts turned by {before} rad"
    );
    let s = start(&turned).expect("rests");
    let after = hip_rotation(&turned, &s);
    assert!(after.abs() < 1e-8, "the thigh still turned by {after} rad");
    let c = contacts(&turned, &s.sample(&turned).unwrap());
    assert!(
        c.ml.abs() < 1e-5 * turned.body_weight(),
        "the other leg pushes with {} N",
        c.ml
    );
    // The tibia stands turned as prescribed: the ground's force from its own
    // balance, turned into N through that turn, is the model's.
    ground_balances(&turned, &s);
    // The foot turned the other way from the thigh; by more, as the knee's
    // rest turns with it (2026-12-24: thigh -2.4° with the foot forward,
    // foot +8.3° for a neutral hip).
    let Equations::Bend(_, p) = &turned.equations else {
        panic!("the bend's equations")
    };
    let foot = p.tibia_rotation.coefficients[0];
    assert!(
        foot * before < 0.0 && foot.abs() > before.abs(),
        "foot {foot} rad for a thigh turned {before}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_record_names_each_outputs_frame_apart_from_its_units() {
    // Every model output is a column, its frame spelled out: a force in
    // frame N must not read as a force in newtons.
    use knee_models::extension::record::Recorder;
    let (knee, _) = bend();
    let columns = Recorder::new(&knee, knee_models::extension::run::motion(&knee)).columns();
    for c in [
        "hip_force_x_in_N",
        "trunk_torque_z_in_N",
        "pelvis_omega_y_in_F",
        "hip_rotation",
    ] {
        assert!(columns.iter().any(|k| k == c), "no column {c} in {columns:?}");
    }
    assert!(
        !columns.iter().any(|k| k.ends_with("_N") && !k.ends_with("_in_N")),
        "{columns:?}"
    );
}
