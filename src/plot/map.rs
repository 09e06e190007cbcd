//! The pictures of a sweep: for two axes, a heat map per quantity (colour
//! bar, axes with units, log axes for log ranges, the iso-line L̄ = L_min
//! when the problem has a lift requirement, failed points grey and
//! hatched); for one axis, a line plot per quantity (failed points are gaps,
//! marked × on the axis).
//!
//! Log axes are drawn in log10 coordinates with ticks placed and labelled
//! at physical values, so both scales share one chart type.

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::output::OutputError;
use super::style::{draw_legend, ensure_font, FAMILY};
use crate::table::sweep::{human, SweepTable};
use crate::design::Scale;
use crate::study::{Axis, Quantity, QUANTITIES};

/// Map size (pixels).
pub const MAP_SIZE: (u32, u32) = (900, 680);
/// Line-plot size (pixels).
pub const LINE_SIZE: (u32, u32) = (900, 560);

/// A warm grey: anti-aliased text (pure greys) never produces it.
const FAILED_FILL: RGBColor = RGBColor(206, 204, 200);
const FAILED_HATCH: RGBColor = RGBColor(120, 120, 120);
const ISO_LINE: RGBColor = RGBColor(230, 25, 25);

type Error = Box<dyn std::error::Error>;

/// A linear f64 axis with ticks where we put them (plotters' own
/// `WithKeyPoints` loses the label formatting of `f64` ranges).
struct Ticked {
    inner: RangedCoordf64,
    ticks: Vec<f64>,
}

fn ticked(lo: f64, hi: f64, ticks: Vec<f64>) -> Ticked {
    Ticked {
        inner: RangedCoordf64::from(lo..hi),
        ticks,
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

/// Draw every picture of a complete sweep into `dir`: `map_<column>.png`
/// for two axes, `plot_<column>.png` for one.
pub fn write_sweep_plots(
    dir: &Path,
    axes: &[Axis],
    min_lift_n: Option<f64>,
    table: &SweepTable,
) -> Result<Vec<PathBuf>, OutputError> {
    ensure_font().map_err(|e| OutputError::write(dir, e))?;
    let grid: usize = axes.iter().map(|a| a.n).product();
    if table.rows.len() != grid || axes.iter().any(|a| a.n < 2) {
        return Err(OutputError::write(
            dir,
            format!(
                "{} rows do not fill the {grid}-point grid",
                table.rows.len()
            ),
        ));
    }
    let lift = table.values(QUANTITIES[0].column);
    let mut written = Vec::new();
    for q in QUANTITIES.iter().filter(|q| q.plotted) {
        let values = table.values(q.column);
        let (name, drawn) = match axes {
            [x] => (format!("plot_{}.png", q.column), {
                let path = dir.join(format!("plot_{}.png", q.column));
                let level = min_lift_n.filter(|_| q.column == QUANTITIES[0].column);
                draw_line(&path, x, q, &values, level).map(|()| path)
            }),
            [x, y] => (format!("map_{}.png", q.column), {
                let path = dir.join(format!("map_{}.png", q.column));
                let iso = min_lift_n.map(|l| (l, lift.as_slice()));
                draw_map(&path, x, y, q, &values, iso).map(|()| path)
            }),
            _ => continue,
        };
        written.push(drawn.map_err(|e| OutputError::write(&dir.join(name), e))?);
    }
    Ok(written)
}

/// One map of `values` (grid order, `None` = failed) over `x × y`, with
/// the iso-line `iso.0` of `iso.1` when given: for a quantity that is not a
/// sweep column (e.g. derived from two of them).
pub fn write_map(
    path: &Path,
    axes: (&Axis, &Axis),
    q: &Quantity,
    values: &[Option<f64>],
    iso: Option<(f64, &[Option<f64>])>,
) -> Result<(), OutputError> {
    ensure_font().map_err(|e| OutputError::write(path, e))?;
    draw_map(path, axes.0, axes.1, q, values, iso).map_err(|e| OutputError::write(path, e))
}

/// Plot coordinate of a physical value (log10 on log axes).
fn to_plot(axis: &Axis, v: f64) -> f64 {
    match axis.scale {
        Scale::Log => v.log10(),
        Scale::Linear => v,
    }
}

fn from_plot(axis: &Axis, u: f64) -> f64 {
    match axis.scale {
        Scale::Log => 10f64.powf(u),
        Scale::Linear => u,
    }
}

/// Ticks at 1, 2, 5 × 10^k spaced for about `target` marks in [lo, hi].
fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let raw = (hi - lo) / target.max(1) as f64;
    if !(raw.is_finite() && raw > 0.0) {
        return vec![lo];
    }
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    // Round away binary noise (0.6000000000000001 → 0.6).
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            format!("{v:.decimals$}").parse().unwrap_or(v)
        })
        .collect()
}

/// Tick positions (plot coordinates) of `axis` over [lo, hi].
fn axis_ticks(axis: &Axis, lo: f64, hi: f64) -> Vec<f64> {
    match axis.scale {
        Scale::Linear => nice_ticks(lo, hi, 6),
        Scale::Log => {
            let decades = hi - lo;
            let per_decade: &[f64] = if decades > 6.0 {
                &[1.0]
            } else if decades >= 1.5 {
                &[1.0, 3.0]
            } else {
                &[1.0, 2.0, 5.0]
            };
            let mut ticks: Vec<f64> = ((lo.floor() as i64)..=(hi.ceil() as i64))
                .flat_map(|k| {
                    per_decade
                        .iter()
                        .map(move |m| (m * 10f64.powi(k as i32)).log10())
                })
                .filter(|u| *u >= lo - 1e-12 && *u <= hi + 1e-12)
                .collect();
            if decades > 12.0 {
                let every = (decades / 6.0).ceil() as usize;
                ticks = ticks.into_iter().step_by(every).collect();
            }
            if ticks.len() < 3 {
                // Less than about half a decade: linear ticks in value space.
                ticks = nice_ticks(10f64.powf(lo), 10f64.powf(hi), 5)
                    .into_iter()
                    .map(f64::log10)
                    .collect();
            }
            ticks
        }
    }
}

/// Cell edges around the points `u` (plot coordinates): midpoints, and half
/// a spacing beyond each end.
fn cell_edges(u: &[f64]) -> Vec<f64> {
    let n = u.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(u[0] - 0.5 * (u[1] - u[0]));
    e.extend(u.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(u[n - 1] + 0.5 * (u[n - 1] - u[n - 2]));
    e
}

/// The range of the finite values, widened when flat or empty.
fn value_range(values: &[Option<f64>]) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    if lo > hi {
        return None;
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let pad = (hi.abs() * 0.05).max(1e-12);
        return Some((lo - pad, hi + pad));
    }
    Some((lo, hi))
}

/// The title: the quantity, the iso-line's level (maps), the failures.
fn caption(q: &Quantity, iso_level: Option<f64>, failed: usize) -> String {
    let mut c = q.label();
    if let Some(l) = iso_level {
        c.push_str(&format!(" · red: lift {} N", human(l)));
    }
    if failed > 0 {
        c.push_str(&format!(" · grey: {failed} failed"));
    }
    c
}

/// The title's font size in px: 22, or smaller where the title would be
/// wider than `width` px (this font takes about 0.4 em per character;
/// 0.45 leaves a margin).
fn caption_size(title: &str, width: u32) -> f64 {
    let chars = title.chars().count().max(1) as f64;
    (f64::from(width) / (0.45 * chars)).min(22.0)
}

/// One heat map of `values` (index = ix + nx·iy).
fn draw_map(
    path: &Path,
    x: &Axis,
    y: &Axis,
    q: &Quantity,
    values: &[Option<f64>],
    iso: Option<(f64, &[Option<f64>])>,
) -> Result<(), Error> {
    let ux: Vec<f64> = x.values().iter().map(|&v| to_plot(x, v)).collect();
    let uy: Vec<f64> = y.values().iter().map(|&v| to_plot(y, v)).collect();
    let (ex, ey) = (cell_edges(&ux), cell_edges(&uy));
    let (x0, x1) = (ex[0], ex[ex.len() - 1]);
    let (y0, y1) = (ey[0], ey[ey.len() - 1]);
    let failed = values.iter().filter(|v| v.is_none()).count();
    let range = value_range(values);
    // The iso-line (and its mention in the title only where it is drawn).
    let segments = iso.map_or_else(Vec::new, |(level, lift)| marching_squares(&ux, &uy, lift, level));

    let root = BitMapBackend::new(path, MAP_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (main, bar) = root.split_horizontally(MAP_SIZE.0 - 150);
    let title = caption(q, iso.filter(|_| !segments.is_empty()).map(|i| i.0), failed);
    let mut chart = ChartBuilder::on(&main)
        .caption(&title, (FAMILY, caption_size(&title, MAP_SIZE.0 - 150)))
        .margin(14)
        .x_label_area_size(54)
        .y_label_area_size(86)
        .build_cartesian_2d(
            ticked(x0, x1, axis_ticks(x, x0, x1)),
            ticked(y0, y1, axis_ticks(y, y0, y1)),
        )?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x.label())
        .y_desc(y.label())
        .x_label_formatter(&|u| human(from_plot(x, *u)))
        .y_label_formatter(&|u| human(from_plot(y, *u)))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()?;
    let nx = ux.len();
    let cells = values.iter().enumerate().map(|(i, v)| {
        let (ix, iy) = (i % nx, i / nx);
        let corners = [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])];
        let color = match (v, range) {
            (Some(v), Some((lo, hi))) => ViridisRGB::get_color_normalized(*v, lo, hi),
            _ => FAILED_FILL,
        };
        Rectangle::new(corners, color.filled())
    });
    chart.draw_series(cells)?;
    // Hatch the failed cells: two diagonals each, which join across
    // neighbouring failed cells.
    let hatch = values
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_none())
        .flat_map(|(i, _)| {
            let (ix, iy) = (i % nx, i / nx);
            let (a, b) = ((ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1]));
            let mid = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
            [
                PathElement::new(vec![a, b], FAILED_HATCH.stroke_width(1)),
                PathElement::new(
                    vec![(a.0, mid.1), (mid.0, b.1)],
                    FAILED_HATCH.stroke_width(1),
                ),
                PathElement::new(
                    vec![(mid.0, a.1), (b.0, mid.1)],
                    FAILED_HATCH.stroke_width(1),
                ),
            ]
        });
    chart.draw_series(hatch)?;
    chart.draw_series(
        segments
            .into_iter()
            .map(|(a, b)| PathElement::new(vec![a, b], ISO_LINE.stroke_width(3))),
    )?;
    draw_colour_bar(&bar, q, range)?;
    root.present()?;
    Ok(())
}

/// The colour bar beside a map, labelled with the quantity and its unit.
fn draw_colour_bar(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    q: &Quantity,
    range: Option<(f64, f64)>,
) -> Result<(), Error> {
    let (lo, hi) = range.unwrap_or((0.0, 1.0));
    let mut bar = ChartBuilder::on(area)
        .margin_top(50)
        .margin_bottom(68)
        .margin_right(8)
        .y_label_area_size(86)
        .build_cartesian_2d(0f64..1.0, ticked(lo, hi, nice_ticks(lo, hi, 6)))?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(q.label())
        .y_label_formatter(&|v| human(*v))
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    if range.is_some() {
        let steps = 200;
        bar.draw_series((0..steps).map(|k| {
            let a = lo + (hi - lo) * k as f64 / steps as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
            let c = ViridisRGB::get_color_normalized(0.5 * (a + b), lo, hi);
            Rectangle::new([(0.0, a), (1.0, b)], c.filled())
        }))?;
    } else {
        bar.draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (1.0, hi)],
            FAILED_FILL.filled(),
        )))?;
    }
    Ok(())
}

type Segment = ((f64, f64), (f64, f64));

/// The iso-line `f = level` of values on the grid `ux × uy` (index =
/// ix + nx·iy) as segments, by marching squares; squares with a failed
/// corner are skipped, saddles are resolved by the centre's mean.
pub fn marching_squares(ux: &[f64], uy: &[f64], f: &[Option<f64>], level: f64) -> Vec<Segment> {
    let nx = ux.len();
    let mut out = Vec::new();
    for iy in 0..uy.len().saturating_sub(1) {
        for ix in 0..nx.saturating_sub(1) {
            // Corners counter-clockwise from bottom-left.
            let idx = [
                ix + nx * iy,
                ix + 1 + nx * iy,
                ix + 1 + nx * (iy + 1),
                ix + nx * (iy + 1),
            ];
            let pos = [
                (ux[ix], uy[iy]),
                (ux[ix + 1], uy[iy]),
                (ux[ix + 1], uy[iy + 1]),
                (ux[ix], uy[iy + 1]),
            ];
            let Some(v) = idx
                .iter()
                .map(|&i| f.get(i).copied().flatten())
                .collect::<Option<Vec<f64>>>()
            else {
                continue;
            };
            // Crossing points on edges k = (corner k, corner k+1).
            let crossings: Vec<(usize, (f64, f64))> = (0..4)
                .filter_map(|k| {
                    let (a, b) = (v[k], v[(k + 1) % 4]);
                    if (a >= level) == (b >= level) {
                        return None;
                    }
                    let t = (level - a) / (b - a);
                    let (p, r) = (pos[k], pos[(k + 1) % 4]);
                    Some((k, (p.0 + t * (r.0 - p.0), p.1 + t * (r.1 - p.1))))
                })
                .collect();
            match crossings.as_slice() {
                [(_, a), (_, b)] => out.push((*a, *b)),
                [a, b, c, d] => {
                    // Saddle: corner 0 and 2 are on one side. If the centre
                    // is on corner 0's side, the line cuts corners 1 and 3
                    // off, else corners 0 and 2.
                    let centre = v.iter().sum::<f64>() / 4.0;
                    let joins_02 = (centre >= level) == (v[0] >= level);
                    if joins_02 {
                        // Cut off corner 1 (edges 0,1) and corner 3 (edges 2,3).
                        out.push((a.1, b.1));
                        out.push((c.1, d.1));
                    } else {
                        // Cut off corner 0 (edges 3,0) and corner 2 (edges 1,2).
                        out.push((d.1, a.1));
                        out.push((b.1, c.1));
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// One line plot of `values` over the axis; `level` adds a dashed line.
fn draw_line(
    path: &Path,
    x: &Axis,
    q: &Quantity,
    values: &[Option<f64>],
    level: Option<f64>,
) -> Result<(), Error> {
    let u: Vec<f64> = x.values().iter().map(|&v| to_plot(x, v)).collect();
    let (x0, x1) = (u[0], u[u.len() - 1]);
    let padx = 0.02 * (x1 - x0);
    let failed = values.iter().filter(|v| v.is_none()).count();
    let (lo, hi) = {
        let with_level: Vec<Option<f64>> = values.iter().copied().chain([level]).collect();
        value_range(&with_level).unwrap_or((0.0, 1.0))
    };
    let pad = 0.08 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);

    let root = BitMapBackend::new(path, LINE_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let title = caption(q, None, failed);
    let mut chart = ChartBuilder::on(&root)
        .caption(&title, (FAMILY, caption_size(&title, LINE_SIZE.0)))
        .margin(16)
        .x_label_area_size(54)
        .y_label_area_size(90)
        .build_cartesian_2d(
            ticked(x0 - padx, x1 + padx, axis_ticks(x, x0 - padx, x1 + padx)),
            ticked(lo, hi, nice_ticks(lo, hi, 6)),
        )?;
    chart
        .configure_mesh()
        .x_desc(x.label())
        .y_desc(q.label())
        .x_label_formatter(&|v| human(from_plot(x, *v)))
        .y_label_formatter(&|v| human(*v))
        .light_line_style(WHITE)
        .bold_line_style(BLACK.mix(0.12))
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .draw()?;
    let blue = RGBColor(31, 100, 180);
    // One line per run of successful points: failures are gaps.
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (&ui, v) in u.iter().zip(values) {
        match v {
            Some(v) => runs.last_mut().map_or((), |r| r.push((ui, *v))),
            None => runs.push(Vec::new()),
        }
    }
    for run in runs.into_iter().filter(|r| !r.is_empty()) {
        chart.draw_series(LineSeries::new(run.clone(), blue.stroke_width(2)))?;
        chart.draw_series(run.into_iter().map(|p| Circle::new(p, 3, blue.filled())))?;
    }
    if failed > 0 {
        chart
            .draw_series(
                u.iter()
                    .zip(values)
                    .filter(|(_, v)| v.is_none())
                    .map(|(&ui, _)| {
                        Cross::new((ui, lo + 0.03 * (hi - lo)), 6, FAILED_HATCH.stroke_width(2))
                    }),
            )?
            .label("failed point")
            .legend(|(px, py)| Cross::new((px + 10, py), 6, FAILED_HATCH.stroke_width(2)));
    }
    if let Some(level) = level {
        let dashes = (0..60).filter(|k| k % 2 == 0).map(|k| {
            let a = x0 - padx + (x1 - x0 + 2.0 * padx) * k as f64 / 60.0;
            let b = x0 - padx + (x1 - x0 + 2.0 * padx) * (k + 1) as f64 / 60.0;
            PathElement::new(vec![(a, level), (b, level)], ISO_LINE.stroke_width(2))
        });
        chart
            .draw_series(dashes)?
            .label(format!("required lift {} N", human(level)))
            .legend(|(px, py)| {
                PathElement::new(vec![(px, py), (px + 22, py)], ISO_LINE.stroke_width(2))
            });
    }
    if failed > 0 || level.is_some() {
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        assert_eq!(nice_ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        // The smallest 1-2-5 step of at least (62 - 28) / 6 = 5.7 is 10.
        assert_eq!(nice_ticks(28.0, 62.0, 6), vec![30.0, 40.0, 50.0, 60.0]);
        let log = Axis::parse("--x", "k_phi_nm_per_rad=1e-3..1:3:log").unwrap();
        let t: Vec<f64> = axis_ticks(&log, -3.0, 0.0)
            .iter()
            .map(|u| from_plot(&log, *u))
            .collect();
        assert_eq!(t.len(), 7);
        assert!(
            (t[1] - 3e-3).abs() < 1e-15 && (t[6] - 1.0).abs() < 1e-12,
            "{t:?}"
        );
    }

    #[test]
    fn iso_line_crosses_where_the_values_do() {
        // f = x + y on a 3 × 2 grid; f = 1.5 crosses edges at known points.
        let ux = [0.0, 1.0, 2.0];
        let uy = [0.0, 1.0];
        let f: Vec<Option<f64>> = [0.0, 1.0, 2.0, 1.0, 2.0, 3.0].map(Some).to_vec();
        let segs = marching_squares(&ux, &uy, &f, 1.5);
        assert_eq!(segs.len(), 2);
        assert_eq!(segs[0], ((1.0, 0.5), (0.5, 1.0)));
        assert_eq!(segs[1], ((1.5, 0.0), (1.0, 0.5)));
        // A failed corner drops its square only.
        let mut g = f.clone();
        g[0] = None;
        assert_eq!(marching_squares(&ux, &uy, &g, 1.5), vec![segs[1]]);
    }
}
