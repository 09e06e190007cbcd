//! The optimum designs docs/benchmarks.md and docs/vehicles.md report, re-simulated
//! at the design `summary.json` gave (5 significant digits): every figure the
//! docs quote for them within its last shown digit, and each design a
//! local optimum of its problem file: no ±1 % step of one variable that stays
//! in the box and keeps every constraint raises PL by more than 0.02 %.
//!
//! The designs are those of `flapopt optimize` (default benchmark) and
//! `flapopt optimize problems/<vehicle>.toml`, both the global method, 100
//! simulations, seed 1.

use std::path::Path;

use flapopt::design::WingDesign;
use flapopt::params::Params;
use flapopt::problem::ProblemFile;
use flapopt::report::vehicle::VehicleReport;
use flapopt::simulate::{simulate, simulate_from, SimResult};

/// One reported design: the problem file (`None`: the built-in benchmark)
/// and k_α (N·m/rad), k_φ (N·m/rad), amplitude (°).
struct Reported {
    file: Option<&'static str>,
    k_alpha: f64,
    k_phi: f64,
    amplitude_deg: f64,
}

/// `flapopt optimize`'s optimum.
const DEFAULT_OPTIMUM: Reported = Reported {
    file: None,
    k_alpha: 3.3617407653142146e-4,
    k_phi: 1.0193516349375922e-2,
    amplitude_deg: 51.54217493535279,
};
/// `flapopt optimize problems/robobee.toml`'s optimum.
const ROBOBEE_OPTIMUM: Reported = Reported {
    file: Some("robobee.toml"),
    k_alpha: 3.8437822e-6,
    k_phi: 3.3709176e-5,
    amplitude_deg: 20.0,
};
/// `flapopt optimize problems/nano_hummingbird.toml`'s optimum.
const NANO_OPTIMUM: Reported = Reported {
    file: Some("nano_hummingbird.toml"),
    k_alpha: 1.1759332300164673e-3,
    k_phi: 8.471018291528548e-3,
    amplitude_deg: 41.638845304870316,
};

/// The problem, its design problem, and the parameters at the design.
fn load(d: &Reported) -> (ProblemFile, WingDesign, Params) {
    let path = d
        .file
        .map(|f| format!("{}/problems/{f}", env!("CARGO_MANIFEST_DIR")));
    let problem = ProblemFile::load(path.as_deref().map(Path::new), &[]).expect("problem file");
    let design = problem.design(None).expect("design problem");
    let mut params = problem.params.clone();
    params.hinge.k_alpha_nm_per_rad = d.k_alpha;
    params.thorax.k_phi_nm_per_rad = d.k_phi;
    params.drive.amplitude_deg = d.amplitude_deg;
    (problem, design, params)
}

/// `a` agrees with the quoted `b` to `rel` relative.
fn near(what: &str, a: f64, b: f64, rel: f64) {
    assert!(
        (a - b).abs() <= rel * b.abs(),
        "{what}: {a} against the quoted {b} (±{rel} relative)"
    );
}

/// PL and feasibility of one result under `design`'s objective and constraints.
fn assess(design: &WingDesign, r: &SimResult) -> (f64, bool) {
    let e = design.assess(r).expect("a usable result");
    (e.objective, e.is_feasible())
}

/// No in-box ±1 % step of one variable is feasible and better than `base`
/// by more than 2e-4 relative (the largest gain measured: 1.3e-4, k_φ × 0.99
/// at the Nano Hummingbird's optimum, where the run stops) (each step warm-started from `base`'s orbit).
fn assert_local_optimum(design: &WingDesign, params: &Params, base: &SimResult) {
    let (pl, _) = assess(design, base);
    for (var, spec) in design.variables() {
        for factor in [1.01, 0.99] {
            let v = var.get(params) * factor;
            if !(spec.min..=spec.max).contains(&v) {
                continue;
            }
            let mut p = params.clone();
            var.set(&mut p, v);
            // A neighbour with no periodic state is an infeasible point, as
            // the optimizer counts it.
            let Ok(r) = simulate_from(&p, &base.periodic_state) else {
                continue;
            };
            let (pl_step, feasible) = assess(design, &r);
            assert!(
                !feasible || pl_step <= pl * (1.0 + 2e-4),
                "{} × {factor}: feasible with PL {pl_step} against {pl}",
                var.key()
            );
        }
    }
}

#[test]
fn default_optimum() {
    // docs/benchmarks.md: PL 0.22613 at k_α 3.36e-4, k_φ 1.02e-2, 51.5°,
    // L̄ = 0.0200 N, largest Floquet multiplier 0.650 (outside the
    // refinement band: the file's 400 steps), lift constraint active.
    let (_, design, params) = load(&DEFAULT_OPTIMUM);
    let r = simulate(&params).expect("simulates");
    near("PL", r.lift_per_power_n_per_w, 0.22613, 1e-4);
    near("L", r.mean_lift_n, 0.0200, 2.5e-3);
    near("|mu|", r.stability.max_floquet_modulus, 0.6501, 1e-3);
    assert_eq!(r.stability.verdict_steps, 400);
    assert!(r.stability.stable);
    assert_local_optimum(&design, &params, &r);
}

/// The vehicle table (docs/vehicles.md)'s figures of one vehicle.
struct VehicleRow {
    total_lift_n: f64,
    lift_to_weight: f64,
    total_power_w: f64,
    specific_power_w_per_kg: f64,
    peak_driver_torque_nm: f64,
    peak_driver_power_w: f64,
    hover_min: Option<f64>,
    max_floquet_modulus: f64,
}

fn assert_vehicle(d: &Reported, row: &VehicleRow) {
    let (problem, design, params) = load(d);
    let r = simulate(&params).expect("simulates");
    let vehicle = problem.vehicle.as_ref().expect("a [vehicle] section");
    let v = VehicleReport::new(vehicle, &params, &r, design.power(), true).expect("a final cycle");
    // Three shown digits: within half of the last digit, plus rounding.
    let digit = 7e-3;
    near("total lift", v.total_lift_n, row.total_lift_n, digit);
    near("lift / weight", v.lift_to_weight, row.lift_to_weight, digit);
    near("total power", v.total_power_w, row.total_power_w, digit);
    near(
        "specific power",
        v.specific_power_w_per_kg,
        row.specific_power_w_per_kg,
        digit,
    );
    near(
        "peak torque",
        v.peak_driver_torque_nm,
        row.peak_driver_torque_nm,
        digit,
    );
    near(
        "peak power",
        v.peak_driver_power_w,
        row.peak_driver_power_w,
        digit,
    );
    match (v.hover_time_s, row.hover_min) {
        (Some(s), Some(min)) => near("hover", s / 60.0, min, digit),
        (None, None) => {}
        (got, quoted) => panic!("hover time {got:?} s against the quoted {quoted:?} min"),
    }
    near(
        "|mu|",
        r.stability.max_floquet_modulus,
        row.max_floquet_modulus,
        digit,
    );
    assert!(r.stability.stable);
    assert_local_optimum(&design, &params, &r);
}

#[test]
fn nano_hummingbird_optimum() {
    assert_vehicle(
        &NANO_OPTIMUM,
        &VehicleRow {
            total_lift_n: 0.187,
            lift_to_weight: 1.00,
            total_power_w: 1.24,
            specific_power_w_per_kg: 65.3,
            peak_driver_torque_nm: 8.82e-3,
            peak_driver_power_w: 1.19,
            hover_min: Some(10.7),
            max_floquet_modulus: 0.966,
        },
    );
}

/// docs/vehicles.md: the Nano Hummingbird file's global run (seed 1, 100
/// simulations) passes the ridge design where a run of the same file with
/// 50 midpoint strips and no damping ended (feasible and stable under the
/// file's settings, PL₊ 0.14447, largest |μ| 0.504): the reported design
/// is 4.2 % better in PL₊ (0.15050), stable with the thinner margin of
/// |μ| 0.966 ± 0.018 (refined at 800 steps).
#[test]
fn nano_hummingbird_run_passes_the_ridge_design() {
    let (_, design, params) = load(&NANO_OPTIMUM);
    let r = simulate(&params).expect("simulates");
    let (reported, feasible) = assess(&design, &r);
    assert!(feasible && r.stability.stable, "{:?}", r.stability);
    let (_, _, ridge_params) = load(&Reported {
        k_alpha: 0.0013076015668073175,
        k_phi: 0.01582155750236378,
        amplitude_deg: 52.57851420309704,
        ..NANO_OPTIMUM
    });
    let b = simulate(&ridge_params).expect("simulates");
    let (ridge, feasible) = assess(&design, &b);
    assert!(feasible && b.stability.stable, "{:?}", b.stability);
    near("ridge design: PL+", ridge, 0.14447, 5e-4);
    near("reported design: PL+", reported, 0.15050, 5e-4);
    near(
        "ridge design: |mu|",
        b.stability.max_floquet_modulus,
        0.504,
        2e-3,
    );
    near(
        "reported design: |mu|",
        r.stability.max_floquet_modulus,
        0.9656,
        1e-3,
    );
    assert_eq!(r.stability.verdict_steps, 800);
}

/// docs/vehicles.md: how far the RoboBee file's global run depends on the
/// seed. `flapopt optimize problems/robobee.toml --seeds 5` (measured: 4 of
/// 5 seeds within 1 % of the best, PL 0.2725; the fifth 6.8 % below) must
/// keep at least 3 of 5 seeds within 1 % and its best within 0.5 % of the
/// quoted 0.273. Which seeds miss is the optimizer's path, not asserted.
#[test]
#[ignore = "slow (a 5-seed optimisation, about a minute); .ci/run runs it"]
fn robobee_answer_depends_on_the_seed() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/robobee.toml");
    let (best, agreeing, seeds) = seeds_run(&[file.to_str().expect("path")]);
    near("RoboBee best PL over 5 seeds", best, 0.273, 5e-3);
    assert!(agreeing >= 3, "{agreeing} of 5 seeds within 1 %: {seeds}");
}

/// `flapopt optimize --seeds 5 --format json ARGS…`: the best PL of the
/// five runs, how many agree with it within 1 %, and the `seeds` object.
fn seeds_run(args: &[&str]) -> (f64, u64, serde_json::Value) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_flapopt"))
        .args(["optimize", "--seeds", "5", "--format", "json"])
        .args(args)
        .output()
        .expect("flapopt runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let seeds = v["seeds"].clone();
    let best = seeds["runs"]
        .as_array()
        .expect("runs")
        .iter()
        .filter_map(|row| row["lift_per_power_n_per_w"].as_f64())
        .fold(f64::NAN, f64::max);
    let agreeing = seeds["agreeing"].as_u64().expect("agreeing");
    (best, agreeing, seeds)
}

#[test]
fn robobee_optimum() {
    assert_vehicle(
        &ROBOBEE_OPTIMUM,
        &VehicleRow {
            total_lift_n: 7.85e-4,
            lift_to_weight: 1.00,
            total_power_w: 2.88e-3,
            specific_power_w_per_kg: 36.0,
            peak_driver_torque_nm: 1.62e-5,
            peak_driver_power_w: 3.36e-3,
            hover_min: None,
            max_floquet_modulus: 0.343,
        },
    );
}

#[test]
fn the_largest_multiplier_depends_on_the_step() {
    // docs/numerics.md, *The multipliers and the step*: the reported largest
    // |μ| at 400, 800 and 1600 steps per cycle (the Nano Hummingbird's
    // refined once to twice the steps: it lies inside the refinement band).
    // The vehicles' 2 % structural damping settles it; the undamped
    // benchmark moves by 0.03.
    let cases = [
        (DEFAULT_OPTIMUM, [0.6501, 0.6168, 0.6335]),
        (ROBOBEE_OPTIMUM, [0.3427, 0.3431, 0.3432]),
        (NANO_OPTIMUM, [0.9656, 0.9711, 0.9727]),
    ];
    for (d, moduli) in cases {
        let (_, _, mut params) = load(&d);
        for (steps, mu) in [400, 800, 1600].into_iter().zip(moduli) {
            params.numerics.steps_per_cycle = steps;
            let r = simulate(&params).expect("simulates");
            assert_eq!(r.stats.steps_per_cycle, steps, "{:?} refined", d.file);
            near(
                &format!("{:?} at {steps} steps: |mu|", d.file),
                r.stability.max_floquet_modulus,
                mu,
                2e-4,
            );
        }
    }
}

#[test]
fn robobee_optimum_is_pitch_driven() {
    // docs/vehicles.md: the wing swings ±15.7° while pitching ±56°; of the
    // mean lift 33 % is translational, 25 % coupling, 42 % added mass.
    let (_, _, params) = load(&ROBOBEE_OPTIMUM);
    let r = simulate(&params).expect("simulates");
    near("phi_w amplitude", r.amplitude_deg.phi_w, 15.7, 5e-3);
    near("alpha amplitude", r.amplitude_deg.alpha, 56.3, 2e-3);
    let c = &r.final_cycle;
    let n = c.lift_n.len() - 1; // the last sample closes the cycle
    let mean = |v: &[f64]| v[..n].iter().sum::<f64>() / n as f64;
    let lift = mean(&c.lift_n);
    for (what, part, share) in [
        ("translational", &c.lift_translational_n, 0.33),
        ("coupling", &c.lift_coupling_n, 0.25),
        ("added mass", &c.lift_added_mass_n, 0.42),
    ] {
        let got = mean(part) / lift;
        assert!((got - share).abs() <= 0.01, "{what}: {got} of the lift");
    }
}

/// docs/optimizers.md: the four-variable benchmark (frequency 15–35 Hz
/// added) with 2 % structural damping (model.md §5.1), where the plate
/// modes that ridge the undamped lift decay. `flapopt optimize --set
/// optimize.variables.frequency_hz.… --set
/// wing.structural_damping_ratio=0.02 --seeds 5` (measured: 4 of 5 seeds
/// within 1 % of the best, PL 0.281807 at 80° and 17.3 Hz; the fifth 1.16 %
/// below) must keep at least 3 of 5 within 1 % and its best within 0.5 %
/// of 0.2818. Which seed misses is the optimizer's path.
#[test]
#[ignore = "slow (a 5-seed optimisation, about half a minute); .ci/run runs it"]
fn damped_four_variable_benchmark_does_not_depend_on_the_seed() {
    let (best, agreeing, seeds) = seeds_run(&[
        "--set",
        "optimize.variables.frequency_hz.min=15",
        "--set",
        "optimize.variables.frequency_hz.max=35",
        "--set",
        "optimize.variables.frequency_hz.scale=linear",
        "--set",
        "wing.structural_damping_ratio=0.02",
    ]);
    near(
        "damped four-variable best PL over 5 seeds",
        best,
        0.2818,
        5e-3,
    );
    assert!(agreeing >= 3, "{agreeing} of 5 seeds within 1 %: {seeds}");
}
