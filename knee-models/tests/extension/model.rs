//! The generated extension model (`models/extension.kane`, compiled by
//! `build.rs`) against kane's interpreter, with a smooth synthetic geometry
//! as its host: the mass matrix, forcing, constraint terms, accelerations
//! and contact multipliers agree at random states; and a drifted pose is
//! projected back onto the six contact and drive constraints.

use kane_codegen::eval::{Env, Values, WithHost, eval_many};
use kane_codegen::{ExtFn, Symbol};
use kane_runtime::Dynamics;
use knee_models::model::extension as g;

/// `d^n/dx^n` of `Σ c_k x^k`.
fn poly(c: &[f64], x: f64, n: usize) -> f64 {
    c.iter()
        .enumerate()
        .skip(n)
        .map(|(k, ck)| ck * ((k - n + 1)..=k).map(|j| j as f64).product::<f64>() * x.powi((k - n) as i32))
        .sum()
}

/// A knee-sized geometry in closed form: femoral and patellar contact
/// paths as polynomials in flexion, and bowl-shaped tibial and trochlear
/// surfaces. Only the smoothness matters here, not the anatomy.
struct Synthetic;

impl Synthetic {
    fn path(name: &str, axis: usize) -> Option<[f64; 3]> {
        // Coefficients of x, y, z in flexion.
        let side = if name.contains("medial") { -1.0 } else { 1.0 };
        Some(match (name, axis) {
            (n, 0) if n.starts_with("femur") => [0.012, -0.02, 0.004],
            (n, 1) if n.starts_with("femur") => [-0.021, 0.001, 0.003],
            (n, 2) if n.starts_with("femur") => [0.022 * side, 0.001, 0.0],
            (n, 0) if n.starts_with("patella") => [-0.008, 0.001, 0.0],
            (n, 1) if n.starts_with("patella") => [0.0, -0.002, 0.0],
            (n, 2) if n.starts_with("patella") => [0.012 * side, 0.0, 0.0005],
            _ => return None,
        })
    }

    /// A bowl `n = c + ka a²/2 + kb b²/2` as `(c, ka, kb, [a, b, n])`: its
    /// constant, curvatures, and the coordinate indices of its in-plane axes
    /// and its normal.
    fn surface(name: &str) -> Option<(f64, f64, f64, [usize; 3])> {
        match name {
            "tibia_medial_gap" | "tibia_lateral_gap" => Some((-0.002, 6.0, 4.0, [0, 2, 1])),
            "trochlea_medial_gap" | "trochlea_lateral_gap" => Some((0.045, 2.0, 8.0, [1, 2, 0])),
            _ => None,
        }
    }

    fn path_point(&self, name: &str, partials: &[u8], theta: f64) -> [f64; 3] {
        std::array::from_fn(|axis| poly(&Self::path(name, axis).expect("a path"), theta, partials.len()))
    }

    /// The gap `p[n] - bowl(p[a], p[b])`, or a partial in the point's coordinates.
    fn gap(&self, name: &str, partials: &[u8], p: [f64; 3]) -> f64 {
        let (c, ka, kb, [ia, ib, n]) = Self::surface(name).expect("a surface");
        let mut sorted = partials.to_vec();
        sorted.sort();
        match sorted.as_slice() {
            [] => p[n] - c - ka * p[ia] * p[ia] / 2.0 - kb * p[ib] * p[ib] / 2.0,
            [k] if *k as usize == n => 1.0,
            [k] if *k as usize == ia => -ka * p[ia],
            [k] if *k as usize == ib => -kb * p[ib],
            [j, k] if j == k && *k as usize == ia => -ka,
            [j, k] if j == k && *k as usize == ib => -kb,
            _ => 0.0,
        }
    }

    fn patella_flexion(&self, partials: &[u8], theta: f64) -> f64 {
        poly(&[0.05, 0.7, 0.02], theta, partials.len())
    }
}

impl Env for Synthetic {
    fn symbol(&self, _: Symbol) -> Option<f64> {
        None
    }

    fn external(&self, f: ExtFn, partials: &[u8], args: &[f64]) -> Option<f64> {
        let name = f.name();
        if name == "patella_flexion_of" {
            return Some(self.patella_flexion(partials, args[0]));
        }
        if Self::surface(&name).is_some() {
            return Some(self.gap(&name, partials, [args[0], args[1], args[2]]));
        }
        let (path, axis) = name.rsplit_once('_')?;
        let axis = ["x", "y", "z"].iter().position(|a| *a == axis)?;
        Some(poly(&Self::path(path, axis)?, args[0], partials.len()))
    }
}

/// A path's point and its first two derivatives, shaped as the jets'
/// `value`, `gradient` and `hessian`.
type PathJet = ([f64; 3], [[f64; 3]; 1], [[[f64; 3]; 1]; 1]);

impl Synthetic {
    /// A path's jet: the point and its first two derivatives.
    fn path_jet(&self, name: &str, theta: f64) -> PathJet {
        let d = |partials: &[u8]| self.path_point(name, partials, theta);
        (d(&[]), [d(&[0])], [[d(&[0, 0])]])
    }

    /// A surface's jet: the gap, its gradient and its Hessian, each entry
    /// the partial the interpreter asks for.
    fn gap_jet(&self, name: &str, p: [f64; 3]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
        let d = |partials: &[u8]| self.gap(name, partials, p);
        let i = |i: usize| i as u8;
        (
            d(&[]),
            std::array::from_fn(|a| d(&[i(a)])),
            std::array::from_fn(|a| std::array::from_fn(|b| d(&[i(a), i(b)]))),
        )
    }
}

/// The generated `Host` method `$f` returning `$jet` from `Synthetic`'s
/// `$answer` of the function's name and arguments.
macro_rules! jets {
    ($($f:ident($($a:ident),*) -> $jet:ident = $answer:ident($arg:expr);)*) => {
        impl g::Host for Synthetic {
            $(fn $f(&self, $($a: f64),*) -> g::$jet {
                let (value, gradient, hessian) = self.$answer(stringify!($f), $arg);
                g::$jet { value, gradient, hessian }
            })*
            fn patella_flexion_of(&self, flexion: f64) -> g::PatellaFlexionOfJet {
                let d = |partials: &[u8]| self.patella_flexion(partials, flexion);
                g::PatellaFlexionOfJet { value: d(&[]), gradient: [d(&[0])], hessian: [[d(&[0, 0])]] }
            }
        }
    };
}

jets! {
    femur_medial_path(flexion) -> FemurMedialPathJet = path_jet(flexion);
    femur_lateral_path(flexion) -> FemurLateralPathJet = path_jet(flexion);
    patella_medial_path(flexion) -> PatellaMedialPathJet = path_jet(flexion);
    patella_lateral_path(flexion) -> PatellaLateralPathJet = path_jet(flexion);
    tibia_medial_gap(x, y, z) -> TibiaMedialGapJet = gap_jet([x, y, z]);
    tibia_lateral_gap(x, y, z) -> TibiaLateralGapJet = gap_jet([x, y, z]);
    trochlea_medial_gap(x, y, z) -> TrochleaMedialGapJet = gap_jet([x, y, z]);
    trochlea_lateral_gap(x, y, z) -> TrochleaLateralGapJet = gap_jet([x, y, z]);
}

/// A pose near contact at 60° of flexion, with speeds.
fn pose(k: usize) -> [f64; g::NX] {
    let s = g::State {
        flexion: 1.05 + 0.01 * k as f64,
        adduction: 0.01,
        rotation: -0.02,
        tibia_x: 0.001,
        tibia_y: -0.02,
        tibia_z: 0.0005,
        patella_flexion: 0.8,
        patella_x: 0.04,
        patella_y: 0.01,
        patella_z: 0.001,
        flexion_rate: -1.0,
        rotation_rate: 0.1,
        tibia_x_rate: 0.01,
        patella_spin_rate: 0.05,
        ..Default::default()
    };
    s.to_array()
}

fn agree(what: &str, generated: &[f64], interpreted: &[f64]) {
    assert_eq!(generated.len(), interpreted.len(), "{what}");
    for (k, (a, b)) in generated.iter().zip(interpreted).enumerate() {
        assert!(
            (a - b).abs() <= 1e-10 * b.abs().max(1.0),
            "{what}[{k}]: generated {a}, interpreted {b}"
        );
    }
}

#[test]
fn generated_extension_agrees_with_the_interpreter() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/extension.kane");
    let checked = kane_dsl::check_file(std::path::Path::new(path)).expect("reads");
    let b = kane_codegen::model::build(checked.model.as_ref().expect("checks")).expect("builds");
    let p = g::Params::default();
    let json: toml::Table = toml::from_str(&toml::to_string(&p).expect("serializes")).expect("parses");
    let host = Synthetic;
    for k in 0..5 {
        let x = pose(k);
        let r: [f64; g::NR] = std::array::from_fn(|i| 3.0 * (i as f64 - 5.0));
        let mut v = Values::new();
        for &c in &b.constants {
            v.set(c, json[&c.name()].as_float().expect("a number"));
        }
        let eq = &b.equations;
        for (s, value) in eq.coordinates.iter().chain(&eq.speeds).zip(x) {
            v.set(*s, value);
        }
        for (s, value) in b.inputs.iter().zip(r) {
            v.set(*s, value);
        }
        v.set(b.time, 0.0);
        let env = WithHost {
            values: &v,
            host: &host,
        };
        let (q, u) = g::split(&x);
        let (m, f) = g::mass_forcing(&p, &host, 0.0, &q, &u, &r);
        let m_ref: Vec<_> = eq.mass_matrix.iter().flatten().copied().collect();
        let rows: Vec<f64> = (0..g::NU)
            .flat_map(|i| (0..g::NU).map(move |j| (i, j)))
            .map(|ij| m[ij])
            .collect();
        agree("M", &rows, &eval_many(&m_ref, &env).expect("evaluates"));
        agree("f", f.as_slice(), &eval_many(&eq.forcing, &env).expect("evaluates"));
        let (_, _, c) = g::constraints(&p, &host, 0.0, &q, &u, &r);
        agree(
            "c",
            c.as_slice(),
            &eval_many(&eq.constraint_rhs, &env).expect("evaluates"),
        );
        let (dx, lambda) = g::rhs(&p, &host, 0.0, &x, &r).expect("solves");
        let ev = eq.evaluate(&env).expect("the interpreter solves");
        agree("u'", &dx[g::NQ..], ev.udot.as_slice());
        agree("contact forces", &lambda, ev.multipliers.as_slice());
    }
}

#[test]
fn a_drifted_pose_is_projected_onto_the_contacts() {
    let p = g::Params::default();
    let model = g::Model {
        params: &p,
        host: &Synthetic,
    };
    let mut x = pose(0);
    let r = [0.0; g::NR];
    let before = model.residuals(0.0, &x, &r);
    assert!(before.position > 1e-4, "the guess is off the surfaces: {before:?}");
    let after = model.project(0.0, &mut x, &r, 1e-12).expect("projects");
    assert!(after.max() <= 1e-12, "{after:?}");
    let (q, _) = g::split(&x);
    let (gap, _) = g::position_constraints(&p, &Synthetic, 0.0, &q);
    assert!(gap.iter().all(|v| v.abs() <= 1e-12), "{gap:?}");
    // The patella's flexion follows the knee's, as prescribed.
    let s = g::State::from_array(&x);
    assert!((s.patella_flexion - Synthetic.patella_flexion(&[], s.flexion)).abs() < 1e-12);
}
