//! A run's figures against flexion, each with the published values of its
//! quantities for the run's design drawn over it (`data/reference/`), and
//! the quantities `knee compare` draws one figure each of.

use std::path::Path;

use super::setup::Knee;
use crate::params::reference::{ReferenceFile, ReferenceValue};
use crate::params::simulation::Activity;
use crate::params::{ParamError, load, shipped};
use crate::report::{Figure, Marker, ReportError, Series, Table};

/// The reference values of `activity`, shipped with the models.
pub fn reference_file(activity: Activity) -> std::path::PathBuf {
    shipped::root().join(format!("reference/{}.toml", activity.stem()))
}

/// The reference values for `knee`'s design: those whose `design` is its
/// geometry file's name.
pub fn references(knee: &Knee) -> Result<Vec<ReferenceValue>, ParamError> {
    let design = design_name(&knee.files.implant);
    let file: ReferenceFile = load(reference_file(knee.activity()))?;
    Ok(file.value.into_iter().filter(|v| v.design == design).collect())
}

/// The name reference values know a design by: its geometry file's stem.
pub fn design_name(implant: &Path) -> String {
    implant
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The markers of `references` for curves of the columns `columns` (the
/// curve's index is the column's), labelled by their kind and `legend(i)`.
pub fn markers<'a>(
    references: impl IntoIterator<Item = &'a ReferenceValue>,
    columns: &[&str],
    legend: impl Fn(usize) -> String,
) -> Vec<Marker> {
    references
        .into_iter()
        .filter_map(|r| {
            let curve = columns.iter().position(|c| *c == r.column)?;
            Some(Marker {
                x: r.flexion_deg,
                y: r.bounds(),
                label: format!("{}: {}", r.kind.label(), legend(curve)),
                curve,
            })
        })
        .collect()
}

const fn against_flexion<'a>(
    file_stem: &'a str,
    title: &'a str,
    y_label: &'a str,
    series: &'a [Series<'a>],
) -> Figure<'a> {
    Figure {
        file_stem,
        title,
        x_column: "flexion_deg",
        x_label: "knee flexion (deg)",
        y_label,
        series,
    }
}

const fn series<'a>(column: &'a str, legend: &'a str) -> Series<'a> {
    Series { column, legend }
}

/// The ligaments' figure's file stem: drawn from the table's columns, it is not in [`FIGURES`].
pub const LIGAMENTS_STEM: &str = "ligaments";

/// The file stems of every figure a run draws, each written as `.png` and `.svg`.
pub fn figure_stems() -> impl Iterator<Item = &'static str> {
    FIGURES
        .iter()
        .chain(&BEND_FIGURES)
        .map(|f| f.file_stem)
        .chain([LIGAMENTS_STEM])
}

/// The figures every run draws (the ligaments' is drawn from its table's columns).
pub const FIGURES: [Figure<'static>; 8] = [
    against_flexion(
        "forces",
        "Muscle and joint forces",
        "force (BW)",
        &[
            series("quad_total_bw", "quadriceps"),
            series("patellar_ligament_bw", "patellar ligament"),
            series("tf_total_bw", "tibiofemoral"),
            series("pf_total_bw", "patellofemoral"),
        ],
    ),
    against_flexion(
        "ratios",
        "Force ratios to the quadriceps",
        "ratio",
        &[
            series("pl_quad_ratio", "patellar ligament / quadriceps"),
            series("pf_quad_ratio", "patellofemoral / quadriceps"),
        ],
    ),
    against_flexion(
        "tibiofemoral",
        "Tibiofemoral contact forces",
        "force (BW)",
        &[series("tf_medial_bw", "medial"), series("tf_lateral_bw", "lateral")],
    ),
    against_flexion(
        "contact_ap",
        "Tibiofemoral contact points",
        "anteroposterior position (mm, + anterior)",
        &[series("ap_medial_mm", "medial"), series("ap_lateral_mm", "lateral")],
    ),
    against_flexion(
        "tibia",
        "Tibial rotation and adduction",
        "angle (deg; rotation + internal)",
        &[
            series("tibia_rotation_deg", "rotation"),
            series("tibia_adduction_deg", "adduction"),
        ],
    ),
    against_flexion(
        "patella_angles",
        "Patellar tilt and spin",
        "angle (deg)",
        &[series("patella_tilt_deg", "tilt"), series("patella_spin_deg", "spin")],
    ),
    against_flexion(
        "patella_shift",
        "Patellar mediolateral shift",
        "shift from its reference position (mm, + lateral)",
        &[series("patella_ml_mm", "shift")],
    ),
    against_flexion(
        "flexion_error",
        "Flexion error",
        "flexion - desired (deg)",
        &[series("flexion_error_deg", "error")],
    ),
];

/// The figures of the bend's reactions and balance, drawn for a run with a
/// ground reaction (`ground_y_bw`); their columns are the bend's own or
/// [`derive_bend_columns`]'s. The seed draws the medial to lateral ratio
/// (its Figure 88) and names the ground reaction, the hip force and the
/// torque holding the trunk's lean among its model's forces (Figure 13).
pub const BEND_FIGURES: [Figure<'static>; 4] = [
    against_flexion(
        "tf_ratio",
        "Medial to lateral tibiofemoral force",
        "medial / lateral",
        &[series(TF_RATIO, "medial / lateral")],
    ),
    against_flexion(
        "reactions",
        "Ground reaction on the foot and hip force on the trunk",
        "force (BW)",
        &[
            series("ground_x_bw", "ground, anterior"),
            series("ground_y_bw", "ground, superior"),
            series("ground_z_bw", "ground, lateral"),
            series("hip_force_x_bw", "hip, anterior"),
            series("hip_force_y_bw", "hip, superior"),
            series("hip_force_z_bw", "hip, lateral"),
        ],
    ),
    against_flexion(
        "trunk_torque",
        "Torque holding the trunk's lean",
        "torque about the ground's lateral axis (N m, + backward)",
        &[series("trunk_torque_z_in_N", "trunk")],
    ),
    against_flexion(
        "balance",
        "Over the foot",
        "anterior of the ankle centre (mm)",
        &[
            series("mass_centre_ap_mm", "mass centre of leg and trunk"),
            series("hip_ap_mm", "femoral head"),
        ],
    ),
];

/// The derived column of the medial to lateral tibiofemoral force.
const TF_RATIO: &str = "tf_medial_lateral_ratio";

/// Adds to a bend's `table` the columns [`BEND_FIGURES`] draw that a run does
/// not record: the medial to lateral force ratio (none while the lateral
/// contact carries nothing), the hip force in body weights when
/// `body_weight_n` is known, and the mass centre's and the femoral head's
/// anteroposterior positions in mm. A column whose source is absent is not
/// added.
pub fn derive_bend_columns(table: &mut Table, body_weight_n: Option<f64>) {
    if let Some(medial) = table.index("tf_medial_bw") {
        derive_from(table, TF_RATIO, "tf_lateral_bw", |row, lateral| {
            if row[lateral] > 0.0 {
                row[medial] / row[lateral]
            } else {
                f64::NAN
            }
        });
    }
    if let Some(bw) = body_weight_n {
        for axis in ["x", "y", "z"] {
            let (name, from) = (format!("hip_force_{axis}_bw"), format!("hip_force_{axis}_in_N"));
            derive_from(table, &name, &from, |row, k| row[k] / bw);
        }
    }
    derive_from(table, "mass_centre_ap_mm", "mass_centre_x_in_N", |row, k| row[k] * 1e3);
    derive_from(table, "hip_ap_mm", "hip_x_in_N", |row, k| row[k] * 1e3);
}

/// Adds the column `name`, `value` of each row and the index of the column
/// `from`, if `table` has `from`.
fn derive_from(table: &mut Table, name: &str, from: &str, value: impl Fn(&[f64], usize) -> f64) {
    if let Some(k) = table.index(from) {
        table.derive(name, |row| value(row, k));
    }
}

/// Whether `table` is a bend's: it has the ground reaction.
fn is_bend(table: &Table) -> bool {
    table.index("ground_y_bw").is_some()
}

/// The prefix of the ligament groups' force columns.
const LIGAMENT_PREFIX: &str = "lig_";

/// The ligament group of a force column (`lig_ACL_bw` -> `ACL`).
pub fn ligament_group(column: &str) -> Option<&str> {
    column.strip_prefix(LIGAMENT_PREFIX)?.strip_suffix("_bw")
}

/// Draws every figure of `table` into `dir`, each with the markers of
/// `references` for its columns; a bend's also [`BEND_FIGURES`], its hip
/// force in units of `body_weight_n`.
pub fn write_figures(
    table: &Table,
    dir: &Path,
    references: &[ReferenceValue],
    body_weight_n: f64,
) -> Result<(), ReportError> {
    for figure in &FIGURES {
        write_one(figure, table, dir, references)?;
    }
    if is_bend(table) {
        let mut derived = table.clone();
        derive_bend_columns(&mut derived, Some(body_weight_n));
        for figure in &BEND_FIGURES {
            write_one(figure, &derived, dir, references)?;
        }
    }
    let ligaments: Vec<(&str, &str)> = table
        .columns()
        .iter()
        .filter_map(|c| Some((c.as_str(), ligament_group(c)?)))
        .collect();
    let series: Vec<Series<'_>> = ligaments.iter().map(|(c, g)| series(c, g)).collect();
    let figure = against_flexion(LIGAMENTS_STEM, "Ligament forces", "force (BW)", &series);
    write_one(&figure, table, dir, references)
}

fn write_one(figure: &Figure<'_>, table: &Table, dir: &Path, references: &[ReferenceValue]) -> Result<(), ReportError> {
    let columns: Vec<&str> = figure.series.iter().map(|s| s.column).collect();
    let marks = markers(references, &columns, |i| figure.series[i].legend.to_owned());
    figure.write_with(table, dir, marks).map(|_| ())
}
