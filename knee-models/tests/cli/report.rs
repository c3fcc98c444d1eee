//! The run report: the time series on disk and in memory, and the figures.

use std::path::{Path, PathBuf};

use knee_models::report::{Figure, Marker, ReportError, Series, TIMESERIES_FILE, Table, Timeseries, WRITE_INTERVAL};

/// A fresh directory per test (and per process, so parallel runs don't meet),
/// removed when the test passes and kept for a look when it fails.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("knee-report-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        Self(dir)
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

const COLUMNS: [&str; 4] = ["time_s", "flexion_deg", "tf_medial_bw", "lig_PCL_bw"];

/// Values that a fixed precision would not round-trip: sub-millisecond times,
/// irrational-looking forces, extremes, and the non-finite values.
fn awkward_rows() -> Vec<[f64; 4]> {
    vec![
        [0.0, 0.0, 0.1 + 0.2, -0.0],
        [1e-4, 90.0 / 7.0, std::f64::consts::PI, 1.0 / 3.0],
        [2.0001e-4, 1e-300, 5e-324, f64::MAX],
        [0.1 + 0.7, f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
    ]
}

fn read_back(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_path(dir.join(TIMESERIES_FILE)).expect("the file opens");
    let header = reader.headers().expect("a header").iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|record| {
            record
                .expect("a complete record")
                .iter()
                .map(|field| field.parse::<f64>().expect("a number"))
                .collect()
        })
        .collect();
    (header, rows)
}

/// Equal bit for bit, so that `-0.0` and `NaN` count too.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || x.is_nan() && y.is_nan())
}

#[test]
fn rows_round_trip_exactly_through_the_csv_file() {
    let dir = Scratch::new("round-trip");
    let rows = awkward_rows();
    let mut series = Timeseries::create(&dir, COLUMNS).unwrap();
    for row in &rows {
        series.push(row).unwrap();
    }
    series.flush().unwrap();
    let text = std::fs::read_to_string(dir.join(TIMESERIES_FILE)).unwrap();
    assert!(
        text.contains("\n0.0001,12.857142857142858,3.141592653589793,"),
        "{text}"
    );
    assert!(text.contains(",1e-300,5e-324,1.7976931348623157e+308\n"), "{text}");
    let (header, read) = read_back(&dir);
    assert_eq!(header, COLUMNS);
    assert_eq!(read.len(), rows.len());
    for (pushed, read) in rows.iter().zip(&read) {
        assert!(same_bits(pushed, read), "pushed {pushed:?}, read {read:?}");
    }

    let table = series.table();
    assert_eq!(table.len(), rows.len());
    assert_eq!(table.columns(), COLUMNS);
    for (pushed, kept) in rows.iter().zip(table.rows()) {
        assert!(same_bits(pushed, kept));
    }
    let pcl: Vec<f64> = table.column("lig_PCL_bw").unwrap().collect();
    assert!(same_bits(&pcl, &rows.iter().map(|r| r[3]).collect::<Vec<_>>()));
    assert!(table.column("lig_ACL_bw").is_none());
}

#[test]
fn a_row_of_the_wrong_length_is_refused_with_both_counts() {
    let dir = Scratch::new("wrong-length");
    let mut series = Timeseries::create(&dir, COLUMNS).unwrap();
    series.push(&[0.0; 4]).unwrap();
    let err = series.push(&[0.0; 3]).unwrap_err();
    assert!(matches!(
        err,
        ReportError::RowLength {
            row: 2,
            expected: 4,
            found: 3,
            ..
        }
    ));
    let message = err.to_string();
    assert!(message.contains("3 values"), "{message}");
    assert!(message.contains("expected 4"), "{message}");
    assert!(message.contains(TIMESERIES_FILE), "{message}");
    // The refused row left no trace, and the writer carries on.
    series.push(&[1.0; 4]).unwrap();
    assert_eq!(series.table().len(), 2);
    series.flush().unwrap();
    assert_eq!(read_back(&dir).1, vec![vec![0.0; 4], vec![1.0; 4]]);
}

#[test]
fn columns_must_be_present_and_distinct() {
    let dir = Scratch::new("bad-columns");
    let none: [&str; 0] = [];
    assert!(matches!(
        Timeseries::create(&dir, none),
        Err(ReportError::NoColumns { .. })
    ));
    let err = Timeseries::create(&dir, ["time_s", "tf_total_bw", "time_s"]).unwrap_err();
    assert!(err.to_string().contains("`time_s` is named twice"), "{err}");
}

#[test]
fn a_run_that_stops_without_finishing_leaves_every_row_on_disk() {
    let dir = Scratch::new("dropped");
    let rows = awkward_rows();
    {
        let mut series = Timeseries::create(&dir, COLUMNS).unwrap();
        for row in &rows[..rows.len() - 1] {
            series.push(row).unwrap();
        }
        // Whatever is in the file so far is whole rows.
        let early = std::fs::read_to_string(dir.join(TIMESERIES_FILE)).unwrap();
        assert!(early.ends_with('\n') && early.lines().count() <= rows.len(), "{early}");
        // A row pushed after the interval takes every waiting row to the
        // file with it, before the writer goes away as it would when the
        // process is killed here.
        std::thread::sleep(WRITE_INTERVAL + std::time::Duration::from_millis(20));
        series.push(rows.last().unwrap()).unwrap();
        let (_, read) = read_back(&dir);
        assert_eq!(read.len(), rows.len());
        std::mem::forget(series);
    }
    let text = std::fs::read_to_string(dir.join(TIMESERIES_FILE)).unwrap();
    assert!(
        text.starts_with("time_s,flexion_deg,tf_medial_bw,lig_PCL_bw\n"),
        "{text}"
    );
    assert_eq!(text.lines().count(), 1 + rows.len());
    assert!(text.ends_with('\n'));

    // A run that fails before its first sample still names its columns.
    let empty = Scratch::new("dropped-empty");
    std::mem::forget(Timeseries::create(&empty, COLUMNS).unwrap());
    let text = std::fs::read_to_string(empty.join(TIMESERIES_FILE)).unwrap();
    assert_eq!(text, "time_s,flexion_deg,tf_medial_bw,lig_PCL_bw\n");
}

/// A flexion sweep with a gap (the solver's `NaN`s) in one force.
fn sweep(dir: &Path) -> Timeseries {
    let mut series = Timeseries::create(dir, ["time_s", "flexion_deg", "tf_medial_bw", "tf_lateral_bw"]).unwrap();
    for k in 0..=200 {
        let t = k as f64 * 1e-2;
        let flexion = 90.0 * t / 2.0;
        let medial = if (80..90).contains(&k) {
            f64::NAN
        } else {
            1.0 + 2.0 * (flexion.to_radians()).sin()
        };
        series.push(&[t, flexion, medial, 0.5 + flexion / 90.0]).unwrap();
    }
    series
}

const TF_FORCES: Figure = Figure {
    file_stem: "tf_forces",
    title: "Tibiofemoral contact forces",
    x_column: "flexion_deg",
    x_label: "flexion (deg)",
    y_label: "force (BW)",
    series: &[
        Series {
            column: "tf_medial_bw",
            legend: "medial compartment",
        },
        Series {
            column: "tf_lateral_bw",
            legend: "lateral compartment",
        },
    ],
};

#[test]
fn a_figure_is_written_as_png_and_svg_with_its_text() {
    let dir = Scratch::new("figure");
    let series = sweep(&dir);
    let files = TF_FORCES.write(series.table(), &dir).unwrap();
    assert_eq!(files.png, dir.join("tf_forces.png"));
    assert_eq!(files.svg, dir.join("tf_forces.svg"));

    let png = std::fs::read(&files.png).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    assert!(png.len() > 1000, "a PNG of {} bytes", png.len());

    let svg = std::fs::read_to_string(&files.svg).unwrap();
    for text in [
        "Tibiofemoral contact forces",
        "medial compartment",
        "lateral compartment",
        "flexion (deg)",
    ] {
        assert!(svg.contains(text), "the SVG lacks {text:?}");
    }
    // The gap splits the medial curve (the first colour) in two; each curve
    // also has its legend sample.
    let strokes = |colour: &str| {
        svg.lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(colour))
            .count()
    };
    assert_eq!(strokes("stroke=\"#1F77B4\""), 2 + 1, "{svg}");
    assert_eq!(strokes("stroke=\"#FF7F0E\""), 1 + 1, "{svg}");
    assert!(!svg.contains("NaN"));
}

#[test]
fn a_figure_of_isolated_points_or_no_rows_still_draws() {
    let dir = Scratch::new("figure-empty");
    let mut series = Timeseries::create(&dir, ["flexion_deg", "pf_total_bw"]).unwrap();
    series.push(&[f64::NAN, 1.0]).unwrap();
    series.push(&[10.0, f64::NAN]).unwrap();
    series.push(&[20.0, 3.0]).unwrap();
    let figure = Figure {
        file_stem: "pf",
        title: "Patellofemoral force",
        x_column: "flexion_deg",
        x_label: "flexion (deg)",
        y_label: "force (BW)",
        series: &[Series {
            column: "pf_total_bw",
            legend: "total",
        }],
    };
    // One isolated point, drawn as a dot.
    let files = figure.write(series.table(), &dir).unwrap();
    assert!(std::fs::read_to_string(&files.svg).unwrap().contains("<circle"));

    let no_rows = Scratch::new("figure-no-rows");
    let empty = Timeseries::create(&no_rows, ["flexion_deg", "pf_total_bw"]).unwrap();
    let files = figure.write(empty.table(), &dir).unwrap();
    assert!(
        std::fs::read_to_string(&files.svg)
            .unwrap()
            .contains("Patellofemoral force")
    );
}

#[test]
fn an_unknown_column_is_refused_by_name() {
    let dir = Scratch::new("figure-unknown");
    let series = sweep(&dir);
    let figure = Figure {
        series: &[
            Series {
                column: "tf_medial_bw",
                legend: "medial",
            },
            Series {
                column: "lig_ACL_bw",
                legend: "ACL",
            },
        ],
        ..TF_FORCES
    };
    let err = figure.write(series.table(), &dir).unwrap_err();
    assert!(matches!(&err, ReportError::UnknownColumn { column, .. } if column == "lig_ACL_bw"));
    let message = err.to_string();
    assert!(message.contains("`lig_ACL_bw`"), "{message}");
    assert!(message.contains("tf_medial_bw"), "the known columns: {message}");
    assert!(!dir.join("tf_forces.png").exists() && !dir.join("tf_forces.svg").exists());

    let figure = Figure {
        x_column: "knee_angle",
        ..TF_FORCES
    };
    let err = figure.write(series.table(), &dir).unwrap_err();
    assert!(err.to_string().contains("`knee_angle`"), "{err}");
}

#[test]
fn a_figure_of_extreme_values_is_still_drawn() {
    let dir = Scratch::new("figure-extremes");
    let max = f64::MAX;
    let cases: [[[f64; 2]; 2]; 5] = [
        [[-max, 0.0], [max, 1.0]],
        [[0.0, -1e308], [1.0, 1e308]],
        [[0.0, max], [1.0, max]],
        [[0.0, 5e-324], [1.0, 1e-310]],
        [[1.0, 1.0], [1.0 + f64::EPSILON, 1.0 + f64::EPSILON]],
    ];
    let figure = Figure {
        file_stem: "extremes",
        title: "Extremes",
        x_column: "x",
        x_label: "x",
        y_label: "y",
        series: &[Series {
            column: "y",
            legend: "y",
        }],
    };
    for rows in cases {
        let mut series = Timeseries::create(&dir, ["x", "y"]).unwrap();
        for row in rows {
            series.push(&row).unwrap();
        }
        figure
            .write(series.table(), &dir)
            .unwrap_or_else(|e| panic!("{rows:?}: {e}"));
    }
}

#[test]
fn a_table_reads_back_bit_for_bit_and_stops_at_a_cut_row() {
    let dir = Scratch::new("read-table");
    let rows = awkward_rows();
    let mut series = Timeseries::create(&dir, COLUMNS).unwrap();
    for row in &rows {
        series.push(row).unwrap();
    }
    series.flush().unwrap();
    let path = dir.join(TIMESERIES_FILE);
    let table = Table::read(&path).unwrap();
    assert_eq!(table.columns(), COLUMNS);
    assert_eq!(table.len(), rows.len());
    for (pushed, read) in rows.iter().zip(table.rows()) {
        assert!(same_bits(pushed, read), "pushed {pushed:?}, read {read:?}");
    }
    // A run killed mid-write leaves part of a row: the table ends before it.
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("0.9,1.0");
    std::fs::write(&path, &text).unwrap();
    assert_eq!(Table::read(&path).unwrap().len(), rows.len());
    // Something that is not a number is named with its line and column.
    std::fs::write(&path, text.replace("3.141592653589793", "pi")).unwrap();
    let e = Table::read(&path).unwrap_err().to_string();
    assert!(
        e.contains("line 3") && e.contains("tf_medial_bw") && e.contains("`pi`"),
        "{e}"
    );
}

#[test]
fn markers_are_drawn_in_their_curves_colour_with_one_legend_entry_per_label() {
    let dir = Scratch::new("markers");
    let series = sweep(&dir);
    let marker = |x: Option<f64>, y: [f64; 2], label: &str, curve: usize| Marker {
        x,
        y,
        label: label.into(),
        curve,
    };
    let markers = vec![
        marker(Some(10.0), [0.5, 0.5], "seed model: medial", 0),
        marker(Some(20.0), [0.4, 0.4], "seed model: medial", 0),
        marker(Some(30.0), [0.2, 0.6], "in vivo: lateral", 1),
        marker(None, [0.8, 0.8], "seed model: lateral maximum", 1),
    ];
    let files = TF_FORCES.write_with(series.table(), &dir, markers).unwrap();
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    for label in ["seed model: medial", "in vivo: lateral", "seed model: lateral maximum"] {
        assert_eq!(svg.matches(label).count(), 1, "{label} in {svg}");
    }
    // The range is a bar with two caps (three lines) in the second colour.
    let lines = |colour: &str| {
        svg.lines()
            .filter(|l| l.starts_with("<polyline") && l.contains(colour))
            .count()
    };
    assert!(lines("stroke=\"#FF7F0E\"") >= 1 + 1 + 3 + 30, "{svg}");
    // A marker outside the curves widens the axes to show it.
    let ticks = |svg: &str| -> Vec<f64> {
        svg.split('>')
            .filter_map(|t| t.split('<').next()?.trim().parse::<f64>().ok())
            .collect()
    };
    let reaches = |svg: &str| {
        let t = ticks(svg);
        (t.iter().any(|v| (4.5..=5.5).contains(v)), t.iter().any(|v| *v >= 140.0))
    };
    assert_eq!(reaches(&svg), (false, false), "{:?}", ticks(&svg));
    let far = vec![marker(Some(150.0), [5.0, 5.0], "far", 0)];
    let files = TF_FORCES.write_with(series.table(), &dir, far).unwrap();
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    assert_eq!(reaches(&svg), (true, true), "{:?}", ticks(&svg));
}

#[test]
fn a_figure_that_cannot_be_saved_says_why_in_words() {
    let dir = Scratch::new("figure-unsaveable");
    let series = sweep(&dir);
    // A directory where the PNG should go: the save fails at the file system.
    std::fs::create_dir_all(dir.join("tf_forces.png")).unwrap();
    let e = TF_FORCES.write(series.table(), &dir).unwrap_err().to_string();
    assert!(e.contains("tf_forces.png: cannot draw the figure:"), "{e}");
    assert!(e.contains("Is a directory (os error 21)"), "{e}");
    assert!(
        !e.contains("Os {") && !e.contains("IOError") && !e.contains("ImageError"),
        "{e}"
    );
}
