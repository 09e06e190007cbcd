//! The report of a design run: `summary.json`, the text summary, and the
//! writer of the whole output directory.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::format::{qty, sig3, variable_by_key};
use crate::table::history::write_history_csv;
use crate::output::{create_out_dir, to_json, write_text, OutputError, VERSION};
use crate::plot::convergence::write_convergence_png;
use super::vehicle::{vehicle_text, VehicleReport};
use crate::problem::ProblemFile;
use crate::design::{
    BetterStep, Constraint, OnBound, PowerMeasure, RunChoice, Sensitivity, WingDesign,
};
use crate::optimize::{Evaluation, Failure};
use crate::optimize::{Method, OptResult, StopReason};
use crate::simulate::SimResult;

/// One evaluated point, in physical units.
#[derive(Debug, Serialize)]
pub struct PointReport {
    pub index: usize,
    pub variables: BTreeMap<&'static str, f64>,
    /// Mean lift L̄ (absent when the simulation failed).
    pub mean_lift_n: Option<f64>,
    /// Net mean power P̄ (absent when the simulation failed).
    pub mean_power_w: Option<f64>,
    /// PL with the problem's power measure (absent when the simulation failed).
    pub lift_per_power_n_per_w: Option<f64>,
    /// Normalised constraint values g ≥ 0, by name.
    pub constraints: BTreeMap<&'static str, f64>,
    /// Largest normalised violation max(0, −g) (absent when the simulation failed).
    pub violation: Option<f64>,
    pub feasible: bool,
    pub failure: Option<Failure>,
    /// The simulation's cycle means at this point.
    pub result: Option<SimResult>,
}

/// `summary.json` of a design run: `best` is the best feasible point;
/// when none is feasible (`feasible: false`), `least_violation` is the
/// successful point closest to feasibility.
#[derive(Debug, Serialize)]
pub struct OptimizeReport<'a> {
    pub method: Method,
    pub evaluations: usize,
    pub stop_reason: StopReason,
    /// Whether any evaluated point is feasible.
    pub feasible: bool,
    pub feasible_evaluations: usize,
    pub failed_evaluations: usize,
    pub power: PowerMeasure,
    pub constraints: &'a [Constraint],
    pub settings: &'a RunChoice,
    pub best: Option<PointReport>,
    pub least_violation: Option<PointReport>,
    /// Local solves the run made (basins explored).
    pub basins_explored: usize,
    /// The distinct local optima found, best first (the first is `best`).
    pub alternatives: Vec<AlternativeReport>,
    /// Variables of `best` on a bound of the box.
    pub on_bounds: Vec<OnBound>,
    /// Constraints active at `best` (|g| ≤ 1e-3).
    pub active_constraints: Vec<&'static str>,
    /// ΔPL per ±10 % of each variable at `best` (empty until computed, and
    /// where the KKT test stands in for it, [`KKT_REPLACES_PROBES`]).
    pub sensitivity: Vec<Sensitivity>,
    /// How `sensitivity` was obtained.
    pub sensitivity_method: &'static str,
    /// The first-order optimality test at the best design, where the
    /// method made one there (`sqp`, `global`'s gradient polishing): its
    /// residuals and the active constraints' multipliers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kkt: Option<KktReport>,
    /// The steps of `sensitivity` that are feasible and better than `best`:
    /// when any, `best` is no local optimum (the optimizer stopped short).
    pub better_steps: Vec<BetterStep>,
    /// With a `[vehicle]`: what the reported point (best, else least
    /// violation) means for the vehicle; set by the caller, which simulates
    /// that point again for its final cycle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<VehicleReport>,
    /// With `--seeds N`: every seed's answer (this report is the best's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seeds: Option<SeedsReport>,
    pub problem: &'a ProblemFile,
    /// The seed of the run (the default when none was given).
    pub seed: u64,
    /// Worker threads the run used (the results do not depend on them).
    pub threads: usize,
    pub version: &'static str,
}

/// The KKT test of [`crate::optimize::Kkt`] at one evaluated point, with
/// the multipliers named and the lift multiplier as a price.
#[derive(Debug, Serialize)]
pub struct KktReport {
    /// The evaluation tested (the best design's, or one at the same point).
    pub evaluation: usize,
    /// The largest of the three residuals below.
    pub residual: f64,
    /// Projected stationarity of the Lagrangian in the unit box, over 1 + PL.
    pub stationarity: f64,
    /// Largest |λᵢ gᵢ|, over 1 + PL.
    pub complementarity: f64,
    /// Largest violation max(0, −gᵢ).
    pub feasibility: f64,
    /// λᵢ ≥ 0 of the constraints active there (|g| ≤ 1e-3), by name: PL
    /// falls by λᵢ per unit the normalised gᵢ is required to exceed 0.
    pub multipliers: BTreeMap<&'static str, f64>,
    /// dPL/dL_min = −λ_lift / L_min ((N/W) per N of required lift; absent
    /// without an active lift constraint).
    pub price_of_lift_per_n: Option<f64>,
    /// (L_min / PL) dPL/dL_min = −λ_lift / PL: the relative change of PL
    /// per relative change of the lift requirement.
    pub lift_elasticity: Option<f64>,
}

impl KktReport {
    /// The report of `run`'s KKT test, if the method made one at the best
    /// design (the same point to 1e-6 relative in every variable; a test
    /// the method last made elsewhere says nothing about the answer).
    pub fn new(design: &WingDesign, run: &OptResult) -> Option<KktReport> {
        let k = run.kkt.as_ref()?;
        let tested = run.history.get(k.index)?;
        let best = run.best_record()?;
        let same = tested
            .x
            .iter()
            .zip(&best.x)
            .all(|(a, b)| (a - b).abs() <= 1e-6 * b.abs().max(f64::MIN_POSITIVE));
        if !same {
            return None;
        }
        let e = tested.outcome.as_ref().ok()?;
        let active = design.active_constraints(e);
        let multipliers: BTreeMap<&'static str, f64> = design
            .constraints()
            .iter()
            .zip(&k.multipliers)
            .filter(|(c, _)| active.contains(&c.name()))
            .map(|(c, &l)| (c.name(), l))
            .collect();
        // The price of lift needs an active lift constraint; the residuals
        // and multipliers are reported without one.
        let lift = design
            .constraints()
            .iter()
            .find(|c| matches!(c, Constraint::MinLiftN(_)));
        let priced = lift.and_then(|c| multipliers.get(c.name()).map(|&l| (l, c.limit())));
        Some(KktReport {
            evaluation: k.index,
            residual: k.residual(),
            stationarity: k.stationarity,
            complementarity: k.complementarity,
            feasibility: k.feasibility,
            price_of_lift_per_n: priced.map(|(l, limit)| -l / limit),
            lift_elasticity: priced.map(|(l, _)| -l / e.objective),
            multipliers,
        })
    }
}

/// PL within this share of the best counts as the same answer.
pub const SEED_AGREEMENT: f64 = 0.01;

/// The answers of the same optimisation with several seeds (`optimize
/// --seeds N`): whether the reported design depends on the seed.
#[derive(Debug, Serialize)]
pub struct SeedsReport {
    /// One row per seed, in the order run.
    pub runs: Vec<SeedRow>,
    /// The seed whose answer is reported (the highest feasible PL; the
    /// least violation when none is feasible; the first on a tie).
    pub best_seed: u64,
    /// Runs whose feasible PL is within [`SEED_AGREEMENT`] of the best.
    pub agreeing: usize,
    /// That share, [`SEED_AGREEMENT`] (relative).
    pub agreement: f64,
}

/// One seed's answer.
#[derive(Debug, Serialize)]
pub struct SeedRow {
    pub seed: u64,
    pub evaluations: usize,
    pub feasible: bool,
    /// Its best feasible PL (absent when it found no feasible point).
    pub lift_per_power_n_per_w: Option<f64>,
    /// Its best feasible design (the least violation when none is feasible).
    pub variables: BTreeMap<&'static str, f64>,
    /// (PL_best − PL) / PL_best (absent when infeasible).
    pub margin_to_best: Option<f64>,
}

impl SeedsReport {
    /// The report of `runs` (seed, result), one per seed, and the index of
    /// the best of them.
    pub fn new(design: &WingDesign, runs: &[(u64, OptResult)]) -> (Self, usize) {
        let pl = |r: &OptResult| r.best_record().and_then(|b| b.objective());
        let least = |r: &OptResult| {
            r.least_violation
                .and_then(|i| r.history.get(i))
                .map_or(f64::INFINITY, |b| b.violation())
        };
        // Whether run a is better than run b: feasible before infeasible,
        // then by PL, else by least violation.
        let better = |a: &OptResult, b: &OptResult| match (pl(a), pl(b)) {
            (Some(x), Some(y)) => x > y,
            (x, y) if x.is_some() != y.is_some() => x.is_some(),
            _ => least(a) < least(b),
        };
        let mut best = 0;
        for k in 1..runs.len() {
            if better(&runs[k].1, &runs[best].1) {
                best = k;
            }
        }
        let top = runs.get(best).and_then(|(_, r)| pl(r));
        let rows: Vec<SeedRow> = runs
            .iter()
            .map(|(seed, r)| {
                let shown = r.best.or(r.least_violation).and_then(|i| r.history.get(i));
                let value = pl(r);
                SeedRow {
                    seed: *seed,
                    evaluations: r.evaluations,
                    feasible: value.is_some(),
                    lift_per_power_n_per_w: value,
                    variables: shown
                        .map(|rec| physical_variables(design, &rec.x))
                        .unwrap_or_default(),
                    margin_to_best: value.zip(top).map(|(v, t)| (t - v) / t.abs()),
                }
            })
            .collect();
        let agreeing = rows
            .iter()
            .filter(|r| r.margin_to_best.is_some_and(|m| m <= SEED_AGREEMENT))
            .count();
        let report = SeedsReport {
            best_seed: runs.get(best).map_or(0, |(s, _)| *s),
            agreeing,
            agreement: SEED_AGREEMENT,
            runs: rows,
        };
        (report, best)
    }
}

/// The text lines of a [`SeedsReport`].
fn seeds_text(t: &mut String, s: &SeedsReport) {
    let _ = writeln!(
        t,
        "  seeds: {} of {} runs end within {} % of the best PL (seed {} reported)",
        s.agreeing,
        s.runs.len(),
        100.0 * s.agreement,
        s.best_seed
    );
    for r in &s.runs {
        let value = match (r.lift_per_power_n_per_w, r.margin_to_best) {
            (Some(pl), Some(m)) => format!("PL = {pl:.6} N/W ({:.2} % below the best)", 100.0 * m),
            _ => "no feasible point; least violation".to_string(),
        };
        let _ = writeln!(
            t,
            "    seed {}: {value}, {} evaluations: {}",
            r.seed,
            r.evaluations,
            variables_text(&r.variables)
        );
    }
}

/// One distinct local optimum.
#[derive(Debug, Serialize)]
pub struct AlternativeReport {
    #[serde(flatten)]
    pub point: PointReport,
    /// (PL_best − PL) / PL_best.
    pub margin_to_best: f64,
}

/// How [`OptimizeReport::sensitivity`] is computed.
pub const SENSITIVITY_METHOD: &str =
    "2 extra simulations per variable at 1.1 v and 0.9 v (others fixed), not counted in the budget";

/// What [`OptimizeReport::sensitivity_method`] says when the KKT test
/// stands in for the ±10 % probes ([`KKT_REPLACES_PROBES`]).
pub const SENSITIVITY_BY_KKT: &str =
    "the KKT test at the best design (converged, smooth active constraints only); no probes";

/// A KKT residual at the best design at most this, with only smooth
/// constraints active (lift, mean power) and the net mean power in PL,
/// replaces the ±10 % probes as the sensitivity study: the multipliers
/// price the active constraints and the gradient says no small step
/// helps. Elsewhere (an unconverged or missing test, a peak, an amplitude
/// or the stability verdict active, or P̄₊ in PL) the probes are made.
pub const KKT_REPLACES_PROBES: f64 = 1e-5;

/// Active constraints whose gradient is smooth (the others are peaks,
/// amplitudes or the Floquet verdict).
const SMOOTH_CONSTRAINTS: [&str; 2] = ["min_lift_n", "max_power_w"];

/// The design variables at normalised `x`, by key, in physical units.
fn physical_variables(design: &WingDesign, x: &[f64]) -> BTreeMap<&'static str, f64> {
    design
        .variables()
        .iter()
        .map(|(v, _)| v.key())
        .zip(design.to_physical(x))
        .collect()
}

/// `key = value, …` with four significant digits (alternatives, seeds).
fn variables_text(vars: &BTreeMap<&'static str, f64>) -> String {
    let parts: Vec<String> = vars.iter().map(|(k, v)| format!("{k} = {v:.4e}")).collect();
    parts.join(", ")
}

/// The report of entry `index` of `run`, if it exists.
pub fn point_report(design: &WingDesign, run: &OptResult, index: usize) -> Option<PointReport> {
    let rec = run.history.get(index)?;
    let eval = rec.outcome.as_ref().ok();
    let result = design.result_at(&rec.x);
    Some(PointReport {
        index,
        variables: physical_variables(design, &rec.x),
        mean_lift_n: result.as_ref().map(|r| r.mean_lift_n),
        mean_power_w: result.as_ref().map(|r| r.mean_power_w),
        lift_per_power_n_per_w: eval.map(|e| e.objective),
        constraints: design
            .constraints()
            .iter()
            .map(Constraint::name)
            .zip(eval.map(|e| e.constraints.clone()).unwrap_or_default())
            .collect(),
        violation: eval.map(Evaluation::violation),
        feasible: rec.is_feasible(),
        failure: rec.outcome.as_ref().err().cloned(),
        result,
    })
}

impl<'a> OptimizeReport<'a> {
    pub fn new(
        design: &WingDesign,
        run: &'a OptResult,
        settings: &'a RunChoice,
        problem: &'a ProblemFile,
        constraints: &'a [Constraint],
    ) -> Self {
        let best_eval = run.best_record().and_then(|r| r.outcome.as_ref().ok());
        OptimizeReport {
            basins_explored: run.basins_explored,
            alternatives: run
                .alternatives
                .iter()
                .filter_map(|a| {
                    point_report(design, run, a.index).map(|point| AlternativeReport {
                        point,
                        margin_to_best: a.margin,
                    })
                })
                .collect(),
            on_bounds: run
                .best_record()
                .map(|r| design.on_bounds(&r.x))
                .unwrap_or_default(),
            active_constraints: best_eval
                .map(|e| design.active_constraints(e))
                .unwrap_or_default(),
            sensitivity: Vec::new(),
            sensitivity_method: SENSITIVITY_METHOD,
            kkt: KktReport::new(design, run),
            better_steps: Vec::new(),
            method: run.method,
            evaluations: run.evaluations,
            stop_reason: run.stop_reason,
            feasible: run.best.is_some(),
            feasible_evaluations: run.feasible_count(),
            failed_evaluations: run.failed_count(),
            power: design.power(),
            constraints,
            settings,
            best: run.best.and_then(|i| point_report(design, run, i)),
            least_violation: run
                .least_violation
                .and_then(|i| point_report(design, run, i)),
            vehicle: None,
            seeds: None,
            problem,
            seed: settings
                .seed
                .unwrap_or_else(|| crate::optimize::Settings::default().seed),
            threads: rayon::current_num_threads(),
            version: VERSION,
        }
    }
}

impl OptimizeReport<'_> {
    /// Whether the KKT test stands in for the probes ([`KKT_REPLACES_PROBES`]).
    fn kkt_replaces_probes(&self, design: &WingDesign) -> bool {
        self.kkt
            .as_ref()
            .is_some_and(|k| k.residual <= KKT_REPLACES_PROBES)
            && design.power() == PowerMeasure::Net
            && self
                .active_constraints
                .iter()
                .all(|c| SMOOTH_CONSTRAINTS.contains(c))
    }

    /// Adds the sensitivity study at the best point (2n simulations),
    /// unless the KKT test stands in for it ([`KKT_REPLACES_PROBES`]).
    pub fn with_sensitivity(mut self, design: &WingDesign, run: &OptResult) -> Self {
        if self.kkt_replaces_probes(design) {
            self.sensitivity_method = SENSITIVITY_BY_KKT;
            return self;
        }
        if let Some((r, pl)) = run
            .best_record()
            .and_then(|r| r.objective().map(|pl| (r, pl)))
        {
            self.sensitivity = design.sensitivity(&r.x, pl);
            self.better_steps = self
                .sensitivity
                .iter()
                .flat_map(Sensitivity::better_steps)
                .collect();
        }
        self
    }
}

/// The human summary of a design run.
pub fn optimize_text(origin: &str, report: &OptimizeReport<'_>) -> String {
    let mut t = String::new();
    // Writing into a String cannot fail.
    let _ = writeln!(t, "flapopt {VERSION} optimize: {origin}");
    let _ = writeln!(
        t,
        "  {} evaluations with {} ({} feasible, {} failed); stopped: {}",
        report.evaluations,
        report.method,
        report.feasible_evaluations,
        report.failed_evaluations,
        report.stop_reason
    );
    let constraints: Vec<String> = report
        .constraints
        .iter()
        .map(|c| format!("{} = {}", c.name(), constraint_limit(c)))
        .collect();
    let _ = writeln!(t, "  constraints: {}", constraints.join(", "));
    let point = |t: &mut String, label: &str, p: &PointReport| {
        let vars: Vec<String> = p
            .variables
            .iter()
            .map(|(k, v)| variable_by_key(k, *v))
            .collect();
        let _ = writeln!(t, "  {label} (evaluation {}): {}", p.index, vars.join(", "));
        if let Some(r) = &p.result {
            let _ = writeln!(
                t,
                "    L̄ {}, P̄ {}, P̄₊ {}, PL {}; orbit {} (largest Floquet |μ| {:.3}{})",
                qty(r.mean_lift_n, "N"),
                qty(r.mean_power_w, "W"),
                qty(r.mean_positive_power_w, "W"),
                qty(p.lift_per_power_n_per_w.unwrap_or(f64::NAN), "N/W"),
                r.stability.verdict(),
                r.stability.max_floquet_modulus,
                super::simulate::modulus_error_text(&r.stability)
            );
        }
        if let (false, Some(v)) = (p.feasible, p.violation) {
            let g: Vec<String> = p
                .constraints
                .iter()
                .map(|(k, g)| format!("g_{k} = {}", sig3(*g)))
                .collect();
            let _ = writeln!(t, "    violation {} ({})", sig3(v), g.join(", "));
        }
        if let Some(f) = &p.failure {
            let _ = writeln!(t, "    failed: {f}");
        }
    };
    match (&report.best, &report.least_violation) {
        (Some(b), _) => point(&mut t, "best feasible", b),
        (None, Some(l)) => {
            let _ = writeln!(t, "  no feasible point found");
            point(&mut t, "least violation", l);
        }
        (None, None) => {
            let _ = writeln!(t, "  no feasible point found");
        }
    }
    analysis_text(&mut t, report);
    if let Some(s) = &report.seeds {
        seeds_text(&mut t, s);
    }
    if let Some(v) = &report.vehicle {
        t.push_str(&vehicle_text(v));
    }
    t
}

/// A constraint's limit with its unit (from the key's suffix).
fn constraint_limit(c: &Constraint) -> String {
    let name = c.name();
    let unit = [("_nm", "N·m"), ("_n", "N"), ("_w", "W"), ("_deg", "°")]
        .into_iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map_or("", |(_, u)| u);
    if matches!(c, Constraint::MaxFloquetModulus(_)) {
        "true".to_string()
    } else if unit == "°" {
        format!("{}°", sig3(c.limit()))
    } else {
        qty(c.limit(), unit)
    }
}

/// The KKT residuals, the multipliers and the price of lift.
fn kkt_text(t: &mut String, k: &KktReport) {
    let _ = writeln!(
        t,
        "  KKT at evaluation {}: residual {:.1e} (stationarity {:.1e}, complementarity {:.1e}, feasibility {:.1e})",
        k.evaluation, k.residual, k.stationarity, k.complementarity, k.feasibility
    );
    if !k.multipliers.is_empty() {
        let m: Vec<String> = k
            .multipliers
            .iter()
            .map(|(name, l)| format!("{name} {}", sig3(*l)))
            .collect();
        let _ = writeln!(t, "    multipliers: {}", m.join(", "));
    }
    if let (Some(p), Some(e)) = (k.price_of_lift_per_n, k.lift_elasticity) {
        let _ = writeln!(
            t,
            "    price of lift dPL/dL_min = {} (N/W)/N: {} % PL per +1 % of required lift",
            sig3(p),
            sig3(e)
        );
    }
}

/// Alternatives, bounds, active constraints and sensitivities.
fn analysis_text(t: &mut String, report: &OptimizeReport<'_>) {
    let _ = writeln!(
        t,
        "  basins explored: {}; distinct local optima: {}",
        report.basins_explored,
        report.alternatives.len()
    );
    for (k, a) in report.alternatives.iter().enumerate().skip(1) {
        let _ = writeln!(
            t,
            "    alternative {k}: PL = {:.6} N/W ({:.2} % below the best): {}",
            a.point.lift_per_power_n_per_w.unwrap_or(f64::NAN),
            100.0 * a.margin_to_best,
            variables_text(&a.point.variables)
        );
    }
    if report.best.is_none() {
        return;
    }
    if report.active_constraints.is_empty() {
        let _ = writeln!(t, "  active constraints: none");
    } else {
        let _ = writeln!(
            t,
            "  active constraints: {}",
            report.active_constraints.join(", ")
        );
    }
    for b in &report.on_bounds {
        let _ = writeln!(
            t,
            "  on a bound: {} = {:e} ({}): {}",
            b.variable, b.value, b.side, b.suggestion
        );
    }
    if let Some(k) = &report.kkt {
        kkt_text(t, k);
    }
    if report.sensitivity_method == SENSITIVITY_BY_KKT {
        let _ = writeln!(t, "  sensitivity: {}", report.sensitivity_method);
    }
    if !report.sensitivity.is_empty() {
        let _ = writeln!(
            t,
            "  sensitivity (ΔPL in N/W for +10 % / −10 %; {}):",
            report.sensitivity_method
        );
        let fmt = |d: Option<f64>, g: Option<f64>| match (d, g) {
            (Some(d), Some(g)) if g < 0.0 => format!("{d:+.5} (infeasible, g = {g:.3})"),
            (Some(d), Some(_)) => format!("{d:+.5}"),
            // Not simulated: the step would leave the box (`sensitivity`).
            (Some(_), None) => "0 (on the bound)".to_string(),
            (None, _) => "failed".to_string(),
        };
        for s in &report.sensitivity {
            let _ = writeln!(
                t,
                "    {}: {} / {}",
                s.variable,
                fmt(s.delta_pl_up, s.min_constraint_up),
                fmt(s.delta_pl_down, s.min_constraint_down)
            );
        }
    }
    if !report.better_steps.is_empty() {
        let steps: Vec<String> = report
            .better_steps
            .iter()
            .map(|b| format!("{} × {} ({:+.5})", b.variable, b.factor, b.delta_pl))
            .collect();
        let _ = writeln!(
            t,
            "  not a local optimum: {} keep every constraint and raise PL; \
             the optimizer stopped short (raise --budget, or --method global)",
            steps.join(", ")
        );
    }
}

/// Write `summary.json`, `history.csv` and `convergence.png` into `dir`.
pub fn write_optimize_outputs(
    dir: &Path,
    design: &WingDesign,
    run: &OptResult,
    report: &OptimizeReport<'_>,
) -> Result<Vec<PathBuf>, OutputError> {
    create_out_dir(dir)?;
    let summary = dir.join("summary.json");
    write_text(&summary, &to_json(report)?)?;
    let history = dir.join("history.csv");
    write_history_csv(&history, design, run)?;
    let plot = dir.join("convergence.png");
    write_convergence_png(&plot, run)?;
    Ok(vec![summary, history, plot])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::fixtures::tests::sample_run;
    use crate::problem::HAWKMOTH_BENCHMARK;

    #[test]
    fn writes_the_output_directory() {
        let problem = ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "t", &[]).unwrap();
        let design = problem.design(None).unwrap();
        let run = sample_run();
        let settings = RunChoice::default();
        let report = OptimizeReport::new(&design, &run, &settings, &problem, design.constraints());
        let dir = std::env::temp_dir().join(format!("flapopt-optout-{}", std::process::id()));
        let files = write_optimize_outputs(&dir, &design, &run, &report).unwrap();
        assert_eq!(files.len(), 3);

        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&files[0]).unwrap()).unwrap();
        assert_eq!(summary["best"]["index"], 5);
        assert_eq!(summary["best"]["variables"]["amplitude_deg"], 55.0);
        assert_eq!(summary["feasible_evaluations"], 5);
        assert_eq!(summary["constraints"][0]["kind"], "min_lift_n");
        assert_eq!(summary["problem"]["optimize"]["budget"], 100);
        assert_eq!(summary["version"], VERSION);

        let csv = std::fs::read_to_string(&files[1]).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "index,k_alpha_nm_per_rad,k_phi_nm_per_rad,amplitude_deg,mean_lift_n,mean_power_w,\
             mean_positive_power_w,lift_per_power_n_per_w,stable,max_floquet_modulus,max_floquet_modulus_error,verdict_resolved,g_min_lift_n,feasible,failure"
        );
        assert_eq!(lines.len(), 9);
        assert!(lines[1].starts_with("0,0.0001,0.3"), "{}", lines[1]);
        assert!(lines[5].ends_with(",false,\"Newton-Raphson failed at cycle 3, step 17\""));

        let text = optimize_text("t", &report);
        assert!(text.contains("best feasible (evaluation 5)"), "{text}");
        assert!(summary.get("kkt").is_none(), "no KKT test without sqp");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A filed KKT test at a point with the lift constraint active: the
    /// multiplier λ gives dPL/dL_min = −λ/L_min and the elasticity −λ/PL.
    #[test]
    fn kkt_report_prices_lift() {
        let problem = ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "t", &[]).unwrap();
        let design = problem.design(None).unwrap();
        let mut run = sample_run();
        let index = 5;
        if let Ok(e) = run.history[index].outcome.as_mut() {
            e.constraints[0] = 0.0;
        }
        let pl = run.history[index].objective().unwrap();
        run.kkt = Some(crate::optimize::Kkt {
            index,
            stationarity: 2e-7,
            complementarity: 0.0,
            feasibility: 0.0,
            multipliers: vec![0.0134],
        });
        let k = KktReport::new(&design, &run).unwrap();
        assert_eq!(k.residual, 2e-7);
        assert_eq!(k.multipliers["min_lift_n"], 0.0134);
        assert!((k.price_of_lift_per_n.unwrap() + 0.0134 / 0.02).abs() < 1e-12);
        assert!((k.lift_elasticity.unwrap() + 0.0134 / pl).abs() < 1e-12);
        let mut t = String::new();
        kkt_text(&mut t, &k);
        assert!(t.contains("KKT at evaluation 5: residual 2.0e-7"), "{t}");
        assert!(t.contains("price of lift dPL/dL_min = -0.670 (N/W)/N"), "{t}");
        // A test at another point than the best is not the answer's.
        let best = run.best_record().unwrap().x.clone();
        let other = run.history.iter().position(|r| r.x != best).unwrap();
        run.kkt.as_mut().unwrap().index = other;
        assert!(KktReport::new(&design, &run).is_none());
    }

    /// The KKT test replaces the ±10 % probes only when it converged at the
    /// best design with smooth constraints active and net power in PL.
    #[test]
    fn a_converged_kkt_test_replaces_the_probes() {
        let problem = ProblemFile::from_toml(HAWKMOTH_BENCHMARK, "t", &[]).unwrap();
        let design = problem.design(None).unwrap();
        let run = sample_run();
        let settings = RunChoice::default();
        let mut report =
            OptimizeReport::new(&design, &run, &settings, &problem, design.constraints());
        let kkt = |residual| KktReport {
            evaluation: 0,
            residual,
            stationarity: residual,
            complementarity: 0.0,
            feasibility: 0.0,
            multipliers: BTreeMap::new(),
            price_of_lift_per_n: None,
            lift_elasticity: None,
        };
        report.active_constraints = vec!["min_lift_n"];
        report.kkt = Some(kkt(2e-7));
        assert!(report.kkt_replaces_probes(&design));
        report.active_constraints = vec!["min_lift_n", "max_driver_torque_nm"];
        assert!(!report.kkt_replaces_probes(&design), "a peak is active");
        report.active_constraints = vec!["min_lift_n"];
        report.kkt = Some(kkt(1e-3));
        assert!(!report.kkt_replaces_probes(&design), "not converged");
        report.kkt = None;
        assert!(!report.kkt_replaces_probes(&design), "no test");
        let report = report.with_sensitivity(&design, &run);
        assert_eq!(report.sensitivity_method, SENSITIVITY_METHOD);
    }
}
