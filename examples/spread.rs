//! Robustness and accuracy check over an optimizer-style spread of designs:
//! prints L̄, P̄ and the work counters of each (`cargo run --release
//! --example spread`), to compare two builds line by line. With the argument
//! `scaling` it runs the default design at 25/50/100 strips and 200/400/800
//! steps per cycle instead (the cases of `benches/simulate.rs`).
use flapopt::params::ThoraxModel;

fn main() {
    let t0 = std::time::Instant::now();
    if std::env::args().nth(1).as_deref() == Some("scaling") {
        for (strips, steps) in [(25, 400), (50, 400), (100, 400), (50, 200), (50, 800)] {
            let mut p = flapopt::test_models::hawkmoth();
            p.numerics.strips = strips;
            p.numerics.steps_per_cycle = steps;
            let t = std::time::Instant::now();
            let r = flapopt::simulate(&p).expect("converges");
            println!(
                "strips={strips} steps={steps}: {:?} L={:.15e} P={:.15e} cycles={} spc={} steps={} newton={} res={}",
                t.elapsed(),
                r.mean_lift_n,
                r.mean_power_w,
                r.cycles,
                r.stats.steps_per_cycle,
                r.stats.steps,
                r.stats.newton_iterations,
                r.stats.residual_evaluations
            );
        }
        return;
    }
    let mut cases = vec![(None, 5e-4, 3e-2, 60.0)];
    cases.push((Some(ThoraxModel::Rigid), 5e-4, 3e-2, 60.0));
    for ka in [1e-4, 3e-4, 1e-3, 3e-3] {
        for kp in [3e-3, 3e-2, 0.3] {
            for amp in [30.0, 55.0, 80.0] {
                cases.push((None, ka, kp, amp));
            }
        }
    }
    for (model, ka, kp, amp) in cases {
        let mut p = flapopt::test_models::hawkmoth();
        if let Some(m) = model {
            p.thorax.model = m;
        }
        p.hinge.k_alpha_nm_per_rad = ka;
        p.thorax.k_phi_nm_per_rad = kp;
        p.drive.amplitude_deg = amp;
        let tag = format!("{:?} ka={ka:e} kp={kp:e} amp={amp}", p.thorax.model);
        let t = std::time::Instant::now();
        let r = flapopt::simulate(&p);
        let tag = format!("{tag} [{:.0} ms]", t.elapsed().as_secs_f64() * 1e3);
        match r {
            Ok(r) => println!(
                "{tag}: L={:.15e} P={:.15e} cycles={} spc={} steps={} newton={} res={} jac={}",
                r.mean_lift_n,
                r.mean_power_w,
                r.cycles,
                r.stats.steps_per_cycle,
                r.stats.steps,
                r.stats.newton_iterations,
                r.stats.residual_evaluations,
                r.stats.jacobians
            ),
            Err(e) => println!("{tag}: ERR {e}"),
        }
    }
    eprintln!("total {:?}", t0.elapsed());
}
