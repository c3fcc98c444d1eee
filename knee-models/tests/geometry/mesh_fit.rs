//! Fitting surfaces to meshes of known shape, written as STL and read back, and to
//! the fixture cropped from the DM tibial insert.

use crate::mesh_common;

use std::f64::consts::PI;

use knee_models::geometry::{Axis, GeometryFile, RawGeometry, Surface, SurfaceDef, SurfaceFrame};
use knee_models::mesh::region::Region;
use knee_models::mesh::surface_fit::fit_surface;
use knee_models::mesh::{Mesh, Placement, parse_stl, read_stl};
use mesh_common::{fixture, height_mesh, polar_frame, polar_mesh, polar_radius, turn_y_180, underside};
use nalgebra::Vector3;

/// The tibial frame of the tests: reference point away from the origin, u = x,
/// w = z, normal = y.
fn frame() -> SurfaceFrame {
    SurfaceFrame::new(Vector3::new(0.01, -0.03, -0.02), Axis::X, Axis::Z, Axis::Y).unwrap()
}

/// A mesh of `h(u, w)` in the body frame of [`frame`], stored in mesh coordinates
/// turned 180° about y (as the DM insert is), with an underside 5 mm below.
fn stored_mesh(h: impl Fn(f64, f64) -> f64) -> Mesh {
    let f = frame();
    let body = height_mesh(
        0.012,
        24,
        h,
        |u, w, h| f.point_to_body(&Vector3::new(u, w, h)),
        Vector3::y(),
    );
    let both = Mesh {
        triangles: [
            body.triangles.clone(),
            underside(&body, Vector3::new(0.0, -0.005, 0.0)).triangles,
        ]
        .concat(),
    };
    let back = turn_y_180().inverse();
    both.map(|p| back * p)
}

fn placement() -> Placement {
    Placement {
        rotation_deg: [0.0, 180.0, 0.0],
        translation: [0.0; 3],
    }
}

fn region() -> Region {
    Region {
        frame: frame(),
        polar: false,
        u: [-0.012, 0.012],
        w: [-0.012, 0.012],
        h: None,
        min_normal: Some(0.5),
    }
}

/// Both storage formats, read back and placed in the body frame.
fn read_back(m: &Mesh) -> [Mesh; 2] {
    let b = parse_stl(&m.to_binary(), "b.stl").unwrap();
    let a = parse_stl(m.to_ascii("a").as_bytes(), "a.stl").unwrap();
    [placement().place(&b), placement().place(&a)]
}

#[test]
fn a_tilted_plane_recovers_its_coefficients_and_normal() {
    let (c0, cu, cw) = (0.002, 0.12, -0.08);
    for (k, mesh) in read_back(&stored_mesh(|u, w| c0 + cu * u + cw * w)).iter().enumerate() {
        let fit = fit_surface(mesh, &region()).unwrap();
        assert_eq!(fit.facets, 1152, "the underside is filtered out");
        // f32 storage rounds coordinates by ~2e-9 m; ASCII keeps them exact.
        let tol = if k == 0 { 1e-6 } else { 1e-12 };
        let h = fit.height.best();
        assert_eq!(h.degree, 1, "format {k}");
        for (got, want) in h.coefficients.iter().zip([c0, cu, cw]) {
            assert!((got - want).abs() < tol, "format {k}: {:?}", h.coefficients);
        }
        assert!(h.r2 > 1.0 - 1e-9);
        // n ∝ (-cu, -cw, 1): α = atan(cw'), β = asin(-cu/|.|) in the file's convention.
        let s = (1.0 + cu * cu + cw * cw).sqrt();
        let (alpha, beta) = ((cw / s).atan2(1.0 / s), (-cu / s).asin());
        let (a, b) = (fit.alpha.as_ref().unwrap().best(), fit.beta.as_ref().unwrap().best());
        assert_eq!((a.degree, b.degree), (1, 1), "format {k}");
        assert!(
            (a.coefficients[0] - alpha).abs() < tol * 100.0,
            "{} vs {alpha}",
            a.coefficients[0]
        );
        assert!(
            (b.coefficients[0] - beta).abs() < tol * 100.0,
            "{} vs {beta}",
            b.coefficients[0]
        );
        assert!(
            a.coefficients[1..]
                .iter()
                .chain(&b.coefficients[1..])
                .all(|c| c.abs() < tol * 1e4)
        );
    }
}

#[test]
fn a_sphere_cap_recovers_its_radius_and_normals() {
    let r = 0.05;
    let cap = |u: f64, w: f64| r - (r * r - u * u - w * w).sqrt();
    for mesh in read_back(&stored_mesh(cap)) {
        let fit = fit_surface(&mesh, &region()).unwrap();
        // A sphere is not a polynomial: the quartic term u⁴/(8R³) is 10 µm at the rim,
        // so a degree of at least 4 is chosen and fits to below 0.1 µm rms.
        let h = fit.height.best();
        assert!(h.degree >= 4, "degree {}", h.degree);
        assert!(h.rms < 1e-7, "rms {}", h.rms);
        // The degree-2 fit's curvature gives the radius within 3 % (over ±12 mm the
        // least-squares quadratic absorbs part of the quartic term: 48.8 mm).
        let q = fit.height.degree(2).unwrap();
        for c in [q.coefficients[3], q.coefficients[5]] {
            assert!((1.0 / (2.0 * c) - r).abs() < 0.03 * r, "radius {}", 1.0 / (2.0 * c));
        }
        assert!(q.coefficients[4].abs() < 1e-3);
        // The fitted angles reproduce the sphere's normals to 0.05°. The limit is the
        // mesh, not the fit: the two flat triangles of each 1 mm square tilt ±0.2°
        // about the true normal, and under that scatter the rule keeps β at degree 1,
        // leaving out its cubic term (0.016° at 6 mm).
        let raw = fit.to_raw("tibia", "angles", None, &placement());
        let mut g = knee_models::geometry::RawGeometry::default();
        g.surfaces.insert("cap".into(), raw);
        let g = GeometryFile::from_raw(g, "mem").unwrap();
        let s = g.surface("cap").unwrap();
        for (u, w) in [(0.0, 0.0), (0.006, -0.004), (-0.009, 0.007)] {
            let (a, b) = (u, w);
            let n = Vector3::from(s.normal(&[], a, b));
            let want = Vector3::new(-u, r - cap(u, w), -w).normalize();
            assert!(
                n.angle(&want) < 0.05_f64.to_radians(),
                "at ({u}, {w}): {}°",
                n.angle(&want).to_degrees()
            );
        }
    }
}

#[test]
fn a_cylinder_trough_has_no_coronal_angle_and_its_sagittal_radius() {
    // Axis along w (the DM insert's flat coronal trough): h = R - sqrt(R² - u²).
    let r = 0.06;
    let mesh = &read_back(&stored_mesh(|u, _| r - (r * r - u * u).sqrt()))[1];
    let fit = fit_surface(mesh, &region()).unwrap();
    let a = fit.alpha.as_ref().unwrap().best();
    assert_eq!(a.degree, 1);
    assert!(a.coefficients.iter().all(|c| c.abs() < 1e-12), "{:?}", a.coefficients);
    // β = asin(-u/R): slope -1/R at the centre.
    let b = fit.beta.as_ref().unwrap().best();
    assert!((b.coefficients[1] + 1.0 / r).abs() < 0.01 / r, "{:?}", b.coefficients);
    let q = fit.height.degree(2).unwrap();
    assert!((1.0 / (2.0 * q.coefficients[3]) - r).abs() < 0.01 * r);
    // No w dependence at any degree: every coefficient with a power of w is ~0.
    for f in &fit.height.fits {
        for ((_, j), c) in knee_models::geometry::poly::exponents2(f.degree).zip(&f.coefficients) {
            if j > 0 {
                assert!(c.abs() < 1e-6 * 10f64.powi(f.degree as i32), "degree {}: {c}", f.degree);
            }
        }
    }
}

#[test]
fn the_dm_insert_fixture_fits_a_58_mm_dish() {
    // The cropped medial dwell of the DM insert, placed as DM.osim places it in tibia_r.
    let placement = Placement {
        rotation_deg: [-177.007, 0.2078, -176.005],
        translation: [0.010001, -0.0400074, 0.00399948],
    };
    let mesh = placement.place(&read_stl(fixture("dm_insert_medial_crop.stl")).unwrap());
    let frame = SurfaceFrame::new(Vector3::new(0.0128, -0.03, -0.022), Axis::X, Axis::Z, Axis::Y).unwrap();
    let region = Region {
        frame,
        polar: false,
        u: [-0.008, 0.008],
        w: [-0.005, 0.005],
        h: None,
        min_normal: Some(0.5),
    };
    let fit = fit_surface(&mesh, &region).unwrap();
    assert!(fit.facets > 250, "{} facets", fit.facets);
    let h2 = fit.height.degree(2).unwrap();
    assert!(h2.r2 > 0.99 && h2.rms < 5e-5, "R² {} rms {}", h2.r2, h2.rms);
    assert!(fit.height.best().rms < 3e-5, "rms {}", fit.height.best().rms);
    // The data note (section 7.1) measured a 58 mm sagittal radius at the dwell point.
    let radius = 1.0 / (2.0 * h2.coefficients[3]);
    assert!((45e-3..75e-3).contains(&radius), "sagittal radius {radius}");
    // The sagittal normal angle varies smoothly and is well fitted.
    assert!(
        fit.beta.as_ref().unwrap().best().r2 > 0.98,
        "β R² {}",
        fit.beta.as_ref().unwrap().best().r2
    );
    let report = fit.report("dm_medial", "# ");
    assert!(report.contains("<- chosen") && report.lines().count() == 21, "{report}");
}

#[test]
fn the_real_dm_insert_when_present() {
    // Where ../shared is absent this checks nothing; the fixture test stands in.
    let Some(dir) = mesh_common::shared_meshes() else {
        return;
    };
    let placement = Placement {
        rotation_deg: [-177.007, 0.2078, -176.005],
        translation: [0.010001, -0.0400074, 0.00399948],
    };
    let mesh = placement.place(&read_stl(dir.join("DM_Tibial_Insert_contact.stl")).unwrap());
    // Both dwells, ±15 mm AP and ±10 mm ML about the points 26 mm either side of the
    // insert's centre (z = 4 mm in tibia_r).
    for z in [-0.022, 0.030] {
        let frame = SurfaceFrame::new(Vector3::new(0.0128, -0.03, z), Axis::X, Axis::Z, Axis::Y).unwrap();
        let region = Region {
            frame,
            polar: false,
            u: [-0.015, 0.015],
            w: [-0.01, 0.01],
            h: None,
            min_normal: Some(0.5),
        };
        let fit = fit_surface(&mesh, &region).unwrap();
        assert!(fit.facets > 2800, "{}", fit.facets);
        let best = fit.height.best();
        assert!(best.rms < 1.5e-5 && best.r2 > 0.9995, "rms {} R² {}", best.rms, best.r2);
        let h = knee_models::geometry::poly::Poly2::new(best.degree, best.coefficients.clone()).unwrap();
        // The data note (section 7.1) measured 58 mm medially and 59 mm laterally.
        let radius = 1.0 / h.eval(0.0, 0.0, 2, 0);
        assert!((0.055..0.062).contains(&radius), "sagittal radius {radius} at z = {z}");
        assert!(fit.beta.as_ref().unwrap().best().r2 > 0.998);
    }
}

#[test]
fn a_grid_sampled_from_a_sphere_cap_follows_the_sphere() {
    let r = 0.05;
    let cap = |u: f64, w: f64| r - (r * r - u * u - w * w).sqrt();
    let mesh = &read_back(&stored_mesh(cap))[1];
    // Nodes on the mesh's vertices sample the sphere exactly. (Nodes inside facets
    // would pick up their chord sag, up to (1 mm)²/(8 R) = 2.5 µm, and from node to
    // node that tilts the spline's normal by about 0.1°: a grid inherits its mesh.)
    let mut region = region();
    region.u = [-0.010, 0.010];
    region.w = [-0.010, 0.010];
    let grid = knee_models::mesh::surface_fit::sample_grid(mesh, &region, 0.001).unwrap();
    assert_eq!((grid.u.len(), grid.w.len()), (21, 21));
    let s = knee_models::geometry::BicubicHeight::new(frame(), grid.u, grid.w, &grid.heights).unwrap();
    for (u, w) in [(0.0, 0.0), (0.0041, -0.0063), (-0.0088, 0.0029)] {
        let (a, b) = (u, w);
        let h = s.height(&[], a, b);
        assert!(
            (h - cap(u, w)).abs() < 5e-6,
            "height at ({u}, {w}): {h} vs {}",
            cap(u, w)
        );
        let n = Vector3::from(s.normal(&[], a, b));
        let want = Vector3::new(-u, r - cap(u, w), -w).normalize();
        // The natural ends (zero curvature) bend the normal near the grid's edge.
        let tol: f64 = if u.abs().max(w.abs()) > 0.008 { 0.05 } else { 0.02 };
        assert!(
            n.angle(&want) < tol.to_radians(),
            "at ({u}, {w}): {}°",
            n.angle(&want).to_degrees()
        );
    }
    // A grid reaching past the mesh is refused, naming the uncovered node.
    region.u = [-0.02, 0.0];
    let e = knee_models::mesh::surface_fit::sample_grid(mesh, &region, 0.001)
        .unwrap_err()
        .to_string();
    assert!(e.contains("(u, w) = (-20.000, -10.000) mm"), "{e}");
}

fn polar_region(phi: [f64; 2]) -> Region {
    Region {
        frame: polar_frame(),
        polar: true,
        u: phi,
        w: [-0.01, 0.01],
        h: None,
        min_normal: Some(0.5),
    }
}

#[test]
fn a_polar_fit_recovers_the_radius_and_writes_it_with_the_offset() {
    let mesh = polar_mesh([-2.4, 0.4], 0.011, 40, polar_radius);
    let region = polar_region([-2.3, 0.3]);
    let mut fit = fit_surface(&mesh, &region).unwrap();
    // The inner wall faces the axis and is dropped; the box cuts the outer grid.
    assert!((2000..3200).contains(&fit.facets), "{} facets", fit.facets);
    assert!(fit.alpha.is_none() && fit.beta.is_none());
    let best = fit.height.best();
    assert_eq!(best.degree, 2, "{:?}", fit.height.fits);
    // The mesh is flat between its vertices, so the fit is exact at them.
    assert!(best.max_abs < 1e-9, "max residual {}", best.max_abs);
    fit.offset = 0.0025;
    let report = fit.report("polar", "# ");
    assert!(
        report.contains("radius (") && report.contains("+2.50 mm in radius"),
        "{report}"
    );
    let mut raw = RawGeometry::default();
    let entry = fit.to_raw("femur", "polar", Some("cylinder.stl"), &Placement::default());
    assert_eq!(entry.source.as_ref().unwrap().offset, Some(0.0025));
    raw.surfaces.insert("polar".into(), entry);
    let g = GeometryFile::from_raw(raw, "polar.toml").unwrap();
    let s = g.surface("polar").unwrap();
    assert!(matches!(s, SurfaceDef::Polar(_)));
    for (phi, w) in [(-2.2, -0.008), (-1.0, 0.0), (0.2, 0.009)] {
        let r = s.height(&[], phi, w);
        assert!((r - polar_radius(phi, w) - 0.0025).abs() < 1e-9, "R({phi}, {w}) = {r}");
    }
}

#[test]
fn a_polar_facet_across_the_back_of_the_axis_keeps_its_vertices_together() {
    // All round: the facets either side of φ = ±180° must not span the whole turn.
    let mesh = polar_mesh([-PI, PI], 0.005, 36, |_, _| 0.02);
    let facets = polar_region([-PI, PI]).select(&mesh);
    assert_eq!(facets.len(), 36 * 36 * 2);
    for f in &facets {
        for v in f.vertices {
            assert!((v.x - f.centroid.x).abs() < 0.2, "{f:?}");
        }
        // The normal is along e_r: (e_φ, e_w, e_r) components.
        assert!(f.normal.z > 0.99 && f.normal.x.abs() < 0.1, "{f:?}");
    }
}

#[test]
fn a_polar_fit_writes_the_span_its_data_covers_and_levels_off_past_it() {
    // The facet's data ends along a slanted line, φ = 0.1 + 20 w (rad, m), as
    // the trochlea's medial facet does; the box runs on to 0.4 rad.
    let edge = |w: f64| 0.1 + 20.0 * w;
    let mut mesh = polar_mesh([-2.4, 0.5], 0.011, 80, polar_radius);
    let frame = polar_frame();
    mesh.triangles.retain(|t| {
        let c = knee_models::geometry::polar_coordinates(&frame, &((t[0] + t[1] + t[2]) / 3.0));
        c.x < edge(c.y)
    });
    let fit = fit_surface(&mesh, &polar_region([-2.3, 0.4])).unwrap();
    let span = fit.span.expect("a span");
    // Within a few facets (0.036 rad a square) of the line, along it.
    assert!((span.upper[1] - 20.0).abs() < 1.0, "{span:?}");
    assert!((span.upper[0] - 0.1).abs() < 0.04, "{span:?}");
    assert!(
        (span.lower[0] - (-2.3)).abs() < 0.04 && span.lower[1].abs() < 1.0,
        "{span:?}"
    );
    assert!(fit.report("polar", "# ").contains("the data's span"));
    // Written and read back, the radius past the edge levels off.
    let mut raw = RawGeometry::default();
    raw.surfaces.insert(
        "polar".into(),
        fit.to_raw("femur", "polar", None, &Placement::default()),
    );
    let g = GeometryFile::from_raw(raw, "polar.toml").unwrap();
    let s = g.surface("polar").unwrap();
    let w = -0.008;
    let at_edge = span.upper[0] + span.upper[1] * w;
    let inside = s.height(&[], at_edge - 0.01, w);
    assert!(
        (inside - polar_radius(at_edge - 0.01, w)).abs() < 1e-9,
        "R {inside} within the span"
    );
    assert!(
        s.height(&[0], at_edge + 2.0, w).abs() < 1e-9,
        "levelled far past the edge"
    );
}
