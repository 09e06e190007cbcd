//! The exact design gradients (`simulate_with_gradient`) against central
//! differences of `simulate` (docs/numerics.md, *Design gradients*).

use flapopt::design::gradient::{orbit_gradient, Quantities};
use flapopt::physics::model::Model;
use flapopt::{simulate_from, simulate_with_gradient, DesignVariable, Params, ProblemFile};

/// Coarse numerics where the check still means something: the gradient is
/// that of the discrete cycle, whatever its resolution.
fn coarse(mut p: Params) -> Params {
    p.numerics.strips = 10;
    p.numerics.steps_per_cycle = 100;
    p.numerics.periodic_tol = 1e-12;
    p
}

fn set(p: &mut Params, v: DesignVariable, x: f64) {
    match v {
        DesignVariable::KAlpha => p.hinge.k_alpha_nm_per_rad = x,
        DesignVariable::KPhi => p.thorax.k_phi_nm_per_rad = x,
        DesignVariable::Amplitude => p.drive.amplitude_deg = x,
        DesignVariable::Frequency => p.drive.frequency_hz = x,
    }
}

/// Central differences of the quantities in v at relative steps `rel`.
fn central(p: &Params, v: DesignVariable, x: f64, rel: f64, start: &flapopt::PeriodicState) -> Quantities {
    let h = rel * x;
    let at = |s: f64| {
        let mut q = p.clone();
        set(&mut q, v, x + s * h);
        Quantities::of(&simulate_from(&q, start).unwrap())
    };
    let (a, b) = (at(1.0), at(-1.0));
    let n: Vec<f64> = a.named().iter().zip(b.named()).map(|(a, b)| (a.1 - b.1) / (2.0 * h)).collect();
    Quantities {
        mean_lift_n: n[0],
        mean_power_w: n[1],
        mean_positive_power_w: n[2],
        lift_per_power_n_per_w: n[3],
        lift_per_positive_power_n_per_w: n[4],
        peak_driver_torque_nm: n[5],
        peak_driver_power_w: n[6],
    }
}

#[test]
fn study() {
    let p = coarse(Params::hawkmoth_benchmark());
    let (r, g) = simulate_with_gradient(&p, &[]).unwrap();
    println!("values {:?}\nsim {:?}", g.values, Quantities::of(&r));
    for (i, (v, d)) in g.derivatives.iter().enumerate() {
        println!("{v:?} exact {:?}", d.named());
        for rel in [1e-2, 1e-3, 1e-4, 1e-5] {
            let fd = central(&p, *v, g.at[i], rel, &r.periodic_state);
            println!("  {rel:e} {:?}", fd.named());
        }
    }
}
