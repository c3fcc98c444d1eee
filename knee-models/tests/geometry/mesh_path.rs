//! The lowest-point contact path of a femur with spherical condyles, against the
//! analytic path.

use crate::mesh_common;

use knee_models::geometry::{GeometryFile, Path, RawGeometry};
use knee_models::mesh::contact_path::{PathError, PathOptions, fit_path, lowest_points, path_to_raw};
use knee_models::mesh::{Mesh, parse_stl};
use mesh_common::sphere;
use nalgebra::{Rotation3, Vector3};

/// Medial and lateral spheres of different radii and centres, neither on the flexion axis.
const CONDYLES: [([f64; 3], f64); 2] = [([-0.005, 0.0, -0.022], 0.020), ([-0.004, 0.001, 0.022], 0.018)];

fn femur() -> Mesh {
    let parts: Vec<_> = CONDYLES
        .iter()
        .map(|(c, r)| sphere(Vector3::from(*c), *r, 360, 60).triangles)
        .collect();
    Mesh {
        triangles: parts.concat(),
    }
}

/// With the femur turned by +θ about z, the lowest point of a sphere is its centre
/// less r up; back in the femur that is `s - r R(θ)ᵀ y`, wherever the axis passes.
fn analytic(k: usize, theta: f64) -> Vector3<f64> {
    let (c, r) = CONDYLES[k];
    Vector3::from(c) - r * (Rotation3::from_axis_angle(&Vector3::z_axis(), -theta) * Vector3::y())
}

fn options(thetas: Vec<f64>) -> PathOptions {
    PathOptions {
        centre: Vector3::new(0.002, 0.01, 0.0),
        axis: Vector3::z(),
        up: Vector3::y(),
        thetas,
        split: 0.0,
        band: 2e-5,
    }
}

#[test]
fn the_lowest_points_follow_the_spheres() {
    let mesh = parse_stl(&femur().to_binary(), "femur.stl").unwrap();
    let thetas: Vec<f64> = (0..=24).map(|k| (5.0 * k as f64).to_radians()).collect();
    let sides = lowest_points(&mesh, &options(thetas.clone())).unwrap();
    for (k, side) in sides.iter().enumerate() {
        for (t, p) in thetas.iter().zip(side) {
            let err = (p - analytic(k, *t)).norm();
            // 1° meridians put vertices 0.35 mm apart; the band average brings the
            // point within 0.03 mm of the true lowest point.
            assert!(
                err < 3e-5,
                "condyle {k} at {:.0}°: {:.4} mm off",
                t.to_degrees(),
                err * 1e3
            );
        }
        // At 90° the contact is on the posterior of the sphere.
        let p90 = side[18];
        assert!((p90.x - (CONDYLES[k].0[0] - CONDYLES[k].1)).abs() < 3e-5);
    }
    // The fitted polynomials follow the analytic path to 0.05 mm over the range, and
    // survive the geometry file.
    let mut raw = RawGeometry::default();
    for (k, name) in ["medial", "lateral"].iter().enumerate() {
        let fits = fit_path(&thetas, &sides[k]).unwrap();
        assert!(fits.iter().all(|f| f.best().r2 > 0.9999 || f.best().rms < 1e-5));
        raw.paths
            .insert(name.to_string(), path_to_raw("femur", &thetas, &sides[k], &fits, false));
    }
    let text = toml::to_string(&raw).unwrap();
    let g = GeometryFile::parse(&text, "paths.toml").unwrap();
    for (k, name) in ["medial", "lateral"].iter().enumerate() {
        let p = &g.path(name).unwrap().path;
        for t in [0.1, 0.77, 1.5, 2.0] {
            let err = (Vector3::from(p.point(&[], t)) - analytic(k, t)).norm();
            assert!(err < 5e-5, "{name} at {t}: {} mm", err * 1e3);
        }
        // The derivative follows the analytic one: |dp/dθ| = r.
        let d = Vector3::from(p.point(&[0], 1.0)).norm();
        assert!((d - CONDYLES[k].1).abs() < 0.02 * CONDYLES[k].1, "{name}: |dp/dθ| {d}");
    }
}

#[test]
fn bad_options_are_errors() {
    let mesh = femur();
    let mut o = options(vec![0.0]);
    o.split = 1.0;
    assert!(matches!(
        lowest_points(&mesh, &o),
        Err(PathError::EmptySide { side: "second", .. })
    ));
    let mut o = options(vec![0.0]);
    o.axis = Vector3::zeros();
    assert_eq!(lowest_points(&mesh, &o), Err(PathError::BadAxis));
    assert_eq!(lowest_points(&mesh, &options(vec![])), Err(PathError::NoAngles));
    let mut o = options(vec![0.0]);
    o.up = Vector3::zeros();
    assert_eq!(lowest_points(&mesh, &o), Err(PathError::BadUp));
    let mut o = options(vec![0.0]);
    o.band = -1e-4;
    assert_eq!(lowest_points(&mesh, &o), Err(PathError::BadBand(-1e-4)));
}

#[test]
fn the_real_dm_femoral_component_when_present() {
    // Where ../shared is absent this checks nothing; the sphere test stands in.
    let Some(dir) = mesh_common::shared_meshes() else {
        return;
    };
    let raw = knee_models::mesh::read_stl(dir.join("DM_Femoral_Component_contact.stl")).unwrap();
    // DM.osim's femur_implant frame, and its knee_r joint centre in femur_r.
    let placement = knee_models::mesh::Placement {
        rotation_deg: [-179.00002, -0.000566, -175.30013],
        translation: [0.0080013, -0.418005, -0.0039984],
    };
    let mesh = placement.place(&raw);
    let centre = Vector3::new(-0.00633, -0.426668, -0.001335);
    let opts = PathOptions {
        centre,
        band: 2e-4,
        ..options(vec![0.0, std::f64::consts::FRAC_PI_2])
    };
    let [medial, lateral] = lowest_points(&mesh, &opts).unwrap();
    for (side, z) in [(&medial, -1.0), (&lateral, 1.0)] {
        let (p0, p90) = (side[0] - centre, side[1] - centre);
        // Extended: the distal condyle, 20-30 mm below the centre, 20-30 mm to its side.
        assert!((-0.030..-0.020).contains(&p0.y), "{p0:?}");
        assert!((0.020..0.030).contains(&(z * p0.z)), "{p0:?}");
        // At 90°: the posterior condyle, 15-30 mm behind the centre.
        assert!((-0.030..-0.015).contains(&p90.x), "{p90:?}");
    }
}
