//! Writes the implant library, `knee-models/data/implants/*.toml`.
//!
//! `cargo run -p knee-models --example implant_library -- OUT_DIR [FITS_DIR]`
//!
//! The representative designs are generated from the numbers below. With
//! FITS_DIR (the outputs of the `knee geometry fit|path` commands listed in
//! `data/implants/README.md`), the two fitted files, `normal.toml` and
//! `teletibia.toml`, are assembled too: the fitted surfaces and paths as the
//! commands wrote them, their fit reports, a `[design]` block, and the parts the
//! meshes do not give (the patellar contact points, the trochlea).

use std::path::{Path, PathBuf};

use knee_models::geometry::design::{Button, Compartment, Condyle, DesignDef, Representative, StartPose, Trochlea};
use knee_models::geometry::{GeometryFile, RawGeometry};
use knee_models::mesh::contact_path::{fit_path, path_to_raw};
use nalgebra::Vector3;

/// Every ligament group of `data/tissues/normal.toml`.
const GROUPS: [&str; 8] = ["PT_lateral", "PT_medial", "MCL", "LCL", "ACL", "PCL", "MPFL", "LPFL"];

/// The representative designs' frames: the normal knee's, so an implant can replace
/// the normal geometry in the same subject without moving anything else.
const LENHART_FRAMES: &str = "femur_distal_r (K, femur) and tibia_proximal_r (T, tibia) of Lenhart 2015, \
     unscaled (scale with the tissue file's knee factor); patella_r (P); x anterior, y superior, z lateral";

/// The joint line of the representative inserts: the Lenhart plateau centres are
/// at y = -23.6 mm (medial) and -20.5 mm (lateral); a TKA restores a horizontal
/// line between them.
const JOINT_LINE: f64 = -0.022;
/// The compartment centres' ML positions (Lenhart plateau centres at -19 and +21 mm,
/// made symmetric as implants are).
const COMPARTMENT_Z: f64 = 0.021;

fn design(name: &str, source: &str, removed: &[&str], button: Option<(f64, f64)>) -> DesignDef {
    DesignDef {
        name: name.into(),
        label: "representative".into(),
        source: source.into(),
        frames: Some(LENHART_FRAMES.into()),
        retained_ligaments: GROUPS
            .iter()
            .filter(|g| !removed.contains(g))
            .map(|g| g.to_string())
            .collect(),
        removed_ligaments: removed.iter().map(|g| g.to_string()).collect(),
        patella_button_thickness: button.map(|b| b.0),
        patella_button_diameter: button.map(|b| b.1),
        extension_start: None,
    }
}

/// A compartment: (posterior, anterior, coronal) radii in mm, dwell in mm.
fn compartment(lateral: bool, radii: (f64, f64, Option<f64>), dwell_mm: f64, half_u: f64) -> Compartment {
    let side = if lateral { 1.0 } else { -1.0 };
    Compartment {
        reference: [0.0, JOINT_LINE, side * COMPARTMENT_Z],
        dwell: dwell_mm * 1e-3,
        posterior_radius: radii.0 * 1e-3,
        anterior_radius: radii.1 * 1e-3,
        coronal_radius: radii.2.map(|r| r * 1e-3),
        u_range: [-half_u, half_u],
        w_range: [-0.010, 0.010],
    }
}

/// A condyle whose lowest point at full extension is over its compartment's AP centre
/// on the joint line (a thicker insert's reference stands above it): the femoral
/// component is placed on the tibia, not on a particular insert, so two inserts under
/// one femur (CPE, UCPE) share its paths and the insert's dwell point decides where
/// the femur settles.
fn condyle(c: &Compartment, distal_mm: f64, posterior_mm: f64, transition_deg: f64) -> Condyle {
    Condyle {
        start: [c.reference[0], JOINT_LINE, c.reference[2]],
        distal_radius: distal_mm * 1e-3,
        posterior_radius: posterior_mm * 1e-3,
        transition_deg,
        blend_deg: 10.0,
    }
}

/// The representative trochlea: the Lenhart groove (3 mm lateral, floor 33.8 mm
/// anterior of K at y = 0 in bone, plus 2.5 mm for cartilage) with facets a little
/// flatter than the anatomical ones (about 20° medial and 27° lateral in Lenhart).
fn trochlea() -> Trochlea {
    // The floor is highest about 10 mm above K (35.8 mm at y = +10, 33.8 at 0, 27.3 at -8
    // in bone): a circle centred 12 mm above K through 36.3 mm at y = 0.
    trochlea_about([0.0, 0.012])
}

/// The representative trochlea's floor through the same point (36.3 mm anterior of K at
/// y = 0) on a circle about `centre` (m, femoral frame), the facets as in [`trochlea`].
fn trochlea_about(centre: [f64; 2]) -> Trochlea {
    let floor = 0.0363;
    Trochlea {
        groove_z: 0.003,
        centre,
        radius: ((floor - centre[0]).powi(2) + centre[1] * centre[1]).sqrt(),
        medial_deg: 18.0,
        lateral_deg: 24.0,
        facet_offset: 0.012,
    }
}

/// A dome of radius 20 mm whose apex restores the Lenhart patella's articular ridge
/// (x = -14.4 mm in P): the back face sits `thickness` anterior of it.
fn button(thickness: f64) -> Button {
    Button {
        back_x: -0.0144 + thickness,
        thickness,
        dome_radius: 0.020,
        contact_offset: 0.011,
        axis_z: -0.001,
        migration: 0.0,
    }
}

/// The normal knee's trochlear axis (normal.toml: the least-squares circle through the
/// groove floor of the Lenhart femur, (15.2, 8.7) mm in K).
const NORMAL_TROCHLEA_AXIS: [f64; 2] = [0.0152, 0.0087];

/// The normal knee's patellar contact migration (normal.toml: 10 mm per radian of
/// knee flexion, proximally on the patella).
const NORMAL_PATELLA_MIGRATION: f64 = 0.010;

struct Entry {
    file: &'static str,
    header: &'static str,
    design: Representative,
}

/// A representative design: its two compartments, a femur built on each,
/// and the shared trochlea and 10 mm button.
#[allow(clippy::too_many_arguments)]
fn entry(
    file: &'static str,
    header: &'static str,
    name: &str,
    source: &str,
    removed: &[&str],
    m: Compartment,
    l: Compartment,
    femur: impl Fn(&Compartment) -> Condyle,
) -> Entry {
    Entry {
        file,
        header,
        design: Representative {
            design: design(name, source, removed, Some((0.010, 0.035))),
            femur_medial: femur(&m),
            femur_lateral: femur(&l),
            tibia_medial: m,
            tibia_lateral: l,
            trochlea: Some(trochlea()),
            button: Some(button(0.010)),
        },
    }
}

fn representative() -> Vec<Entry> {
    let mut out = Vec::new();

    // Medial Pivot: a ball-in-socket medial compartment (sphere-like, insert/femur
    // ratio 1.06, inside the 1.0-1.1 the note gives for medial-pivot designs) and a
    // flatter lateral one, against a single-radius femur (20-25 mm range).
    //
    // Chosen so that the seated extension runs from 90 deg (docs/validation.md, Medial
    // Pivot): a 20 mm femur (the low end of the range; with a 24 mm one the flexion gap
    // is too tight at 70-90 deg, the ligaments extending the knee against the
    // quadriceps), in a 21.25 mm socket (the same 1.06 ratio); the insert 2 mm thicker
    // than the joint line (the reference 2 mm above the femur's lowest point at 0 deg)
    // to take up the extension gap the smaller radius leaves in mid-flexion; a lateral
    // sagittal radius of 32 mm (ratio 1.6: flatter than the socket, but enough to
    // steady the tibia's rotation about the pivot in the run); the trochlea on the
    // normal knee's circle, with the button's contacts migrating as the normal
    // patella's (without the migration the patella tilts -64 deg at 90 deg). The
    // trochlear axis and the migration are normal.toml's, derived from the Lenhart
    // 2015 meshes of OpenSim-JAM.
    let mut m = compartment(false, (21.25, 21.25, Some(21.25)), -3.0, 0.016);
    let mut l = compartment(true, (32.0, 32.0, None), 0.0, 0.018);
    m.reference[1] += 0.002;
    l.reference[1] += 0.002;
    m.u_range[1] = 0.012;
    let mut mp = entry(
        "medial_pivot.toml",
        "Medial Pivot (Wright Medical). Ball-in-socket medial compartment, flatter lateral; single-radius femur.\n\
         # PCL kept (the seed's extension run reports its force), ACL resected.\n\
         # Its trochlear axis and patellar contact migration are derived from OpenSim-JAM data\n\
         # (opensim-jam-org/jam-resources, Copyright Colin Smith et al., Apache License 2.0), through\n\
         # normal.toml.",
        "Medial Pivot",
        "the design principle (ball-in-socket medial, flatter lateral; the seed gives no dimensions, only \
         its Figs. 8-9 of the insert); knee-data.md §7.2 ranges (medial conformity 1.0-1.1); the trochlear \
         axis and the patellar contacts' migration of normal.toml (Lenhart 2015, OpenSim-JAM)",
        &["ACL"],
        m,
        l,
        |c| condyle(c, 20.0, 20.0, 30.0),
    );
    mp.design.trochlea = Some(trochlea_about(NORMAL_TROCHLEA_AXIS));
    mp.design.design.extension_start = Some(StartPose {
        flexion_deg: 90.0,
        medial_ap_mm: -4.2,
        lateral_ap_mm: Some(-3.5),
        rotation_deg: None,
        source: "seed, In Vivo Kinematics Medial Pivot TKA: the mean AP contact positions of 20 Medial Pivot \
                 knees at the start of a seated extension (mean flexion 80.2 deg, 62-97), relative to the \
                 component's midline; placed at the run's 90 deg"
            .into(),
    });
    if let Some(b) = mp.design.button.as_mut() {
        b.migration = NORMAL_PATELLA_MIGRATION;
    }
    out.push(mp);

    // Natural Knee II: one J-curve femur (distal 40, posterior 21 mm) with two inserts.
    // CPE: a symmetric 60 mm dish (ratio 1.5 distally) dwelling at the AP centre.
    // UCPE: ultra-congruent (ratio 1.1), dwell 4 mm posterior and an anterior radius
    // of 42 mm, so its anterior lip rises faster.
    let nk_femur = |c: &Compartment| condyle(c, 40.0, 21.0, 30.0);
    for (file, name, radii, dwell, removed, header) in [
        (
            "nkii_cpe.toml",
            "Natural Knee II, congruent insert (CPE)",
            (60.0, 60.0, Some(45.0)),
            0.0,
            &["ACL"][..],
            "Natural Knee II (Zimmer), cruciate retaining, congruent insert (CPE). PCL kept, ACL resected.",
        ),
        (
            "nkii_ucpe.toml",
            "Natural Knee II, ultra-congruent insert (UCPE)",
            (44.0, 42.0, Some(40.0)),
            -4.0,
            &["ACL", "PCL"][..],
            "Natural Knee II (Zimmer), ultra-congruent insert (UCPE): the same femur, a more posterior dwell\n\
             # point and a steeper anterior lip. Used when the PCL is deficient and substitutes for it, so\n\
             # both cruciates are removed here (a decision: the seed does not say whether its run kept the PCL).",
        ),
    ] {
        let m = compartment(false, radii, dwell, 0.018);
        let l = compartment(true, radii, dwell, 0.018);
        out.push(entry(
            file,
            header,
            name,
            "seed Fig. 32 (sagittal curvature, anterior slope, well point); knee-data.md §7.2 ranges",
            removed,
            m,
            l,
            nk_femur,
        ));
    }

    // The ACL-retaining designs keep both cruciates, so their inserts are less
    // conforming (the cruciates, not the dish, control AP motion): no published
    // dimensions, so J-curve femurs in the note's ranges and shallow dishes, the
    // lateral shallower than the medial to allow the lateral rollback seen in vivo.
    for (file, name, femur, med, lat, header) in [
        (
            "axiom_aclr.toml",
            "Axiom ACL-retaining",
            (38.0, 20.0, 35.0),
            ((80.0, 80.0, Some(50.0)), 0.0),
            ((120.0, 120.0, Some(60.0)), 0.0),
            "Axiom ACL-retaining fixed bearing (Wright Medical). ACL and PCL kept.",
        ),
        (
            "hermes_aclr.toml",
            "Hermes ACL-retaining",
            (36.0, 19.0, 30.0),
            ((70.0, 70.0, Some(45.0)), -1.0),
            ((200.0, 200.0, None), 0.0),
            "Hermes ACL-retaining fixed bearing (Ceraver-Osteal). ACL and PCL kept.",
        ),
        (
            "preproduction_aclr.toml",
            "Pre-production ACL-retaining",
            (40.0, 20.0, 30.0),
            ((75.0, 75.0, Some(50.0)), 0.0),
            ((100.0, 100.0, Some(50.0)), 0.0),
            "Pre-production ACL-retaining fixed bearing (unnamed in the seed; never implanted). ACL and PCL kept.",
        ),
    ] {
        let m = compartment(false, med.0, med.1, 0.018);
        let l = compartment(true, lat.0, lat.1, 0.018);
        out.push(entry(
            file,
            header,
            name,
            "seed (ACL-retaining fixed bearing; no dimensions published); knee-data.md §7.2 ranges",
            &[],
            m,
            l,
            |c| condyle(c, femur.0, femur.1, femur.2),
        ));
    }
    out
}

const REPRESENTATIVE_NOTICE: &str = "# REPRESENTATIVE GEOMETRY, NOT THE MANUFACTURER'S CAD. Built by\n\
# `cargo run -p knee-models --example implant_library` from the dimensions in its source and the\n\
# seed's descriptions; every radius is a choice within published ranges. Units: metres, radians.\n";

fn write(out: &Path, file: &str, header: &str, raw: &RawGeometry) {
    let body = toml::to_string(raw).expect("a geometry serialises");
    GeometryFile::parse(&body, file).unwrap_or_else(|e| panic!("{file} does not load back: {e}"));
    let path = out.join(file);
    std::fs::write(&path, format!("{header}\n{body}")).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    println!("wrote {}", path.display());
}

/// The comment lines (the fit reports) and the geometry of a `knee geometry` output.
fn fitted(dir: &Path, name: &str) -> (String, RawGeometry) {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let comments: String = text
        .lines()
        .filter(|l| l.starts_with('#') && !l.starts_with("# Units"))
        .map(|l| format!("{l}\n"))
        .collect();
    (comments, GeometryFile::parse(&text, name).unwrap().raw)
}

/// Femoral cartilage thickness over the condyles (m): knee-data.md §3.2 gives 2-2.5 mm,
/// and 3.0 mm closes the medial gap to the tibial cartilage at the reference pose.
const FEMORAL_CARTILAGE: f64 = 0.0025;

const ATTRIBUTION: &str = "# Contains data derived from OpenSim-JAM (opensim-jam-org/jam-resources), Copyright Colin Smith\n\
# et al., Apache License 2.0 (https://www.apache.org/licenses/LICENSE-2.0); modified: surfaces and paths\n\
# fitted to the meshes named below by `knee geometry fit|path`.\n";

fn assemble_fitted(out: &Path, fits: &Path) {
    // Normal knee: Lenhart 2015 cartilage (tibia) and subchondral bone (femur).
    let (tib_notes, mut raw) = fitted(fits, "normal_tibia.toml");
    let (_, femur) = fitted(fits, "normal_femur.toml");
    // The femoral mesh is subchondral bone: the cartilage surface's lowest point lies
    // a cartilage thickness further along the tibia's down direction d(θ) = (-sin θ, -cos θ, 0).
    // The offset samples are fitted again as the path tool fits them (best degree up to 5).
    let mut fem_notes = String::from(
        "# Femoral paths: lowest points of the subchondral bone every 5° from 0° to 140°, moved 2.5 mm\n\
         # along the contact normal for cartilage, then fitted per component:\n",
    );
    for (name, path) in femur.paths {
        let thetas = path.thetas.clone().expect("the normal femur is sampled with --spline");
        let points: Vec<Vector3<f64>> = path
            .points
            .expect("spline points")
            .iter()
            .zip(&thetas)
            .map(|(p, t)| {
                Vector3::new(
                    p[0] - FEMORAL_CARTILAGE * t.sin(),
                    p[1] - FEMORAL_CARTILAGE * t.cos(),
                    p[2],
                )
            })
            .collect();
        let tables = fit_path(&thetas, &points).expect("enough angles");
        for (c, t) in ["x", "y", "z"].iter().zip(&tables) {
            let best = t.best();
            fem_notes.push_str(&format!(
                "#   {name}.{c}: degree {}, R² {:.6}, rms {:.4} mm\n",
                best.degree,
                best.r2,
                best.rms * 1e3
            ));
        }
        raw.paths
            .insert(name, path_to_raw("femur", &thetas, &points, &tables, false));
    }
    raw.design = Some(DesignDef {
        name: "Normal knee (Lenhart 2015)".into(),
        label: "fitted".into(),
        source: "Lenhart 2015 meshes (OpenSim-JAM): tibial cartilage surface; femoral subchondral bone \
                 lowest points moved 2.5 mm along the contact normal for the femoral cartilage (knee-data.md §3.2); \
                 patellar contact points at the facet centroids (knee-data.md §3.3)"
            .into(),
        frames: Some(LENHART_FRAMES.into()),
        retained_ligaments: GROUPS.iter().map(|g| g.to_string()).collect(),
        removed_ligaments: vec![],
        patella_button_thickness: None,
        patella_button_diameter: None,
        extension_start: Some(StartPose {
            flexion_deg: 90.0,
            medial_ap_mm: 11.3,
            lateral_ap_mm: None,
            rotation_deg: Some(15.0),
            source: "Qi 2013, Johal 2005 (tibial internal rotation at 90 deg); Freeman & Pinskerova 2005 \
                     (medial condyle fixed AP): knee-data.md §6.3"
                .into(),
        }),
    });
    // The natural patella's two contact points: the facet centroids.
    for (name, p) in [
        ("patella_medial", [-0.0091, 0.0010, -0.0107]),
        ("patella_lateral", [-0.0084, 0.0019, 0.0094]),
    ] {
        raw.paths
            .insert(name.into(), knee_models::geometry::design::constant_path("patella", p));
    }
    write(
        out,
        "normal.toml",
        &format!(
            "# Normal knee, FITTED from the Lenhart 2015 meshes (a small female knee, unscaled).\n{ATTRIBUTION}\
             # Units: metres, radians.\n{tib_notes}{fem_notes}"
        ),
        &raw,
    );

    // The instrumented knee: the Grand Challenge DM eKnee, fitted from its meshes.
    let (tib_notes, mut raw) = fitted(fits, "dm_tibia.toml");
    let (fem_notes, femur) = fitted(fits, "dm_femur.toml");
    raw.paths = femur.paths;
    let (troch_notes, trochlea) = fitted(fits, "dm_trochlea.toml");
    raw.surfaces.extend(trochlea.surfaces);
    let b = Button {
        // DM's button: 10.6 mm thick, 38.1 mm across, a central sphere of about 19.5 mm
        // (knee-data.md §7.1); placed like the representative buttons.
        back_x: -0.0144 + 0.0106,
        thickness: 0.0106,
        dome_radius: 0.0195,
        contact_offset: 0.011,
        axis_z: -0.001,
        migration: 0.0,
    };
    raw.paths.insert("patella_medial".into(), b.to_raw(false));
    raw.paths.insert("patella_lateral".into(), b.to_raw(true));
    raw.design = Some(DesignDef {
        name: "Teletibia: instrumented tibial component (Grand Challenge DM eKnee geometry)".into(),
        label: "fitted".into(),
        source: "DM meshes of the 6th Knee Grand Challenge (Fregly et al. 2012, J Orthop Res 30:503) in \
                 OpenSim-JAM: tibial insert, femoral condyles and trochlear facets fitted; button contact \
                 points from its measured thickness and dome (knee-data.md §7.1), not fitted"
            .into(),
        frames: Some(
            "DM.osim: tibia_r (T) and femur_r shifted to the knee joint's femoral frame (femur_r_offset, \
             origin (-0.00633, -0.426668, -0.001335) in femur_r), which coincide at zero knee coordinates"
                .into(),
        ),
        retained_ligaments: GROUPS
            .iter()
            .filter(|g| !["ACL", "PCL"].contains(g))
            .map(|g| g.to_string())
            .collect(),
        removed_ligaments: vec!["ACL".into(), "PCL".into()],
        patella_button_thickness: Some(0.0106),
        patella_button_diameter: Some(0.0381),
        extension_start: None,
    });
    write(
        out,
        "teletibia.toml",
        &format!(
            "# The Teletibia (instrumented tibial component, cruciate sacrificing: ACL and PCL removed).\n\
             # FITTED from the Grand Challenge DM implant meshes (our instrumented-knee geometry; the seed's\n\
             # own Teletibia CAD is not public). The patellar contact points are representative.\n\
             {ATTRIBUTION}# Units: metres, radians.\n{tib_notes}{fem_notes}{troch_notes}"
        ),
        &raw,
    );
}

fn main() {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    let Some(out) = args.first() else {
        eprintln!("usage: implant_library OUT_DIR [FITS_DIR]");
        std::process::exit(2);
    };
    for e in representative() {
        let header = format!("# {}\n{REPRESENTATIVE_NOTICE}", e.header);
        write(out, e.file, &header, &e.design.to_raw());
    }
    if let Some(fits) = args.get(1) {
        assemble_fitted(out, fits);
    }
}
