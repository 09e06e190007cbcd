//! A made-up simulation result and optimizer run shared by the output tests.

#[cfg(test)]
pub(crate) mod tests {
    use crate::optimize::runner::Alternative;
    use crate::optimize::{Evaluation, Method, OptResult, Record, StopReason};
    use crate::params::Acceleration;
    use crate::simulate::{Amplitudes, PeriodicState, Stability, Stats, Status, TimeSeries};
    use crate::simulate::SimResult;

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
            gradients: 0,
            kkt: None,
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

    /// A made-up result with a short final cycle.
    pub(crate) fn sample_result() -> SimResult {
        let n = 4;
        let col = |k: f64| (0..n).map(|i| k * i as f64).collect::<Vec<_>>();
        SimResult {
            mean_lift_n: 0.021,
            mean_power_w: 0.05,
            mean_positive_power_w: 0.07,
            mean_aero_dissipation_w: 0.04,
            mean_structural_dissipation_w: 0.0,
            lift_per_power_n_per_w: 0.42,
            converged: true,
            status: Status {
                solver: Acceleration::Shooting,
                requested: Acceleration::Shooting,
                periodic_residual: 3e-8,
                periodic_tol: 1e-7,
                converged: true,
                warm_start: false,
                fallback_from: None,
                refined_from: None,
            },
            stability: Stability {
                max_floquet_modulus: 0.63,
                stable: true,
                in_plane_modulus: 0.99999,
                in_plane_share: 0.84,
                in_plane_rule: "test",
                multipliers: vec![[0.99999, 0.0], [0.0, 0.63]],
                monodromy_offset: 0.0,
                modulus_error: None,
                verdict_steps: 400,
                resolved: true,
            },
            periodic_state: PeriodicState::default(),
            cycles: 12,
            amplitude_deg: Amplitudes {
                phi_w: 61.0,
                alpha: 40.0,
                tip_twist: 3.0,
                tip_bending: 2.0,
            },
            phase_lag_deg: 5.0,
            stats: Stats {
                cycles: 12,
                steps: 4800,
                ..Stats::default()
            },
            final_march: Default::default(),
            suspect: Vec::new(),
            final_cycle: TimeSeries {
                t_s: col(0.01),
                phi: col(1.0),
                phi_w: col(1.0),
                alpha: col(1.0),
                tip_twist: col(1.0),
                tip_bending: col(1.0),
                u_m: col(1.0),
                lift_n: col(1.0),
                lift_translational_n: col(1.0),
                lift_rotational_n: col(1.0),
                lift_coupling_n: col(1.0),
                lift_added_mass_n: col(1.0),
                power_w: col(1.0),
                power_inertial_w: col(1.0),
                power_aero_w: col(1.0),
                power_elastic_w: col(1.0),
                power_structural_w: col(0.0),
                driver_torque_nm: col(1.0),
            },
        }
    }
}
