//! Synthetic meshes of known surfaces, shared by the mesh tests.
#![allow(dead_code)]

use knee_models::mesh::Mesh;
use nalgebra::{Rotation3, Vector3};

/// A grid of `n × n` squares over `[-half, half]²` in local `(u, w)`, lifted to
/// `h(u, w)` and mapped to body coordinates by `to_body(u, w, h)`, two triangles per
/// square, each ordered so its normal has a positive component along `up` (body).
pub fn height_mesh(
    half: f64,
    n: usize,
    h: impl Fn(f64, f64) -> f64,
    to_body: impl Fn(f64, f64, f64) -> Vector3<f64>,
    up: Vector3<f64>,
) -> Mesh {
    let at = |i: usize, j: usize| {
        let u = -half + 2.0 * half * i as f64 / n as f64;
        let w = -half + 2.0 * half * j as f64 / n as f64;
        to_body(u, w, h(u, w))
    };
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for t in [
                [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
            ] {
                let outward = (t[1] - t[0]).cross(&(t[2] - t[0])).dot(&up) > 0.0;
                triangles.push(if outward { t } else { [t[0], t[2], t[1]] });
            }
        }
    }
    Mesh { triangles }
}

/// The same grid facing down (reversed), `depth` below: an insert's underside,
/// which the normal filter must drop.
pub fn underside(top: &Mesh, down: Vector3<f64>) -> Mesh {
    Mesh {
        triangles: top
            .triangles
            .iter()
            .map(|t| [t[0] + down, t[2] + down, t[1] + down])
            .collect(),
    }
}

/// A sphere of radius `r` about `centre` with its poles on `z`: `nlon` meridians and
/// `nlat` latitude bands (the equator is a ring when `nlat` is even), outward facing.
pub fn sphere(centre: Vector3<f64>, r: f64, nlon: usize, nlat: usize) -> Mesh {
    let p = |i: usize, j: usize| {
        let lon = 2.0 * std::f64::consts::PI * i as f64 / nlon as f64;
        let lat = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * j as f64 / nlat as f64;
        centre + r * Vector3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin())
    };
    let mut triangles = Vec::new();
    for i in 0..nlon {
        for j in 0..nlat {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            if j > 0 {
                triangles.push([a, b, c]);
            }
            if j + 1 < nlat {
                triangles.push([a, c, d]);
            }
        }
    }
    Mesh { triangles }
}

/// The rotation of the DM implant meshes (about 180° about y), to exercise placements.
pub fn turn_y_180() -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI)
}

/// A scratch directory for one test.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("knee-geo-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The shared data folder, when this checkout has it beside it.
pub fn shared_meshes() -> Option<std::path::PathBuf> {
    let d = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/opensim-jam/meshes");
    d.is_dir().then_some(d)
}

/// The fixture cropped from the DM insert (see `tests/fixtures/README.md`).
pub fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

/// The trochlea-like frame of the polar tests: the axis through (15, 9, 3) mm along
/// z, angles from x towards y.
pub fn polar_frame() -> knee_models::geometry::SurfaceFrame {
    use knee_models::geometry::{Axis, SurfaceFrame};
    SurfaceFrame::new(Vector3::new(0.015, 0.009, 0.003), Axis::X, Axis::Z, Axis::Y).unwrap()
}

/// The radius of the polar test surface (m): 20 mm at the groove, growing towards
/// the condyles and away from `w = 0`, of total degree 2 in `(φ, w)`.
pub fn polar_radius(phi: f64, w: f64) -> f64 {
    0.020 + 0.002 * phi + 0.003 * phi * phi + 0.1 * phi * w + 20.0 * w * w
}

/// `r = radius(φ, w)` about [`polar_frame`]'s axis over `φ` in `phi` (rad) and `w` in
/// `±half`, `n × n` squares, each triangle facing away from the axis; and the same
/// grid 5 mm nearer the axis facing it (a bone's inner wall, which the filter drops).
pub fn polar_mesh(phi: [f64; 2], half: f64, n: usize, radius: impl Fn(f64, f64) -> f64) -> Mesh {
    let f = polar_frame();
    let at = |i: usize, j: usize, inset: f64| {
        let p = phi[0] + (phi[1] - phi[0]) * i as f64 / n as f64;
        let w = -half + 2.0 * half * j as f64 / n as f64;
        let r = radius(p, w) - inset;
        f.point_to_body(&Vector3::new(r * p.cos(), w, r * p.sin()))
    };
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for inset in [0.0, 0.005] {
                let (a, b, c, d) = (
                    at(i, j, inset),
                    at(i + 1, j, inset),
                    at(i + 1, j + 1, inset),
                    at(i, j + 1, inset),
                );
                for t in [[a, b, c], [a, c, d]] {
                    let centroid = (t[0] + t[1] + t[2]) / 3.0 - f.reference;
                    let radial = centroid - centroid.dot(&f.w.vector()) * f.w.vector();
                    let away = (t[1] - t[0]).cross(&(t[2] - t[0])).dot(&radial) > 0.0;
                    triangles.push(if away == (inset == 0.0) { t } else { [t[0], t[2], t[1]] });
                }
            }
        }
    }
    Mesh { triangles }
}
