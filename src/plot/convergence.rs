//! `convergence.png`: best feasible PL against evaluation index.

use std::path::Path;

use plotters::prelude::*;

use super::style::{chart, draw_legend, ensure_font, mesh};
use crate::optimize::OptResult;
use crate::output::OutputError;

/// Infeasible or failed points.
const INFEASIBLE: RGBColor = RGBColor(214, 96, 77);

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
    use crate::report::fixtures::tests::sample_run;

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
