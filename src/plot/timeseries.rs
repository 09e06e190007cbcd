//! PNG pictures of one simulated cycle (the paper's Figs. 3–7 kinds):
//! flapping angles, wing deformation, lift and its parts, power and its
//! parts, against t/T with the downstrokes shaded.
//!
//! Downstroke: the half-stroke in which the driver angle φ increases
//! (φ̇ > 0); docs/model.md fixes no name for either half.

use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::output::OutputError;
use super::style::{chart, draw_legend, ensure_font, mesh, tick_decimals, SERIES};
use crate::simulate::TimeSeries;

/// Size of every time-history PNG (pixels).
pub const SIZE: (u32, u32) = (960, 540);

/// The files [`write_timeseries_pngs`] writes, in order.
pub const FILES: [&str; 4] = [
    "flapping_angles.png",
    "wing_deformation.png",
    "lift.png",
    "power.png",
];

/// One line of a plot.
struct Line<'a> {
    label: &'a str,
    values: Vec<f64>,
    width: u32,
}

/// One picture: a title, a quantity with its SI unit, and its lines.
struct Figure<'a> {
    file: &'a str,
    title: String,
    quantity: &'a str,
    unit: &'a str,
    lines: Vec<Line<'a>>,
}

fn degrees(x: &[f64]) -> Vec<f64> {
    x.iter().map(|v| v.to_degrees()).collect()
}

/// Write the four time-history PNGs of `ts` into `dir`; `title` heads each
/// (e.g. the problem and design). An empty series is an error.
pub fn write_timeseries_pngs(
    dir: &Path,
    ts: &TimeSeries,
    title: &str,
) -> Result<Vec<PathBuf>, OutputError> {
    let n = ts.t_s.len();
    let path0 = dir.join(FILES[0]);
    if n < 2 {
        return Err(OutputError::write(
            &path0,
            "the final cycle holds no samples",
        ));
    }
    ensure_font().map_err(|e| OutputError::write(&path0, e))?;
    let (x, shade) = cycle_fraction_and_downstrokes(ts);
    let line = |label, values: Vec<f64>, width| Line {
        label,
        values,
        width,
    };
    let figures = [
        Figure {
            file: FILES[0],
            title: format!("{title}: flapping angles"),
            quantity: "angle",
            unit: "°",
            lines: vec![
                line("driver φ", degrees(&ts.phi), 2),
                line("wing φ_w", degrees(&ts.phi_w), 3),
            ],
        },
        Figure {
            file: FILES[1],
            title: format!("{title}: pitch, twist and bending"),
            quantity: "angle",
            unit: "°",
            lines: vec![
                line("root pitch α", degrees(&ts.alpha), 3),
                line("tip twist η(R)", degrees(&ts.tip_twist), 2),
                line("tip bending ζ(R)", degrees(&ts.tip_bending), 2),
            ],
        },
        Figure {
            file: FILES[2],
            title: format!("{title}: lift"),
            quantity: "lift",
            unit: "N",
            lines: vec![
                line("total L", ts.lift_n.clone(), 3),
                line("translational", ts.lift_translational_n.clone(), 2),
                line("rotational", ts.lift_rotational_n.clone(), 2),
                line("coupling", ts.lift_coupling_n.clone(), 2),
                line("added mass", ts.lift_added_mass_n.clone(), 2),
            ],
        },
        Figure {
            file: FILES[3],
            title: format!("{title}: driver power"),
            quantity: "power",
            unit: "W",
            lines: vec![
                line("driver P = Q_φ·dφ/dt", ts.power_w.clone(), 3),
                line("aerodynamic", ts.power_aero_w.clone(), 2),
                line("inertial (dT/dt)", ts.power_inertial_w.clone(), 2),
                line("elastic (dV/dt)", ts.power_elastic_w.clone(), 2),
            ]
            .into_iter()
            .chain(
                // Structural damping's dissipation, where the wing has any
                // (docs/model.md §5.1).
                ts.power_structural_w
                    .iter()
                    .any(|&p| p != 0.0)
                    .then(|| line("structural damping", ts.power_structural_w.clone(), 2)),
            )
            .collect(),
        },
    ];
    let mut written = Vec::new();
    for fig in figures {
        let path = dir.join(fig.file);
        draw(&path, &fig, &x, &shade).map_err(|e| OutputError::write(&path, e))?;
        written.push(path);
    }
    Ok(written)
}

/// Grey bands over the `shade` intervals of t/T, from `y.start` to
/// `y.end`, with a legend entry.
pub fn draw_downstrokes<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    shade: &[(f64, f64)],
    y: std::ops::Range<f64>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let grey = BLACK.mix(0.08);
    chart
        .draw_series(
            shade
                .iter()
                .map(|&(a, b)| Rectangle::new([(a, y.start), (b, y.end)], grey.filled())),
        )?
        .label("downstroke (dφ/dt > 0)")
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], grey.filled()));
    Ok(())
}

/// The t/T of the samples of `ts` (t = Δt, …, T) and the intervals in
/// which the driver angle φ increases (see [`downstrokes`]).
pub fn cycle_fraction_and_downstrokes(ts: &TimeSeries) -> (Vec<f64>, Vec<(f64, f64)>) {
    let period = ts.t_s.last().copied().unwrap_or(1.0);
    let x: Vec<f64> = ts.t_s.iter().map(|t| t / period).collect();
    let shade = downstrokes(&x, &ts.phi);
    (x, shade)
}

/// The t/T intervals in which `phi` increases. The samples are at
/// t = Δt, …, T; the cycle's periodic start φ(0) = φ(T) is prepended.
pub fn downstrokes(x: &[f64], phi: &[f64]) -> Vec<(f64, f64)> {
    let Some(&last) = phi.last() else {
        return Vec::new();
    };
    let xs: Vec<f64> = std::iter::once(0.0).chain(x.iter().copied()).collect();
    let ps: Vec<f64> = std::iter::once(last).chain(phi.iter().copied()).collect();
    let mut out = Vec::new();
    let mut start = None;
    for i in 1..xs.len() {
        match (ps[i] > ps[i - 1], start) {
            (true, None) => start = Some(xs[i - 1]),
            (false, Some(s)) => {
                out.push((s, xs[i - 1]));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, xs[xs.len() - 1]));
    }
    out
}

/// An SI prefix that keeps the plotted numbers between 0.1 and 1000.
fn prefix(max_abs: f64) -> (&'static str, f64) {
    match max_abs {
        m if m >= 1.0 || m == 0.0 => ("", 1.0),
        m if m >= 1e-3 => ("m", 1e3),
        m if m >= 1e-6 => ("µ", 1e6),
        _ => ("n", 1e9),
    }
}

fn draw(
    path: &Path,
    fig: &Figure<'_>,
    x: &[f64],
    shade: &[(f64, f64)],
) -> Result<(), Box<dyn std::error::Error>> {
    let max_abs = fig
        .lines
        .iter()
        .flat_map(|l| l.values.iter())
        .fold(
            0.0f64,
            |m, v| if v.is_finite() { m.max(v.abs()) } else { m },
        );
    let (p, scale) = if fig.unit == "°" {
        ("", 1.0)
    } else {
        prefix(max_abs)
    };
    let (lo, hi) = fig
        .lines
        .iter()
        .flat_map(|l| l.values.iter())
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v * scale), h.max(v * scale))
        });
    let (lo, hi) = if lo.is_finite() {
        (lo, hi)
    } else {
        (-1.0, 1.0)
    };
    // Headroom above the data for the legend (upper right), so it never
    // hides a curve: the data fill the lower ~2/3 of the plot.
    let span = (hi - lo).max(1e-12);
    let (lo, hi) = (lo - 0.05 * span, hi + 0.5 * span);
    let decimals = tick_decimals(hi - lo);

    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = chart(&root, &fig.title, 0f64..1f64, lo..hi)?;
    let y_desc = format!("{} ({p}{})", fig.quantity, fig.unit);
    mesh(&mut chart, "time t/T (cycle fraction)", &y_desc)
        .x_label_formatter(&|v| format!("{v:.1}"))
        .y_label_formatter(&|v| format!("{v:.decimals$}"))
        .draw()?;
    draw_downstrokes(&mut chart, shade, lo..hi)?;
    if lo < 0.0 && hi > 0.0 {
        chart.draw_series(LineSeries::new(
            [(0.0, 0.0), (1.0, 0.0)],
            BLACK.mix(0.4).stroke_width(1),
        ))?;
    }
    for (i, l) in fig.lines.iter().enumerate() {
        let colour = if i == 0 {
            BLACK
        } else {
            SERIES[(i - 1) % SERIES.len()]
        };
        let style = colour.stroke_width(l.width);
        chart
            .draw_series(LineSeries::new(
                x.iter().zip(&l.values).map(|(&t, &v)| (t, v * scale)),
                style,
            ))?
            .label(l.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downstrokes_of_a_sine() {
        // φ = sin(2πt/T) sampled at t = T/8, ..., T: rising on [0, 1/4] and [3/4, 1].
        let x: Vec<f64> = (1..=8).map(|i| i as f64 / 8.0).collect();
        let phi: Vec<f64> = x
            .iter()
            .map(|t| (2.0 * std::f64::consts::PI * t).sin())
            .collect();
        let d = downstrokes(&x, &phi);
        assert_eq!(d.len(), 2, "{d:?}");
        assert!(
            (d[0].0 - 0.0).abs() < 1e-12 && (d[0].1 - 0.25).abs() < 1e-12,
            "{d:?}"
        );
        assert!(
            (d[1].0 - 0.75).abs() < 1e-12 && (d[1].1 - 1.0).abs() < 1e-12,
            "{d:?}"
        );
    }

    #[test]
    fn prefixes_keep_numbers_readable() {
        assert_eq!(prefix(0.024), ("m", 1e3));
        assert_eq!(prefix(3.2), ("", 1.0));
        assert_eq!(prefix(4e-4), ("µ", 1e6));
    }
}
