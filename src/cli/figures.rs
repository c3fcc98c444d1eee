//! The run's figures: an SVG and a PNG per group of columns (coordinates,
//! speeds, multipliers, outputs) against time, with the embedded font so that the
//! text never depends on the fonts a machine has.

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

/// DejaVu Sans cut down to the characters figures use (`assets/fonts/`).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// The family the font is registered under: written verbatim as the SVG
/// `font-family`, so viewers without DejaVu Sans fall back to sans-serif.
const FAMILY: &str = "DejaVu Sans, sans-serif";

fn registered() -> bool {
    static DONE: OnceLock<bool> = OnceLock::new();
    *DONE.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).is_ok())
}

/// A figure: named columns over time.
pub struct Figure<'a> {
    /// The title.
    pub title: &'a str,
    /// The curves' names.
    pub names: &'a [String],
    /// The times.
    pub t: &'a [f64],
    /// One column per name, each as long as `t`.
    pub columns: Vec<Vec<f64>>,
}

/// `[lo, hi]` padded by 5 %, or around the value when flat or empty.
fn range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi {
        return -1.0..1.0;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    lo - pad..hi + pad
}

impl Figure<'_> {
    /// The figure's pixel size, SVG and PNG alike.
    const SIZE: (u32, u32) = (960, 540);

    /// Writes the figure as `STEM.svg` and `STEM.png` in `folder`,
    /// returning the files' names.
    pub fn write(&self, folder: &Path, stem: &str) -> Result<[String; 2], String> {
        if !registered() {
            return Err("the figures' font does not load".into());
        }
        let (svg, png) = (format!("{stem}.svg"), format!("{stem}.png"));
        let failed = |file: &str, e: String| format!("cannot draw {file}: {e}");
        let (svg_path, png_path) = (folder.join(&svg), folder.join(&png));
        let root = SVGBackend::new(&svg_path, Self::SIZE).into_drawing_area();
        self.draw(&root).map_err(|e| failed(&svg, e.to_string()))?;
        root.present().map_err(|e| failed(&svg, e.to_string()))?;
        let root = BitMapBackend::new(&png_path, Self::SIZE).into_drawing_area();
        self.draw(&root).map_err(|e| failed(&png, e.to_string()))?;
        root.present().map_err(|e| failed(&png, e.to_string()))?;
        Ok([svg, png])
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let x = range(self.t.iter().copied());
        let y = range(self.columns.iter().flatten().copied());
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, (FAMILY, 22))
            .margin(16)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x, y)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 16))
            .draw()?;
        for (k, (name, column)) in self.names.iter().zip(&self.columns).enumerate() {
            let style = Palette99::pick(k).stroke_width(2);
            // Breaks at non-finite values: a failed run's last rows may hold some.
            let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
            for (&t, &v) in self.t.iter().zip(column) {
                if v.is_finite() {
                    runs.last_mut().expect("one run").push((t, v));
                } else if !runs.last().expect("one run").is_empty() {
                    runs.push(Vec::new());
                }
            }
            chart
                .draw_series(LineSeries::new(std::iter::empty(), style))?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
            for run in runs {
                chart.draw_series(LineSeries::new(run, style))?;
            }
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    }
}
