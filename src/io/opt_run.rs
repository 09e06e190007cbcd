//! An optimizer run as plain data, the input of the optimize outputs.
//!
//! Mirrors `optimize::OptResult` field for field, so the outputs do not
//! depend on the optimizer crate's types beyond [`Evaluation`].

use crate::optimize::Evaluation;

/// One evaluation, in the optimizer's normalised coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct OptRecord {
    pub x: Vec<f64>,
    pub outcome: Result<Evaluation, String>,
}

/// The result of one optimizer run.
#[derive(Clone, Debug, PartialEq)]
pub struct OptRun {
    /// Method name as in `--method`.
    pub method: String,
    pub evaluations: usize,
    /// Why it stopped (kebab-case).
    pub stop_reason: String,
    /// Index into `history` of the best feasible evaluation.
    pub best: Option<usize>,
    /// Index of the least-violating evaluation (when none is feasible).
    pub least_violation: Option<usize>,
    pub history: Vec<OptRecord>,
}

impl OptRecord {
    pub fn is_feasible(&self) -> bool {
        self.outcome.as_ref().is_ok_and(Evaluation::is_feasible)
    }
}

impl OptRun {
    /// Best feasible objective after each evaluation (`None` before the first).
    pub fn best_so_far(&self) -> Vec<Option<f64>> {
        let mut best: Option<f64> = None;
        self.history
            .iter()
            .map(|r| {
                if let (true, Ok(e)) = (r.is_feasible(), &r.outcome) {
                    best = Some(best.map_or(e.objective, |b| b.max(e.objective)));
                }
                best
            })
            .collect()
    }

    pub fn feasible_count(&self) -> usize {
        self.history.iter().filter(|r| r.is_feasible()).count()
    }

    pub fn failed_count(&self) -> usize {
        self.history.iter().filter(|r| r.outcome.is_err()).count()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A made-up run over three variables: 8 evaluations, one failed,
    /// feasible from the third on.
    pub(crate) fn sample_run() -> OptRun {
        let history = (0..8)
            .map(|i| {
                let t = i as f64 / 7.0;
                OptRecord {
                    x: vec![t, 1.0 - t, 0.5],
                    outcome: if i == 4 {
                        Err("Newton-Raphson failed at cycle 3, step 17".to_string())
                    } else {
                        Ok(Evaluation {
                            objective: 0.2 + 0.1 * t + 0.05 * (i % 3) as f64,
                            constraints: vec![t - 0.2],
                        })
                    },
                }
            })
            .collect();
        OptRun {
            method: "surrogate".to_string(),
            evaluations: 8,
            stop_reason: "budget".to_string(),
            best: Some(5),
            least_violation: None,
            history,
        }
    }

    #[test]
    fn best_so_far_is_the_running_feasible_maximum() {
        let run = sample_run();
        let best = run.best_so_far();
        assert_eq!(best[0], None);
        assert_eq!(best[1], None);
        assert!(best[2].is_some());
        assert!(best.windows(2).all(|w| w[1] >= w[0]));
        assert_eq!(run.failed_count(), 1);
        assert_eq!(run.feasible_count(), 5);
    }
}
