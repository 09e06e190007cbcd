//! `front.png`: best PL against required lift, one line per thorax.

use std::path::Path;

use plotters::prelude::*;

use super::style::{chart, draw_legend, ensure_font, mesh, tick_decimals, SERIES};
use crate::output::OutputError;
use crate::params::ThoraxModel;
use crate::table::front::{thorax_name, FrontRow};

/// Size of `front.png` (pixels).
pub const FRONT_SIZE: (u32, u32) = (960, 560);

/// Draw `front.png`: best PL against required lift, one line per thorax;
/// lifts without a feasible design are crosses in the thorax's colour on
/// the lower axis.
pub fn write_front_png(path: &Path, rows: &[FrontRow], title: &str) -> Result<(), OutputError> {
    ensure_font().map_err(|e| OutputError::write(path, e))?;
    draw_front(path, rows, title).map_err(|e| OutputError::write(path, e))
}

fn draw_front(
    path: &Path,
    rows: &[FrontRow],
    title: &str,
) -> Result<(), Box<dyn std::error::Error>> {
    let feasible_pl = |r: &FrontRow| r.lift_per_power_n_per_w.filter(|_| r.feasible);
    let (x_lo, x_hi) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), r| {
            (l.min(r.min_lift_n), h.max(r.min_lift_n))
        });
    let (y_lo, y_hi) = rows
        .iter()
        .filter_map(feasible_pl)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    let (y_lo, y_hi) = if y_lo.is_finite() {
        let pad = ((y_hi - y_lo) * 0.1).max(y_hi.abs() * 0.05).max(1e-12);
        ((y_lo - pad).max(0.0), y_hi + pad)
    } else {
        (0.0, 1.0)
    };
    let (x_lo, x_hi) = if x_lo.is_finite() && x_hi > x_lo {
        let pad = (x_hi - x_lo) * 0.04;
        (x_lo - pad, x_hi + pad)
    } else {
        (0.0, 1.0)
    };
    // Lifts in mN when below 1 N.
    let (unit, scale) = if x_hi < 1.0 { ("mN", 1e3) } else { ("N", 1.0) };

    let root = BitMapBackend::new(path, FRONT_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = chart(&root, title, x_lo * scale..x_hi * scale, y_lo..y_hi)?;
    let x_desc = format!("required mean lift per wing ({unit})");
    let (xd, yd) = (
        tick_decimals((x_hi - x_lo) * scale),
        tick_decimals(y_hi - y_lo),
    );
    mesh(&mut chart, &x_desc, "best lift per power PL (N/W)")
        .x_label_formatter(&|v| format!("{v:.xd$}"))
        .y_label_formatter(&|v| format!("{v:.yd$}"))
        .draw()?;
    for (i, thorax) in [ThoraxModel::Compliant, ThoraxModel::Rigid]
        .into_iter()
        .enumerate()
    {
        let mine: Vec<&FrontRow> = rows.iter().filter(|r| r.thorax == thorax).collect();
        if mine.is_empty() {
            continue;
        }
        let colour = SERIES[i];
        let points: Vec<(f64, f64)> = mine
            .iter()
            .filter_map(|r| Some((r.min_lift_n * scale, feasible_pl(r)?)))
            .collect();
        let name = format!("{} thorax", thorax_name(thorax));
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(3)))?
            .label(name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
            });
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 5, colour.filled())))?;
        let missing: Vec<f64> = mine
            .iter()
            .filter(|r| feasible_pl(r).is_none())
            .map(|r| r.min_lift_n * scale)
            .collect();
        if !missing.is_empty() {
            let y = y_lo + (y_hi - y_lo) * (0.03 + 0.04 * i as f64);
            let style = colour.stroke_width(3);
            chart
                .draw_series(missing.into_iter().map(|x| Cross::new((x, y), 7, style)))?
                .label(format!(
                    "no feasible design ({} thorax)",
                    thorax_name(thorax)
                ))
                .legend(move |(x, y)| Cross::new((x + 10, y), 6, style));
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::front::tests::sample_rows;

    #[test]
    fn draws_a_png() {
        let dir = std::env::temp_dir().join(format!("flapopt-front-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rows = sample_rows();
        let path = dir.join("front.png");
        write_front_png(&path, &rows, "t").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
