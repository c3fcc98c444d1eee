//! Polar surfaces and the contact gap: derivatives against finite differences,
//! and the gap against the geometry it stands for.

use knee_models::geometry::poly::Poly2;
use knee_models::geometry::{Axis, BicubicHeight, PolarSurface, PolyHeight, Radius, Surface, SurfaceDef, SurfaceFrame};
use nalgebra::Vector3;

const H: f64 = 1e-6;
const TOL: f64 = 1e-6;

fn close(what: &str, got: f64, want: f64) {
    assert!(
        (got - want).abs() <= TOL * (1.0 + want.abs()),
        "{what}: analytic {got}, difference {want}"
    );
}

/// A trochlea-like radius about the femur's z axis: 21 mm at the groove
/// (w = 0), rising on both facets, with a sagittal bulge.
fn radius_poly() -> Poly2 {
    // 1, φ, w, φ², φ w, w², φ³, φ² w, φ w², w³
    Poly2::new(3, vec![0.021, 0.001, 0.05, -0.0005, 0.04, 6.0, 0.0001, -0.3, 2.0, 40.0]).unwrap()
}

fn femur_frame() -> SurfaceFrame {
    SurfaceFrame::new(Vector3::new(0.02, 0.009, 0.003), Axis::X, Axis::Z, Axis::Y).unwrap()
}

fn polar() -> PolarSurface {
    PolarSurface {
        frame: femur_frame(),
        radius: Radius::Poly(radius_poly()),
    }
}

/// `(φ, w)` from anterior (0) round to posterior-distal (-2.2 rad).
const POLAR_POINTS: [(f64, f64); 5] = [
    (0.3, 0.004),
    (0.0, -0.006),
    (-0.9, 0.008),
    (-1.6, -0.003),
    (-2.2, 0.002),
];

#[test]
fn polar_normal_and_radius_derivatives_match_differences() {
    let s = polar();
    let d: [&[u8]; 2] = [&[0], &[1]];
    for (a, b) in POLAR_POINTS {
        let at = |k: usize, e: f64| if k == 0 { (a + e, b) } else { (a, b + e) };
        close("unit normal", Vector3::from(s.normal(&[], a, b)).norm(), 1.0);
        for k in 0..2 {
            let ((ap, bp), (am, bm)) = (at(k, H), at(k, -H));
            close(
                "∂R",
                s.height(d[k], a, b),
                (s.height(&[], ap, bp) - s.height(&[], am, bm)) / (2.0 * H),
            );
            let (np, nm) = (s.normal(&[], ap, bp), s.normal(&[], am, bm));
            let got = s.normal(d[k], a, b);
            for c in 0..3 {
                close(
                    &format!("∂n{c}/∂{k} at ({a}, {b})"),
                    got[c],
                    (np[c] - nm[c]) / (2.0 * H),
                );
            }
            for (j, dj) in d.iter().enumerate() {
                let dd: &[u8] = if j == k { &[k as u8, k as u8] } else { &[0, 1] };
                let got = s.normal(dd, a, b);
                let (dp, dm) = (s.normal(dj, ap, bp), s.normal(dj, am, bm));
                for c in 0..3 {
                    close(&format!("∂²n{c}/∂{k}∂{j}"), got[c], (dp[c] - dm[c]) / (2.0 * H));
                }
            }
        }
    }
}

#[test]
fn polar_normal_is_outward_and_normal_to_the_surface() {
    let s = polar();
    for (a, b) in POLAR_POINTS {
        let n = Vector3::from(s.normal(&[], a, b));
        let tangent_phi = (s.point(a + H, b) - s.point(a - H, b)) / (2.0 * H);
        let tangent_w = (s.point(a, b + H) - s.point(a, b - H)) / (2.0 * H);
        assert!(n.dot(&tangent_phi).abs() < 1e-8 * tangent_phi.norm());
        assert!(n.dot(&tangent_w).abs() < 1e-8 * tangent_w.norm());
        // Outward: away from the axis.
        let out = s.point(a, b) - s.frame.reference;
        assert!(n.dot(&out) > 0.0, "inward normal at ({a}, {b})");
        // The coordinates of the surface point give back (φ, w, R).
        let c = s.coordinates(&s.point(a, b));
        close("φ", c.x, a);
        close("w", c.y, b);
        close("r", c.z, s.height(&[], a, b));
    }
}

fn check_gap(s: &SurfaceDef, points: &[Vector3<f64>]) {
    for p in points {
        let g = s.gap(p).expect("a gap");
        for k in 0..3 {
            let e = Vector3::ith(k, H);
            let (gp, gm) = (s.gap(&(p + e)).unwrap(), s.gap(&(p - e)).unwrap());
            close(&format!("∂g/∂{k}"), g.d[k], (gp.v - gm.v) / (2.0 * H));
            close(&format!("∂g/∂{k} (select)"), g.select(&[k as u8]), g.d[k]);
            for j in 0..3 {
                close(&format!("∂²g/∂{k}∂{j}"), g.dd[(k, j)], (gp.d[j] - gm.d[j]) / (2.0 * H));
                close("select", g.select(&[k as u8, j as u8]), g.dd[(k, j)]);
            }
        }
        assert!(g.select(&[3]).is_nan() && g.select(&[0, 1, 2]).is_nan());
    }
}

#[test]
fn polar_gap_is_distance_from_axis_less_radius_and_its_derivatives_match() {
    let s = SurfaceDef::Polar(polar());
    let pts: Vec<Vector3<f64>> = POLAR_POINTS
        .iter()
        .map(|&(a, b)| polar().point(a, b) + Vector3::new(0.0004, -0.0007, 0.0002))
        .collect();
    check_gap(&s, &pts);
    for (a, b) in POLAR_POINTS {
        let on = polar().point(a, b);
        assert!(s.gap(&on).unwrap().v.abs() < 1e-15);
        // The gradient is along the normal, and 0.1 mm out along it is 0.1 mm
        // times |∇g| of gap, to first order.
        let n = Vector3::from(polar().normal(&[], a, b));
        let at = s.gap(&on).unwrap();
        assert!((at.d.normalize() - n).norm() < 1e-12);
        let g = s.gap(&(on + n * 1e-4)).unwrap();
        assert!((g.v / at.d.norm() - 1e-4).abs() < 1e-6, "gap {} at ({a}, {b})", g.v);
    }
}

#[test]
fn height_gaps_match_their_heights_and_differences() {
    let frame = SurfaceFrame::new(Vector3::new(0.004, -0.0236, -0.019), Axis::X, Axis::Z, Axis::Y).unwrap();
    let poly = SurfaceDef::Height(PolyHeight {
        frame: frame.clone(),
        height: radius_poly(),
    });
    let f = |u: f64, w: f64| 8.0 * u * u + 3.0 * w * w - 0.5 * u * w + 200.0 * u.powi(3);
    let us: Vec<f64> = (0..9).map(|i| -0.012 + 0.003 * i as f64).collect();
    let ws: Vec<f64> = (0..7).map(|j| -0.009 + 0.003 * j as f64).collect();
    let heights: Vec<Vec<f64>> = ws.iter().map(|&w| us.iter().map(|&u| f(u, w)).collect()).collect();
    let grid = SurfaceDef::Grid(BicubicHeight::new(frame.clone(), us, ws, &heights).unwrap());
    // Off the grid's knot lines, where its second derivatives jump.
    let local = [
        (0.0013, 0.0011, 0.001),
        (-0.0071, 0.0043, -0.002),
        (0.0052, -0.0062, 0.0),
    ];
    let pts: Vec<Vector3<f64>> = local
        .iter()
        .map(|&(u, w, n)| frame.point_to_body(&Vector3::new(u, w, n)))
        .collect();
    for s in [&poly, &grid] {
        check_gap(s, &pts);
        for (p, &(u, w, n)) in pts.iter().zip(&local) {
            close("gap = n - h", s.gap(p).unwrap().v, n - s.height(&[], u, w));
        }
    }
}
