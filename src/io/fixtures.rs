//! A made-up optimizer run shared by the output tests.

#[cfg(test)]
pub(crate) mod tests {
    use crate::optimize::runner::Alternative;
    use crate::optimize::{Evaluation, Method, OptResult, Record, StopReason};

    /// A made-up run over three variables: 8 evaluations, one failed,
    /// feasible from the third on; two local solves ended at 5 and 7.
    pub(crate) fn sample_run() -> OptResult {
        let history: Vec<Record> = (0..8)
            .map(|i| {
                let t = i as f64 / 7.0;
                Record {
                    x: vec![t, 1.0 - t, 0.5],
                    outcome: if i == 4 {
                        Err(crate::optimize::Failure::Problem(
                            "Newton-Raphson failed at cycle 3, step 17".to_string(),
                        ))
                    } else {
                        Ok(Evaluation {
                            objective: 0.2 + 0.1 * t + 0.05 * (i % 3) as f64,
                            constraints: vec![t - 0.2],
                        })
                    },
                }
            })
            .collect();
        let f = |i: usize| history[i].objective().unwrap_or(f64::NAN);
        let alternatives = vec![
            Alternative {
                index: 5,
                objective: f(5),
                margin: 0.0,
            },
            Alternative {
                index: 7,
                objective: f(7),
                margin: (f(5) - f(7)) / f(5),
            },
        ];
        OptResult {
            method: Method::Surrogate,
            evaluations: 8,
            stop_reason: StopReason::Budget,
            best: Some(5),
            least_violation: None,
            basins_explored: 2,
            alternatives,
            history,
            reused: 0,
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
