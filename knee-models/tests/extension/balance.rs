//! Newton's second law for the patella at the end of the normal knee's
//! extension: the patellofemoral forces the run reports (each a multiplier
//! times its gap's gradient), the tissue forces on the patella and its
//! weight against its mass times its acceleration, each found apart from
//! the solve, with the patellofemoral joint's translational damper. No
//! other load enters the patella's translation: its prescribed flexion is
//! held by a torque, which puts no force on it, and so are its angles'
//! dampers.

use nalgebra::Vector3;

use knee_models::extension::run::{LegSample, contacts, run, start};
use knee_models::extension::{Files, Knee, Leg};
use knee_models::model::extension::{Host, MULTIPLIERS, NX};
use knee_models::params::Body;
use knee_models::tissue::ElementKind;

/// The row of the multiplier named `name`.
fn row(name: &str) -> usize {
    MULTIPLIERS
        .iter()
        .position(|m| *m == name)
        .unwrap_or_else(|| panic!("a multiplier {name}"))
}

/// The constraint force on a patellar contact point at `d` (femur frame,
/// from the trochlea's reference point): the multiplier times the gap's
/// gradient, `gap(partials, x, y, z)` being the surface's gap.
fn contact_force(lambda: f64, gap: impl Fn(f64, f64, f64) -> [f64; 3], d: [f64; 3]) -> Vector3<f64> {
    let [x, y, z] = d;
    lambda * Vector3::from(gap(x, y, z))
}

/// The patella's acceleration in sample `s`: its velocity's derivative
/// along the state's rate, by central differences.
fn patella_acceleration(knee: &Knee, s: &LegSample) -> Vector3<f64> {
    let velocity = |k: f64| {
        let x: [f64; NX] = std::array::from_fn(|i| s.x[i] + k * s.dx[i]);
        knee.body_states(&x).get(Body::Pat).velocity
    };
    let step = 1e-6;
    (velocity(step) - velocity(-step)) / (2.0 * step)
}

#[test]
fn the_patellofemoral_contacts_balance_the_tissues_on_the_patella_at_full_extension() {
    let knee = Knee::load(&Files::extension_defaults()).expect("the shipped files load");
    let rest = start(&knee).expect("a rest state at 90°");
    let mut last: Option<LegSample> = None;
    run(&knee, &rest, |s| last = Some(*s)).expect("the run completes");
    let s = last.expect("samples");
    assert!(s.x[0].abs() < 1e-6, "ends at full extension: {} rad", s.x[0]);
    let bw = knee.body_weight();

    let c = contacts(&knee, &s);
    let host = &knee.host;
    let [medial, lateral] = c.pf_points;
    let on_patella = contact_force(
        s.lambda[row("pf_medial")],
        |x, y, z| host.trochlea_medial_gap(x, y, z).gradient,
        medial,
    ) + contact_force(
        s.lambda[row("pf_lateral")],
        |x, y, z| host.trochlea_lateral_gap(x, y, z).gradient,
        lateral,
    );

    let (_, loads) = Leg::new(&knee).tissue_loads(&s.x, &s.r);
    let on_pat = |keep: &dyn Fn(&ElementKind) -> bool| -> Vector3<f64> {
        loads
            .loads
            .iter()
            .filter(|l| l.body == Body::Pat && keep(&knee.tissues.elements[l.element].kind))
            .map(|l| l.force)
            .sum()
    };
    let tissues = on_pat(&|_| true);
    let quadriceps = on_pat(&|k| matches!(k, ElementKind::Quadriceps { .. }));
    // As `extension_leg.kane` has it: -g (sin θ F.x + cos θ F.y), θ the
    // thigh's angle from vertical (seated, 90°: along the femur's -x).
    let p = knee.extension_params().expect("the extension");
    let theta = p.thigh_angle;
    let weight = -p.g * p.m_patella * Vector3::new(theta.sin(), theta.cos(), 0.0);

    // Near full extension the patella still rings from side to side after
    // snapping laterally at 9.7° (±1.4 mm at about 25 Hz), so its inertia
    // is not negligible.
    let inertia = p.m_patella * patella_acceleration(&knee, &s);
    // As `knee_dampers.kane` has it: -c times the origin's velocity in the femur.
    let velocity = knee.body_states(&s.x).get(Body::Pat).velocity;
    let damper = -p.c_patellofemoral_translation * velocity;
    let residual = (on_patella + tissues + weight + damper - inertia).norm();
    assert!(
        residual < 1e-6 * bw,
        "unbalanced by {residual} N ({} BW); m a is {} N",
        residual / bw,
        inertia.norm()
    );
    // The reported magnitudes are those forces' own, each along its
    // surface's normal, so they add to at least their vector sum.
    let reported = c.pf[0] + c.pf[1];
    assert!(
        reported >= on_patella.norm() * (1.0 - 1e-9),
        "{reported} N against {}",
        on_patella.norm()
    );
    assert!(
        reported < 1.5 * on_patella.norm(),
        "two contacts far apart in direction: {reported} N"
    );
    // The quadriceps and the rest (the patellar ligament above all) do not
    // pull along one line, so the femur must take the difference.
    let angle = quadriceps.angle(&-(tissues - quadriceps)).to_degrees();
    println!(
        "at 0°: PF {:.3} BW reported, {:.3} BW as one vector; quadriceps {:.3} BW, the other tissues {:.3} BW, {angle:.1}° off its line; m a {:.3} BW; unbalanced {:.1e} BW",
        reported / bw,
        on_patella.norm() / bw,
        quadriceps.norm() / bw,
        (tissues - quadriceps).norm() / bw,
        inertia.norm() / bw,
        residual / bw
    );
    assert!(angle > 5.0, "the lines are {angle}° apart");
}
