//! The tissue loads reach the extension model through six resultant inputs
//! per moving body. Checked by virtual work: the generalized forces the
//! generated equations make of the resultants equal the sum, over every
//! point load of the normal knee's ligaments and muscles, of the force
//! times the partial velocity of its point (here `∂p/∂q`, by central
//! differences of the body poses, since `q' = u`).

use knee_models::model::extension as g;
use knee_models::model::{Equations, ImplantHost, InputSlots, Resultants, resultant_wrenches};
use knee_models::params::{Muscle, Subject, TissueFile, data_dir};
use knee_models::tissue::{Drive, QuadDrive, TissueSet};
use nalgebra::Point3;

/// The medial-pivot implant as the extension's host, the patella flexing
/// at 0.7 of the knee's flexion.
fn implant_host(p: &g::Params) -> ImplantHost {
    let file = knee_models::geometry::GeometryFile::load(data_dir().join("implants/medial_pivot.toml")).expect("file");
    ImplantHost::new(
        &file,
        1.0,
        &p.into(),
        knee_models::geometry::poly::Poly1 {
            coefficients: vec![0.0, 0.7],
        },
    )
    .expect("host")
}

#[test]
fn resultant_inputs_do_the_work_of_the_point_loads() {
    let subject = Subject::load(data_dir().join("subjects/normal.toml")).expect("subject");
    let tissues = TissueFile::load(data_dir().join("tissues/normal.toml")).expect("tissues");
    let set = TissueSet::build(&tissues, &subject).expect("builds");
    let p = g::Params::default();
    let host = implant_host(&p);
    let equations = Equations::Extension(p.clone());
    let body_states = |x: &[f64; g::NX], reference| equations.body_states(&host, x, reference);
    let drive = Drive {
        quadriceps: QuadDrive::new(
            120.0,
            &[
                (Muscle::VL, 0.5),
                (Muscle::VI, 4.0),
                (Muscle::RF, 0.9),
                (Muscle::VM, 0.5),
            ]
            .into(),
        ),
    };
    let pat = set.reference[knee_models::params::Body::Pat.index()].translation.vector;
    for degrees in [10.0f64, 45.0, 85.0] {
        let s = g::State {
            flexion: degrees.to_radians(),
            adduction: 0.02,
            rotation: -0.05,
            tibia_x: -0.002,
            tibia_y: -0.004,
            tibia_z: 0.001,
            patella_flexion: 0.7 * degrees.to_radians(),
            patella_tilt: 0.03,
            patella_spin: -0.02,
            patella_x: pat.x,
            patella_y: pat.y - 0.01,
            patella_z: pat.z,
            // Moving, so that the ligaments' damping is in the loads and a
            // slack one's rate is not zero.
            flexion_rate: -0.8,
            rotation_rate: 0.3,
            tibia_y_rate: 0.01,
            patella_tilt_rate: -0.4,
            ..Default::default()
        };
        let x = s.to_array();
        let states = body_states(&x, &set.reference);
        let loads = set.evaluate(&states, &drive);
        assert!(loads.loads.len() > 20, "{degrees}°: most elements pull");
        let w = resultant_wrenches(&loads.loads, &states);
        let r: [f64; g::NR] = InputSlots::new(&g::INPUTS).fill(&w);
        // The leg's right-hand side gathers the same loads without the
        // vectors, and without the slack ligaments' velocities.
        assert!(
            loads.reports.iter().any(|r| r.strain.is_some_and(|e| e < 0.0)),
            "{degrees}°: a ligament is slack"
        );
        let mut gathered = Vec::new();
        set.each_load(&states, &drive, |l, _| gathered.push(l));
        assert_eq!(gathered, loads.loads, "{degrees}°");
        let mut resultants = Resultants::new(&states);
        gathered.iter().for_each(|l| resultants.add(l));
        assert_eq!(resultants.wrenches, w, "{degrees}°");
        let (q, u) = g::split(&x);
        let (_, with) = g::mass_forcing(&p, &host, 0.0, &q, &u, &r);
        let (_, without) = g::mass_forcing(&p, &host, 0.0, &q, &u, &[0.0; g::NR]);
        let generalized = with - without;
        for j in 0..g::NQ {
            let h = 1e-7;
            let at = |d: f64| {
                let mut y = x;
                y[j] += d;
                body_states(&y, &set.reference)
            };
            let (hi, lo) = (at(h), at(-h));
            let direct: f64 = loads
                .loads
                .iter()
                .map(|l| {
                    let p = |s: &knee_models::tissue::BodyStates| s.get(l.body).pose * Point3::from(l.point);
                    l.force.dot(&((p(&hi) - p(&lo)) / (2.0 * h)))
                })
                .sum();
            let scale = generalized.amax().max(1.0);
            assert!(
                (generalized[j] - direct).abs() < 1e-6 * scale,
                "{degrees}°, {}: equations {} vs point loads {direct}",
                g::COORDINATES[j],
                generalized[j]
            );
        }
    }
}

#[test]
fn body_angular_velocities_are_the_rates_of_their_orientations() {
    let subject = Subject::load(data_dir().join("subjects/normal.toml")).expect("subject");
    let tissues = TissueFile::load(data_dir().join("tissues/normal.toml")).expect("tissues");
    let set = TissueSet::build(&tissues, &subject).expect("builds");
    let p = g::Params::default();
    let (host, equations) = (implant_host(&p), Equations::Extension(p.clone()));
    let body_states = |x: &[f64; g::NX], reference| equations.body_states(&host, x, reference);
    let s = g::State {
        flexion: 0.8,
        adduction: 0.05,
        rotation: -0.1,
        patella_flexion: 0.6,
        patella_tilt: 0.04,
        patella_spin: 0.02,
        flexion_rate: -1.2,
        adduction_rate: 0.3,
        rotation_rate: 0.5,
        patella_flexion_rate: -0.9,
        patella_tilt_rate: 0.2,
        patella_spin_rate: -0.4,
        ..Default::default()
    };
    let x = s.to_array();
    let h = 1e-7;
    // The state a short time h later: q moved by h q' = h u.
    let later: [f64; g::NX] = std::array::from_fn(|i| if i < g::NQ { x[i] + h * x[g::NQ + i] } else { x[i] });
    let (now, next) = (body_states(&x, &set.reference), body_states(&later, &set.reference));
    for body in [knee_models::params::Body::Tibia, knee_models::params::Body::Pat] {
        let (a, b) = (now.get(body), next.get(body));
        // R(t + h) R(t)ᵀ = exp(h [ω]×).
        let delta = (b.pose.rotation * a.pose.rotation.inverse()).scaled_axis() / h;
        assert!(
            (delta - a.angular_velocity).amax() < 1e-6,
            "{body:?}: {delta} vs {}",
            a.angular_velocity
        );
    }
}
