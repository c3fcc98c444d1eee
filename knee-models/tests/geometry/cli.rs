//! The `knee geometry` commands end to end: outputs, and errors that name the file.

use crate::mesh_common;

use std::process::{Command, Output};

use knee_models::geometry::{GeometryFile, Path as _, Surface};
use knee_models::mesh::Mesh;
use mesh_common::{fixture, polar_mesh, polar_radius, scratch, sphere};
use nalgebra::Vector3;

fn knee(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_knee")).args(args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `knee geometry show` and reads the `what` ("height" or "radius") residual rms
/// (mm) it prints.
fn show_rms(geometry: &std::path::Path, mesh: &std::path::Path, svg: &std::path::Path, what: &str) -> f64 {
    let o = knee(&[
        "geometry",
        "show",
        geometry.to_str().unwrap(),
        mesh.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let figure = stdout.split(&format!("{what} residual rms ")).nth(1);
    figure
        .and_then(|f| f.split(' ').next())
        .and_then(|f| f.parse().ok())
        .unwrap_or_else(|| panic!("no {what} residual rms in: {stdout}"))
}

const DM_PLACEMENT: [&str; 4] = [
    "--rotate-deg",
    "-177.007,0.2078,-176.005",
    "--translate",
    "0.010001,-0.0400074,0.00399948",
];

#[test]
fn fit_then_show_the_fixture() {
    let dir = scratch("fit");
    let out = dir.join("dm.toml");
    let mesh = fixture("dm_insert_medial_crop.stl");
    let mut args = vec!["geometry", "fit", mesh.to_str().unwrap()];
    args.extend(DM_PLACEMENT);
    args.extend([
        "--reference",
        "0.0128,-0.03,-0.022",
        "--u-range",
        "-0.008,0.008",
        "--w-range",
        "-0.005,0.005",
        "--name",
        "dm_medial",
        "-o",
        out.to_str().unwrap(),
    ]);
    let o = knee(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("# surface `dm_medial`") && text.contains("<- chosen"),
        "{text}"
    );
    let g = GeometryFile::load(&out).unwrap();
    let s = g.surface("dm_medial").unwrap();
    assert!(s.has_height());
    // The dwell's normal points up within a few degrees.
    let n = s.normal(&[], 0.0, 0.0);
    assert!(n[1] > 0.99, "{n:?}");

    let svg = dir.join("dm.svg");
    // The mesh is placed from the file's `source`, so the residuals are small.
    let rms = show_rms(&out, &mesh, &svg, "height");
    assert!(rms < 0.03, "height residual rms {rms} mm");
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.starts_with("<svg") && picture.matches("<circle").count() > 300);

    // Switching the representation to the seed's angles changes one word.
    let angles = dir.join("angles.toml");
    std::fs::write(
        &angles,
        text.replace("representation = \"height\"", "representation = \"angles\""),
    )
    .unwrap();
    let o = knee(&[
        "geometry",
        "show",
        angles.to_str().unwrap(),
        mesh.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("normal angle error rms"));

    // `--merge -o` into the file replaces it with a new one rather than
    // rewriting it in place (which a full disk cut at 4,096 bytes): a hard
    // link to the old file keeps the old text whole.
    let held = dir.join("held.toml");
    let _ = std::fs::remove_file(&held);
    std::fs::hard_link(&out, &held).unwrap();
    let merged: Vec<&str> = args
        .iter()
        .map(|&a| if a == "dm_medial" { "dm_again" } else { a })
        .chain(["--merge"])
        .collect();
    let o = knee(&merged);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&held).unwrap(), text);
    let g = GeometryFile::load(&out).unwrap();
    assert!(g.surface("dm_medial").is_ok() && g.surface("dm_again").is_ok());
}

#[test]
fn path_of_a_sphere_femur() {
    let dir = scratch("path");
    let stl = dir.join("femur.stl");
    let mesh = Mesh {
        triangles: [
            sphere(Vector3::new(-0.005, 0.0, -0.022), 0.02, 120, 30).triangles,
            sphere(Vector3::new(-0.004, 0.001, 0.022), 0.018, 120, 30).triangles,
        ]
        .concat(),
    };
    std::fs::write(&stl, mesh.to_binary()).unwrap();
    let out = dir.join("paths.toml");
    let o = knee(&[
        "geometry",
        "path",
        stl.to_str().unwrap(),
        "--flexion-deg",
        "0,120,10",
        "--band",
        "1e-4",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let g = GeometryFile::load(&out).unwrap();
    let p = g.path("medial").unwrap().path.point(&[], std::f64::consts::FRAC_PI_2);
    // At 90° the medial contact is the posterior pole: (-0.025, 0, -0.022), within 0.3 mm
    // on this coarse (3°) sphere.
    assert!(
        (Vector3::from(p) - Vector3::new(-0.025, 0.0, -0.022)).norm() < 3e-4,
        "{p:?}"
    );
    assert!(g.path("lateral").is_ok());
}

#[test]
fn errors_name_the_file_and_exit_1() {
    let dir = scratch("errors");
    let out = dir.join("x.toml");
    let o = knee(&[
        "geometry",
        "fit",
        "/nonexistent/insert.stl",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).starts_with("error: /nonexistent/insert.stl:"),
        "{}",
        stderr(&o)
    );

    let cut = dir.join("cut.stl");
    let bytes = std::fs::read(fixture("dm_insert_medial_crop.stl")).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let o = knee(&["geometry", "fit", cut.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).starts_with(&format!("error: {}:", cut.display())),
        "{}",
        stderr(&o)
    );

    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[surfaces.s]\nbody = \"tibia\"\nreference = [0.0, 0.0, 0.0]\nu = \"x\"\nw = \"z\"\nnormal = \"y\"\n\
         representation = \"height\"\nheight = { degree = 1, coefficients = [0.0] }\n",
    )
    .unwrap();
    let mesh = fixture("dm_insert_medial_crop.stl");
    let o = knee(&[
        "geometry",
        "show",
        bad.to_str().unwrap(),
        mesh.to_str().unwrap(),
        "-o",
        "/tmp/x.svg",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("bad.toml") && e.contains("`surfaces.s.height.coefficients`"),
        "{e}"
    );

    // A region with no facets is an error, not an empty fit.
    let o = knee(&[
        "geometry",
        "fit",
        mesh.to_str().unwrap(),
        "--u-range",
        "5,6",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("dm_insert_medial_crop.stl: the region holds 0 facets"),
        "{}",
        stderr(&o)
    );

    // A grid needs its step, and a decimated mesh (every other facet) has holes,
    // which the grid sampler names rather than filling.
    let o = knee(&[
        "geometry",
        "fit",
        mesh.to_str().unwrap(),
        "--representation",
        "grid",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("needs --grid-step"), "{}", stderr(&o));
    let mut args = vec!["geometry", "fit", mesh.to_str().unwrap()];
    args.extend(DM_PLACEMENT);
    args.extend([
        "--reference",
        "0.0128,-0.03,-0.022",
        "--u-range",
        "-0.008,0.008",
        "--w-range",
        "-0.005,0.005",
    ]);
    args.extend(["--grid-step", "0.001", "-o", out.to_str().unwrap()]);
    let o = knee(&args);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("no facet of the region covers the grid node at local (u, w) = ("),
        "{}",
        stderr(&o)
    );

    // Usage errors exit 2.
    let o = knee(&["geometry", "fit", mesh.to_str().unwrap(), "--u-range", "1,0", "-o", "x"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn polar_fit_then_show_and_flag_errors() {
    let dir = scratch("polar");
    let stl = dir.join("cylinder.stl");
    std::fs::write(&stl, polar_mesh([-2.4, 0.4], 0.011, 40, polar_radius).to_binary()).unwrap();
    let out = dir.join("polar.toml");
    let fit = |extra: &[&str]| {
        let mut args = vec![
            "geometry",
            "fit",
            stl.to_str().unwrap(),
            "--body",
            "femur",
            "--representation",
            "polar",
            "--reference",
            "0.015,0.009,0.003",
            "--u",
            "x",
            "--w",
            "z",
            "--normal",
            "y",
            "--w-range",
            "-0.01,0.01",
            "--name",
            "troch",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        knee(&args)
    };
    let o = fit(&["--phi-range", "-130,15", "--offset", "0.0025", "--h-range", "0.01,0.04"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let g = GeometryFile::load(&out).unwrap();
    let source = g.raw.surfaces["troch"].source.clone().unwrap();
    let [p0, p1, ..] = source.region.unwrap();
    assert!((p0 - (-130f64).to_radians()).abs() < 1e-12 && (p1 - 15f64.to_radians()).abs() < 1e-12);
    assert_eq!((source.offset, source.h_range), (Some(0.0025), Some([0.01, 0.04])));
    let r = g.surface("troch").unwrap().height(&[], -1.0, 0.002);
    assert!((r - polar_radius(-1.0, 0.002) - 0.0025).abs() < 1e-9, "R {r}");

    // `show` puts the mesh back on the surface from `source`: offset and all.
    let svg = dir.join("polar.svg");
    // Without the offset the mesh would sit 2.5 mm inside; what is left is the flat
    // facets' sag below the curved surface at their centroids (about 10 µm).
    let rms = show_rms(&out, &stl, &svg, "radius");
    assert!(rms < 0.02, "radius residual rms {rms} mm");
    assert!(std::fs::read_to_string(&svg).unwrap().contains("φ (deg)"));

    for (extra, flag) in [
        (&["--u-range", "-0.01,0.01"][..], "--u-range"),
        (&["--grid-step", "0.001"][..], "--grid-step"),
    ] {
        let o = fit(extra);
        assert_eq!(o.status.code(), Some(1), "{extra:?}");
        assert!(stderr(&o).contains(flag), "{extra:?}: {}", stderr(&o));
    }
    let mut args = vec!["geometry", "fit", stl.to_str().unwrap(), "--phi-range", "-10,10"];
    args.extend(["-o", out.to_str().unwrap()]);
    let o = knee(&args);
    assert!(
        o.status.code() == Some(1) && stderr(&o).contains("--phi-range"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_unknown_body_is_refused_before_any_mesh_is_read() {
    let dir = scratch("unknown-body");
    let out = dir.join("x.toml");
    let fixture = fixture("dm_insert_medial_crop.stl");
    for command in ["fit", "path"] {
        let o = knee(&[
            "geometry",
            command,
            fixture.to_str().unwrap(),
            "--body",
            "femurr",
            "-o",
            out.to_str().unwrap(),
        ]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains("invalid value 'femurr' for '--body"), "{e}");
        assert!(e.contains("[possible values: femur, tibia, patella]"), "{e}");
        assert!(!out.exists());
    }
}
