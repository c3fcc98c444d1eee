//! Placing a representative design on the native knee (`knee implant
//! balance`): the restoring shift puts a condyle's distal and posterior
//! lowest points on the native's, the shipped placements are what the
//! balancing finds, and with them the MCL is as strained at 0° and 90° as in
//! the native knee, measured on the shipped geometry files themselves.

use knee_models::extension::gap_balance::{Balance, FLEXIONS_DEG, TOLERANCE, strain_at};
use knee_models::extension::{Files, Knee};
use knee_models::geometry::Path;
use knee_models::geometry::placement::{PlacementDims, proud, restoring_shift};
use knee_models::geometry::representative::{Condyle, Description};
use knee_models::params::{data_dir, parse};

/// The balanced designs: every J-curve description.
const BALANCED: [&str; 5] = [
    "nkii_cpe",
    "nkii_ucpe",
    "axiom_aclr",
    "hermes_aclr",
    "preproduction_aclr",
];

fn description(name: &str) -> Description {
    Description::load(data_dir().join(format!("implants/designs/{name}.toml"))).expect("a shipped description")
}

/// A condyle's path moved by `shift` (m), as a native path.
struct Moved<'a>(&'a Condyle, [f64; 2]);

impl Path for Moved<'_> {
    fn point(&self, partials: &[u8], theta: f64) -> [f64; 3] {
        assert!(partials.is_empty(), "only the point is asked for");
        let p = self.0.point(theta);
        [p[0] + self.1[0], p[1] + self.1[1], p[2]]
    }
}

#[test]
fn the_restoring_shift_of_a_moved_copy_is_the_move() {
    let condyle = description("axiom_aclr").to_representative().femur_medial;
    let native = Moved(&condyle, [0.0042, -0.0017]);
    let s = restoring_shift(&condyle, &native);
    assert!((s[0] - 0.0042).abs() < 1e-12 && (s[1] + 0.0017).abs() < 1e-12, "{s:?}");
}

#[test]
fn the_restoring_shift_leaves_the_condyle_flush_at_0_and_90_degrees_only() {
    // A J-curve against a single radius: no shift makes them agree everywhere,
    // the restoring one makes them agree where the gaps are balanced.
    let d = description("nkii_cpe").to_representative();
    let native = description("medial_pivot").to_representative().femur_medial;
    let native = Moved(&native, [0.0, 0.0]);
    let s = restoring_shift(&d.femur_medial, &native);
    let moved = Condyle {
        start: [
            d.femur_medial.start[0] + s[0],
            d.femur_medial.start[1] + s[1],
            d.femur_medial.start[2],
        ],
        ..d.femur_medial.clone()
    };
    for deg in FLEXIONS_DEG {
        let e = proud(&moved, &native, deg.to_radians());
        assert!(e.abs() < 1e-12, "{e} m proud at {deg}°");
    }
    // In between the J-curve's longer distal radius stands out.
    let mid = proud(&moved, &native, 45f64.to_radians());
    assert!(mid.abs() > 1e-3, "{mid} m at 45°");
}

#[test]
fn each_shipped_placement_is_what_the_balancing_finds() {
    let files = Files::extension_defaults();
    for name in ["axiom_aclr", "nkii_cpe"] {
        let d = description(name);
        let shown = format!("designs/{name}.toml");
        let found = Balance::new(&files, &d, &shown, "MCL").unwrap().run().unwrap();
        let shipped = d.placement.expect("a shipped placement");
        let pairs = [
            (found.placement.femur_medial_mm[0], shipped.femur_medial_mm[0]),
            (found.placement.femur_medial_mm[1], shipped.femur_medial_mm[1]),
            (found.placement.femur_lateral_mm[0], shipped.femur_lateral_mm[0]),
            (found.placement.femur_lateral_mm[1], shipped.femur_lateral_mm[1]),
            (found.placement.tibia_medial_mm, shipped.tibia_medial_mm),
            (found.placement.tibia_lateral_mm, shipped.tibia_lateral_mm),
        ];
        for (a, b) in pairs {
            assert!(
                (a - b).abs() < 0.01,
                "{name}: balancing gives {a} mm, the file has {b} mm: run `knee implant balance`"
            );
        }
        for (s, t) in found.strains.iter().zip(found.targets) {
            assert!((s - t).abs() < TOLERANCE, "{name}: strain {s} against {t}");
        }
    }
}

#[test]
fn the_shipped_geometry_strains_the_mcl_as_the_native_knee_does() {
    // Measured on the geometry files as every run loads them, not through the
    // balancing's own placements.
    let native = Knee::load(&Files::extension_defaults()).unwrap();
    let targets = FLEXIONS_DEG.map(|deg| strain_at(&native, deg, "MCL").unwrap());
    // The native knee's own MCL is taut at both.
    assert!(targets.iter().all(|&t| t > 0.02), "{targets:?}");
    for name in BALANCED {
        let files = Files {
            implant: Files::implant_path(name),
            ..Files::extension_defaults()
        };
        let knee = Knee::load(&files).unwrap();
        for (deg, t) in FLEXIONS_DEG.into_iter().zip(targets) {
            let s = strain_at(&knee, deg, "MCL").unwrap();
            assert!((s - t).abs() < 1.5 * TOLERANCE, "{name} at {deg}°: {s} against {t}");
        }
    }
}

/// The Axiom's description with `[placement]` replaced by `table`.
fn with_placement(table: &str) -> String {
    let src = std::fs::read_to_string(data_dir().join("implants/designs/axiom_aclr.toml")).unwrap();
    let at = src.find("\n[placement]").expect("a placement table");
    format!("{}\n{table}", &src[..at])
}

#[test]
fn a_placement_moves_the_drawn_condyles_and_inserts() {
    let src = with_placement(
        "[placement]\nsource = \"by hand\"\nfemur_medial_mm = [1.0, -2.0]\nfemur_lateral_mm = [3.0, 0.5]\n\
         tibia_medial_mm = -1.5\ntibia_lateral_mm = 0.25\n",
    );
    let placed = parse::<Description>("axiom.toml", &src).unwrap().to_representative();
    let drawn = Description {
        placement: None,
        ..description("axiom_aclr")
    }
    .to_representative();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    for deg in [0.0f64, 37.0, 90.0, 130.0] {
        let t = deg.to_radians();
        let (pm, dm) = (placed.femur_medial.point(t), drawn.femur_medial.point(t));
        let (pl, dl) = (placed.femur_lateral.point(t), drawn.femur_lateral.point(t));
        assert!(close(pm[0] - dm[0], 1e-3) && close(pm[1] - dm[1], -2e-3) && pm[2] == dm[2]);
        assert!(close(pl[0] - dl[0], 3e-3) && close(pl[1] - dl[1], 0.5e-3));
    }
    let (pt, dt) = (&placed.tibia_medial, &drawn.tibia_medial);
    assert!(close(pt.reference[1] - dt.reference[1], -1.5e-3) && pt.reference[0] == dt.reference[0]);
    assert!(close(
        placed.tibia_lateral.reference[1] - drawn.tibia_lateral.reference[1],
        0.25e-3
    ));
    // The surface itself is unchanged relative to its reference.
    assert_eq!(pt.height(0.004, 0.003), dt.height(0.004, 0.003));
}

#[test]
fn a_shift_beyond_the_limit_names_file_key_and_line() {
    let src = with_placement(
        "[placement]\nsource = \"by hand\"\nfemur_medial_mm = [1.0, -2.0]\nfemur_lateral_mm = [3.0, 0.5]\n\
         tibia_medial_mm = -25.0\ntibia_lateral_mm = 0.25\n",
    );
    let e = parse::<Description>("axiom.toml", &src).unwrap_err();
    assert_eq!(e.key.to_string(), "placement.tibia_medial_mm", "{e}");
    let line = src[..src.find("tibia_medial_mm = -25.0").unwrap()]
        .matches('\n')
        .count()
        + 1;
    assert!(e.to_string().starts_with(&format!("axiom.toml:{line}:")), "{e}");
    assert!(e.to_string().contains("±20 mm"), "{e}");
}

#[test]
fn writing_a_placement_keeps_the_descriptions_comments() {
    let src = with_placement(
        "# where it sits\n[placement]\nsource = \"old\"\nfemur_medial_mm = [0.0, 0.0]   # kept\n\
         femur_lateral_mm = [0.0, 0.0]\ntibia_medial_mm = 0.0\ntibia_lateral_mm = 0.0\n",
    );
    let mut doc: toml_edit::DocumentMut = src.parse().unwrap();
    let p = PlacementDims {
        source: "new".into(),
        femur_medial_mm: [1.25, -0.5],
        femur_lateral_mm: [2.0, 0.75],
        tibia_medial_mm: -1.0,
        tibia_lateral_mm: 0.5,
    };
    p.write_into(&mut doc);
    let text = doc.to_string();
    assert!(text.contains("# where it sits") && text.contains("# kept"), "{text}");
    assert!(
        text.contains("# restores the Lenhart patella's articular ridge"),
        "{text}"
    );
    let back = parse::<Description>("axiom.toml", &text).unwrap();
    assert_eq!(back.placement, Some(p.clone()));
    // A description without a placement gets the table.
    let mut doc: toml_edit::DocumentMut = with_placement("").parse().unwrap();
    p.write_into(&mut doc);
    let back = parse::<Description>("axiom.toml", &doc.to_string()).unwrap();
    assert_eq!(back.placement, Some(p));
}
