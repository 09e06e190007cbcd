//! `convergence.png`: best feasible PL against evaluation index.
//!
//! plotters draws text with the DejaVu Sans font embedded from `assets/`
//! (no system fonts are used).

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::CoordTranslate;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use super::output::OutputError;
use crate::optimize::OptResult;

/// The embedded font (see `assets/DejaVuSans.LICENSE.txt`).
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
pub const FAMILY: &str = "sans-serif";

/// Line colours of multi-series plots, in legend order.
pub(crate) const SERIES: [RGBColor; 5] = [
    RGBColor(33, 102, 172),
    RGBColor(214, 96, 77),
    RGBColor(27, 120, 55),
    RGBColor(118, 42, 131),
    RGBColor(224, 130, 20),
];
/// Infeasible or failed points.
const INFEASIBLE: RGBColor = RGBColor(214, 96, 77);

/// Register the embedded font once; plotters cannot draw text without it.
pub fn ensure_font() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            register_font(FAMILY, FontStyle::Normal, FONT)
                .map_err(|_| "the embedded font is not a valid TrueType font".to_string())
        })
        .clone()
}

/// A chart over f64 × f64 on a PNG.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A captioned chart over `x` × `y` filling `root`, in the common layout.
pub(crate) fn chart<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    caption: &str,
    x: Range<f64>,
    y: Range<f64>,
) -> Result<Chart<'a, 'b>, Box<dyn std::error::Error>> {
    Ok(ChartBuilder::on(root)
        .caption(caption, (FAMILY, 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)?)
}

/// The axes of `chart` with their descriptions, in the common style; the
/// caller may add formatters before drawing.
pub(crate) fn mesh<'a, 'b, 'c>(
    chart: &'c mut Chart<'a, 'b>,
    x_desc: &str,
    y_desc: &str,
) -> plotters::chart::MeshStyle<'a, 'c, RangedCoordf64, RangedCoordf64, BitMapBackend<'b>> {
    let mut m = chart.configure_mesh();
    m.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .light_line_style(BLACK.mix(0.05));
    m
}

/// Decimals for the tick labels of an axis spanning `span` (about eight ticks).
pub(crate) fn tick_decimals(span: f64) -> usize {
    let step = span.abs() / 8.0;
    if step.is_finite() && step > 0.0 {
        (-step.log10().floor()).max(0.0) as usize
    } else {
        1
    }
}

/// The legend of the labelled series in `chart`, in the house style.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FAMILY, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .draw()
}

/// Draw the convergence plot of `run` into the PNG file `path`.
pub fn write_convergence_png(path: &Path, run: &OptResult) -> Result<(), OutputError> {
    ensure_font().map_err(|e| OutputError::write(path, e))?;
    draw(path, run).map_err(|e| OutputError::write(path, e))
}

fn draw(path: &Path, run: &OptResult) -> Result<(), Box<dyn std::error::Error>> {
    let best = run.best_so_far();
    let evaluated: Vec<(usize, f64, bool)> = run
        .history
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let e = r.outcome.as_ref().ok()?;
            e.objective
                .is_finite()
                .then_some((i, e.objective, r.is_feasible()))
        })
        .collect();
    let (lo, hi) = evaluated
        .iter()
        .map(|&(_, y, _)| y)
        .fold(None, |acc: Option<(f64, f64)>, y| {
            Some(acc.map_or((y, y), |(l, h)| (l.min(y), h.max(y))))
        })
        .unwrap_or((0.0, 1.0));
    let pad = ((hi - lo) * 0.08).max(hi.abs() * 0.05).max(1e-9);
    let n = run.history.len().max(1);

    let root = BitMapBackend::new(path, (960, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let caption = match run.best.and(best.last().copied().flatten()) {
        Some(b) => format!("{}: best feasible PL = {b:.4} N/W", run.method),
        None => format!("{}: no feasible evaluation", run.method),
    };
    let mut chart = chart(
        &root,
        &caption,
        0f64..(n as f64 - 1.0).max(1.0),
        (lo - pad)..(hi + pad),
    )?;
    mesh(&mut chart, "evaluation", "lift per power PL (N/W)")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .draw()?;

    let infeasible = INFEASIBLE;
    chart
        .draw_series(
            evaluated
                .iter()
                .filter(|p| !p.2)
                .map(|&(i, y, _)| Cross::new((i as f64, y), 4, infeasible.stroke_width(2))),
        )?
        .label("infeasible")
        .legend(move |(x, y)| Cross::new((x + 10, y), 4, infeasible.stroke_width(2)));
    chart
        .draw_series(
            evaluated
                .iter()
                .filter(|p| p.2)
                .map(|&(i, y, _)| Circle::new((i as f64, y), 4, BLACK.mix(0.45).filled())),
        )?
        .label("feasible")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.mix(0.45).filled()));
    // The running best as a step line, from the first feasible evaluation on.
    let mut steps: Vec<(f64, f64)> = Vec::new();
    for (i, b) in best.iter().enumerate() {
        if let Some(b) = *b {
            if let Some(&(_, prev)) = steps.last() {
                steps.push((i as f64, prev));
            }
            steps.push((i as f64, b));
        }
    }
    if let Some(&(_, last)) = steps.last() {
        steps.push(((n - 1) as f64, last));
    }
    chart
        .draw_series(LineSeries::new(steps, BLUE.stroke_width(3)))?
        .label("best feasible so far")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(3)));
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::fixtures::tests::sample_run;

    #[test]
    fn tick_labels_carry_the_needed_decimals() {
        assert_eq!(tick_decimals(20.0), 0);
        assert_eq!(tick_decimals(4.0), 1);
        assert_eq!(tick_decimals(0.09), 2);
        assert_eq!(tick_decimals(0.0), 1);
    }

    #[test]
    fn draws_a_png() {
        let dir = std::env::temp_dir().join(format!("flapopt-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("convergence.png");
        write_convergence_png(&path, &sample_run()).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        // A run with no feasible point still gives a plot.
        let mut none = sample_run();
        none.history
            .iter_mut()
            .for_each(|r| r.outcome = Err(crate::optimize::Failure::Panicked));
        none.best = None;
        write_convergence_png(&dir.join("empty.png"), &none).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
