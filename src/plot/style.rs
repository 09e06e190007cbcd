//! The house style of every picture: the embedded font, the line colours,
//! the chart layout, axes, tick decimals and legend.
//!
//! plotters draws text with the DejaVu Sans font embedded from `assets/`
//! (no system fonts are used).

use std::ops::Range;
use std::sync::OnceLock;

use plotters::coord::CoordTranslate;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_carry_the_needed_decimals() {
        assert_eq!(tick_decimals(20.0), 0);
        assert_eq!(tick_decimals(4.0), 1);
        assert_eq!(tick_decimals(0.09), 2);
        assert_eq!(tick_decimals(0.0), 1);
    }
}
