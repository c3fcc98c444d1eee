//! `knee compare`: several runs' quantities overlaid, one figure per
//! quantity, each run's published reference values in its own colour (the
//! seed's Figure 56 sets the normal knee against the Medial Pivot so).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::figures::{
    BEND_FIGURES, FIGURES, derive_bend_columns, design_name, ligament_group, markers, reference_file,
};
use super::output::SUMMARY_FILE;
use crate::params::reference::ReferenceFile;
use crate::params::simulation::Activity;
use crate::params::{ParamError, load};
use crate::report::{Chart, ReportError, TIMESERIES_FILE, Table};

/// Why runs could not be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A run's table could not be read, or a figure written.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// A run's summary could not be read.
    #[error("{path}: {message}")]
    Summary {
        /// The summary file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// The reference values could not be read.
    #[error(transparent)]
    References(#[from] ParamError),
    /// Nothing to compare.
    #[error("no runs given")]
    NoRuns,
    /// The runs are of different activities, whose quantities differ.
    #[error("{first} is a run of the {a:?}, {other} of the {b:?}: compare runs of one activity")]
    MixedActivities {
        /// The first run's folder.
        first: PathBuf,
        /// Its activity.
        a: Activity,
        /// A run of another activity.
        other: PathBuf,
        /// That activity.
        b: Activity,
    },
}

/// The parts of a run's summary a comparison needs.
#[derive(Debug, Deserialize)]
struct SummaryHead {
    design: String,
    /// Absent from the summaries of runs written before the bend existed,
    /// which were all extensions.
    #[serde(default = "extension")]
    activity: Activity,
    files: std::collections::BTreeMap<String, String>,
    /// Absent from the summaries of runs written before it was recorded.
    #[serde(default)]
    body_weight_n: Option<f64>,
}

fn extension() -> Activity {
    Activity::Extension
}

/// One run read back from its folder.
#[derive(Debug)]
pub struct RunRecord {
    /// The legend's name for it: its design, and its folder where two runs share a design.
    pub label: String,
    /// The name reference values know its design by.
    pub design: String,
    /// The activity it ran.
    pub activity: Activity,
    /// Its time series.
    pub table: Table,
}

/// Reads the run written to `dir` by `knee simulate`.
pub fn read_run(dir: &Path) -> Result<RunRecord, CompareError> {
    let path = dir.join(SUMMARY_FILE);
    let fail = |message: String| CompareError::Summary {
        path: path.clone(),
        message,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| fail(e.to_string()))?;
    let head: SummaryHead = serde_json::from_str(&text).map_err(|e| fail(e.to_string()))?;
    let implant = head
        .files
        .get("implant")
        .ok_or_else(|| fail("names no implant file".into()))?;
    let mut table = Table::read(&dir.join(TIMESERIES_FILE))?;
    if head.activity == Activity::DeepKneeBend {
        derive_bend_columns(&mut table, head.body_weight_n);
    }
    Ok(RunRecord {
        label: head.design,
        design: design_name(Path::new(implant)),
        activity: head.activity,
        table,
    })
}

/// Draws each quantity of the runs in `dirs` into `out`, one figure per
/// column, and returns the figures' stems.
pub fn compare(dirs: &[PathBuf], out: &Path) -> Result<Vec<String>, CompareError> {
    if dirs.is_empty() {
        return Err(CompareError::NoRuns);
    }
    let mut runs = dirs.iter().map(|d| read_run(d)).collect::<Result<Vec<_>, _>>()?;
    for k in 0..runs.len() {
        if runs.iter().filter(|r| r.label == runs[k].label).count() > 1 {
            runs[k].label = format!("{} ({})", runs[k].label, dirs[k].display());
        }
    }
    if let Some(k) = runs.iter().position(|r| r.activity != runs[0].activity) {
        return Err(CompareError::MixedActivities {
            first: dirs[0].clone(),
            a: runs[0].activity,
            other: dirs[k].clone(),
            b: runs[k].activity,
        });
    }
    let references: ReferenceFile = load(reference_file(runs[0].activity))?;
    // A quantity no run has (the bend's, in a comparison of extensions) draws nothing.
    let mut quantities: Vec<(String, String, String)> = FIGURES
        .iter()
        .chain(&BEND_FIGURES)
        .flat_map(|f| {
            f.series.iter().map(|s| {
                (
                    s.column.to_owned(),
                    format!("{}: {}", f.title, s.legend),
                    f.y_label.to_owned(),
                )
            })
        })
        .collect();
    for r in &runs {
        for c in r.table.columns() {
            if let Some(g) = ligament_group(c)
                && !quantities.iter().any(|(q, ..)| q == c)
            {
                quantities.push((c.clone(), format!("Ligament forces: {g}"), "force (BW)".into()));
            }
        }
    }
    let mut written = Vec::new();
    for (column, title, y_label) in quantities {
        let curves: Vec<(String, Vec<(f64, f64)>)> = runs
            .iter()
            .filter_map(|r| {
                let (x, y) = (r.table.index("flexion_deg")?, r.table.index(&column)?);
                Some((r.label.clone(), r.table.rows().map(|row| (row[x], row[y])).collect()))
            })
            .collect();
        if curves.is_empty() {
            continue;
        }
        let mut marks = Vec::new();
        for (k, r) in runs.iter().enumerate() {
            let mine = references.value.iter().filter(|v| v.design == r.design);
            marks.extend(
                markers(mine, &[column.as_str()], |_| r.label.clone())
                    .into_iter()
                    .map(|mut m| {
                        m.curve = k;
                        m
                    }),
            );
        }
        Chart {
            title,
            x_label: "knee flexion (deg)".into(),
            y_label,
            curves,
            markers: marks,
        }
        .write(out, &column)?;
        written.push(column);
    }
    Ok(written)
}
