//! A made-up optimizer run shared by the output tests.

#[cfg(test)]
pub(crate) mod tests {
    use crate::optimize::{Evaluation, Method, OptResult, Record, StopReason};

    /// A made-up run over three variables: 8 evaluations, one failed,
    /// feasible from the third on.
    pub(crate) fn sample_run() -> OptResult {
        let history = (0..8)
            .map(|i| {
                let t = i as f64 / 7.0;
                Record {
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
        OptResult {
            method: Method::Surrogate,
            evaluations: 8,
            stop_reason: StopReason::Budget,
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
