//! Reproduction of the published cases of docs/model.md §6 ("Effect of thoracic
//! muscle on dynamic performance of flexible flapping wings of insects").
//!
//! `cargo run --release --example reproduce` runs the hawkmoth benchmark with
//! the printed parameters and with the reading of the shipped problem file
//! (rigid and compliant thorax each), sweeps E and k_φ, runs the beetle
//! validation case, derives the estimates that decide the readings of the two
//! doubtful printed values, prints the whole report as markdown and writes it
//! to `docs/reproduction.md`. The explanatory text lives here, next to the
//! numbers it quotes, so the document and the program cannot drift: each
//! section of the document is one method of `Report`, and `main` joins them.
//!
//! The cases run in parallel on two threads (the machine is shared).

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::time::Instant;

use rayon::prelude::*;

use flapopt::integrate::cycle;
use flapopt::integrate::newmark::Newmark;
use flapopt::params::{Params, SpanRule, ThoraxModel};
use flapopt::physics::model::Model;
use flapopt::physics::{dof, DofVec};
use flapopt::simulate::{half_range_deg, mean, SimError, SimResult, TimeSeries};
use flapopt::test_models::{beetle, hawkmoth};

/// Printed values of docs/model.md §6 that the shipped files read differently.
const PRINTED_HAWKMOTH_E_PA: f64 = 1e6;
const PRINTED_K_PHI: f64 = 3e-4;

/// Reported hawkmoth results: (rigid "ignoring TM", compliant "considering TM").
const REPORTED_LIFT_N: (f64, f64) = (0.027, 0.022);
const REPORTED_POWER_W: (f64, f64) = (0.090, 0.078);
/// Reported compliant/rigid ratios of L̄ and P̄, and the reported PL = L̄/P̄.
const REPORTED_LIFT_RATIO: f64 = REPORTED_LIFT_N.1 / REPORTED_LIFT_N.0;
const REPORTED_POWER_RATIO: f64 = REPORTED_POWER_W.1 / REPORTED_POWER_W.0;
const REPORTED_PL: (f64, f64) = (
    REPORTED_LIFT_N.0 / REPORTED_POWER_W.0,
    REPORTED_LIFT_N.1 / REPORTED_POWER_W.1,
);
/// Reported tip bending peak with TM (degrees).
const REPORTED_TIP_BEND_DEG: f64 = 2.0;

/// A bending peak within this fraction of a cycle of a wing stroke reversal
/// counts as "near stroke reversal".
const NEAR_REVERSAL: f64 = 0.08;

/// A compliant case "lags slightly" when φ_w lags φ by less than this (deg).
const SLIGHT_LAG_DEG: f64 = 15.0;

/// Cycles of plain marching used to describe a case without a periodic state.
const DIAGNOSTIC_CYCLES: usize = 200;

/// k_φ values of the sweeps (N·m/rad); the rigid thorax is added at the end.
const K_SWEEP: [f64; 20] = [
    3e-4, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 7e-3, 1e-2, 1.2e-2, 1.5e-2, 1.75e-2, 2e-2, 2.5e-2, 3e-2,
    4e-2, 5e-2, 7e-2, 1e-1, 3e-1, 1.0,
];
/// E values of the sweep (Pa), rigid thorax.
const E_SWEEP: [f64; 7] = [1e6, 1e7, 3e7, 1e8, 3e8, 1e9, 3e9];

// ---------------------------------------------------------------- cases

#[derive(Clone, Copy)]
enum Thorax {
    Rigid,
    Compliant(f64),
}

/// One simulation to run.
#[derive(Clone)]
struct Case {
    params: Params,
}

impl Case {
    fn new(base: &Params, e: Option<f64>, thorax: Thorax) -> Case {
        let mut p = base.clone();
        if let Some(e) = e {
            p.wing.youngs_modulus_pa = e;
        }
        match thorax {
            Thorax::Rigid => p.thorax.model = ThoraxModel::Rigid,
            Thorax::Compliant(k) => {
                p.thorax.model = ThoraxModel::Compliant;
                p.thorax.k_phi_nm_per_rad = k;
            }
        }
        Case { params: p }
    }

    fn with_numerics(mut self, steps: usize, strips: usize) -> Case {
        self.params.numerics.steps_per_cycle = steps;
        self.params.numerics.strips = strips;
        self
    }

    fn is_rigid(&self) -> bool {
        self.params.thorax.model == ThoraxModel::Rigid
    }

    fn k(&self) -> f64 {
        self.params.thorax.k_phi_nm_per_rad
    }

    fn thorax(&self) -> String {
        if self.is_rigid() {
            "rigid".into()
        } else {
            format!("k_φ = {}", sci(self.k()))
        }
    }

    fn e(&self) -> String {
        pa(self.params.wing.youngs_modulus_pa)
    }
}

/// Derived quantities of a successful run.
#[derive(Clone, Debug)]
struct Metrics {
    lift: f64,
    power: f64,
    power_pos: f64,
    aero: f64,
    pl: f64,
    phi_w: f64,
    alpha: f64,
    twist: f64,
    bend: f64,
    lag: f64,
    /// First-harmonic phase lag of α behind the driver φ (degrees).
    alpha_lag: f64,
    /// Amplitude of the third harmonic of φ_w (degrees).
    phi_w_h3: f64,
    /// Largest |ζ2| over the final cycle (degrees).
    bend_peak: f64,
    /// Signed offset (fraction of a cycle) of that peak from the nearest
    /// wing stroke reversal (extreme of φ_w); > 0 after the reversal.
    bend_peak_offset: f64,
    /// Mean |ζ2| at the two stroke reversals (degrees).
    bend_at_reversal: f64,
    /// Geometric angle of attack 90° − |α| at mid-stroke (φ_w = 0), degrees.
    midstroke_aoa: f64,
    /// Mean lift parts: translational, rotational, coupling, added mass.
    lift_parts: [f64; 4],
    steps_per_cycle: usize,
    cycles: usize,
}

/// What a failed case did when marched plainly, cycle after cycle.
#[derive(Clone, Debug)]
struct Diagnostic {
    cycles: usize,
    /// Cycle-start mismatch of the last marched cycle (scaled as the solver's).
    mismatch: f64,
    /// Largest |ζ2| and |η2| (degrees) over the last cycle.
    bend_max: f64,
    twist_max: f64,
    /// Half ranges of φ_w and α over the last cycle (degrees).
    phi_w: f64,
    alpha: f64,
    lift: f64,
    power: f64,
    /// Why the plain march stopped early, if it did.
    failed: Option<String>,
    /// The periodicity tolerance of the case.
    tol: f64,
}

#[derive(Clone)]
struct Run {
    case: Case,
    outcome: Result<Metrics, SimError>,
    diagnostic: Option<Diagnostic>,
}

impl Run {
    fn ok(&self) -> Option<&Metrics> {
        self.outcome.as_ref().ok()
    }

    /// `f` of the metrics, NaN if the run failed.
    fn get(&self, f: impl Fn(&Metrics) -> f64) -> f64 {
        self.ok().map_or(f64::NAN, f)
    }
}

/// The compliant runs of `runs` that succeeded, with their metrics.
fn compliant_ok(runs: &[Run]) -> impl Iterator<Item = (&Run, &Metrics)> {
    runs.iter()
        .filter(|r| !r.case.is_rigid())
        .filter_map(|r| r.ok().map(|m| (r, m)))
}

// ---------------------------------------------------------------- formatting

fn sci(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let e = x.abs().log10().floor() as i32;
    let m = x / 10f64.powi(e);
    let m = trim(m);
    if m == "1" {
        format!("1e{e}")
    } else {
        format!("{m}e{e}")
    }
}

fn pa(e: f64) -> String {
    if e >= 1e9 {
        format!("{} GPa", trim(e / 1e9))
    } else {
        format!("{} MPa", trim(e / 1e6))
    }
}

/// A modulus to three significant figures.
fn pa3(e: f64) -> String {
    let (v, unit) = if e >= 1e9 {
        (e / 1e9, "GPa")
    } else {
        (e / 1e6, "MPa")
    };
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$} {unit}")
}

fn trim(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn pct(x: f64) -> String {
    format!("{:+.0} %", 100.0 * (x - 1.0))
}

// ---------------------------------------------------------------- analysis

fn abs_max_deg(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs())).to_degrees()
}

/// Complex coefficient (re, im) of harmonic `n` of a periodic series, scaled
/// so that its modulus is that harmonic's amplitude.
fn harmonic(t: &[f64], x: &[f64], frequency: f64, n: f64) -> (f64, f64) {
    let w = 2.0 * PI * frequency * n;
    let (re, im) = t.iter().zip(x).fold((0.0, 0.0), |(re, im), (&t, &x)| {
        (re + x * (w * t).cos(), im - x * (w * t).sin())
    });
    let s = 2.0 / x.len() as f64;
    (re * s, im * s)
}

fn phase(t: &[f64], x: &[f64], frequency: f64) -> f64 {
    let (re, im) = harmonic(t, x, frequency, 1.0);
    im.atan2(re)
}

fn wrap_deg(x: f64) -> f64 {
    (x + 180.0).rem_euclid(360.0) - 180.0
}

fn argmax(x: &[f64], f: impl Fn(f64) -> f64) -> usize {
    (0..x.len())
        .max_by(|&a, &b| f(x[a]).total_cmp(&f(x[b])))
        .unwrap_or(0)
}

/// Signed circular offset of sample `k` from the nearest of `refs`, as a
/// fraction of the cycle of `n` samples.
fn offset_from(k: usize, refs: &[usize], n: usize) -> f64 {
    refs.iter()
        .map(|&r| {
            let d = (k as f64 - r as f64) / n as f64;
            d - d.round()
        })
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(f64::NAN)
}

fn metrics(r: &SimResult, frequency: f64) -> Metrics {
    let s: &TimeSeries = &r.final_cycle;
    let n = s.t_s.len();
    let alpha_lag = wrap_deg(
        (phase(&s.t_s, &s.phi, frequency) - phase(&s.t_s, &s.alpha, frequency)).to_degrees(),
    );
    let (re3, im3) = harmonic(&s.t_s, &s.phi_w, frequency, 3.0);
    let reversals = [argmax(&s.phi_w, |v| v), argmax(&s.phi_w, |v| -v)];
    let k_peak = argmax(&s.tip_bending, f64::abs);
    let bend_at_reversal = reversals
        .iter()
        .map(|&k| s.tip_bending[k].abs().to_degrees())
        .sum::<f64>()
        / 2.0;
    // Mid-stroke: the sample of smallest |φ_w| while the wing moves fastest.
    let k_mid = argmax(&s.phi_w, |v| -v.abs());
    Metrics {
        lift: r.mean_lift_n,
        power: r.mean_power_w,
        power_pos: r.mean_positive_power_w,
        aero: r.mean_aero_dissipation_w,
        pl: r.lift_per_power_n_per_w,
        phi_w: r.amplitude_deg.phi_w,
        alpha: r.amplitude_deg.alpha,
        twist: r.amplitude_deg.tip_twist,
        bend: r.amplitude_deg.tip_bending,
        lag: r.phase_lag_deg,
        alpha_lag,
        phi_w_h3: re3.hypot(im3).to_degrees(),
        bend_peak: s.tip_bending[k_peak].abs().to_degrees(),
        bend_peak_offset: offset_from(k_peak, &reversals, n),
        bend_at_reversal,
        midstroke_aoa: 90.0 - s.alpha[k_mid].abs().to_degrees(),
        lift_parts: [
            mean(&s.lift_translational_n),
            mean(&s.lift_rotational_n),
            mean(&s.lift_coupling_n),
            mean(&s.lift_added_mass_n),
        ],
        steps_per_cycle: r.stats.steps_per_cycle,
        cycles: r.stats.cycles,
    }
}

/// March `cycles` plain cycles from rest (no periodic acceleration) and
/// describe the last one: what the wing does when no periodic state is found.
fn diagnose(p: &Params, cycles: usize) -> Diagnostic {
    let nan = f64::NAN;
    let mut d = Diagnostic {
        cycles: 0,
        mismatch: nan,
        bend_max: nan,
        twist_max: nan,
        phi_w: nan,
        alpha: nan,
        lift: nan,
        power: nan,
        failed: None,
        tol: p.numerics.periodic_tol,
    };
    let model = match Model::new(p) {
        Ok(m) => m,
        Err(e) => {
            d.failed = Some(e.to_string());
            return d;
        }
    };
    let period = model.drive.period();
    let rate = 2.0 * PI / period;
    let steps = p.numerics.steps_per_cycle;
    let nm = Newmark::new(period, steps, rate * rate, model.geom.span);
    let mut stats = Default::default();
    let (mut w, mut wd) = (DofVec::zeros(), DofVec::zeros());
    model.prescribe(&model.driver(0.0), &mut w, &mut wd, &mut DofVec::zeros());
    let scaled = |w: &DofVec, wd: &DofVec, i: usize| {
        let s = if i == dof::U { model.geom.span } else { 1.0 };
        (w[i] / s, wd[i] / (s * rate))
    };
    for c in 1..=cycles {
        match cycle::run(
            &model,
            &nm,
            steps,
            (&w, &wd),
            cycle::Options::plain(),
            &mut stats,
        ) {
            Ok(cy) => {
                d.mismatch = (0..w.len())
                    .map(|i| {
                        let (a, ad) = scaled(&w, &wd, i);
                        let (b, bd) = scaled(&cy.end.w, &cy.end.wd, i);
                        (a - b).abs().max((ad - bd).abs())
                    })
                    .fold(0.0, f64::max);
                w = cy.end.w;
                wd = cy.end.wd;
                let s = &cy.series;
                d.cycles = c;
                d.bend_max = abs_max_deg(&s.tip_bending);
                d.twist_max = abs_max_deg(&s.tip_twist);
                d.phi_w = half_range_deg(&s.phi_w);
                d.alpha = half_range_deg(&s.alpha);
                d.lift = mean(&s.lift_n);
                d.power = mean(&s.power_w);
            }
            Err(e) => {
                d.failed = Some(format!(
                    "the plain march itself failed at cycle {c}, step {}",
                    e.step
                ));
                break;
            }
        }
    }
    d
}

fn run_all(cases: &[Case]) -> Vec<Run> {
    cases
        .par_iter()
        .map(|c| {
            let f = c.params.drive.frequency_hz;
            // The published cases are reproduced even where a result fails
            // a self-check (the beetle bends 36°, beyond the plate model's
            // 15°); such results carry their `suspect` checks.
            let mut params = c.params.clone();
            params.numerics.allow_suspect = true;
            let outcome = flapopt::simulate(&params).map(|r| metrics(&r, f));
            let diagnostic = outcome
                .is_err()
                .then(|| diagnose(&c.params, DIAGNOSTIC_CYCLES));
            Run {
                case: c.clone(),
                outcome,
                diagnostic,
            }
        })
        .collect()
}

// ---------------------------------------------------------------- estimates

/// Flapping-axis inertia of the wing at rest: structural (mass matrix) and
/// with the added mass of the plate normal to the stroke (docs/model.md §4).
#[derive(Clone, Copy)]
struct Inertia {
    structural: f64,
    with_added_mass: f64,
    omega: f64,
}

impl Inertia {
    fn of(p: &Params) -> Inertia {
        let model = Model::new(p).expect("valid parameters");
        let z = DofVec::zeros();
        Inertia {
            structural: model.mass_matrix(&z)[(dof::PHI_W, dof::PHI_W)],
            with_added_mass: model.acceleration_jacobian(&z, &z)[(dof::PHI_W, dof::PHI_W)],
            omega: 2.0 * PI * p.drive.frequency_hz,
        }
    }

    /// I·(nω)² for the structural inertia and with added mass.
    fn stiffness(&self, n: f64) -> (f64, f64) {
        let w2 = (n * self.omega).powi(2);
        (self.structural * w2, self.with_added_mass * w2)
    }

    /// Natural frequency of φ_w on a spring k, in units of the drive
    /// frequency (with added mass, structural only).
    fn frequency_ratio(&self, k: f64) -> (f64, f64) {
        (
            (k / self.with_added_mass).sqrt() / self.omega,
            (k / self.structural).sqrt() / self.omega,
        )
    }

    /// k_φ = I (2π n f)² for the odd harmonics n ≤ 7, with I_a and I.
    fn resonances(&self) -> String {
        [1.0, 3.0, 5.0, 7.0]
            .iter()
            .map(|&n| {
                let (s, a) = self.stiffness(n);
                format!("n = {n}: {a:.1e}–{s:.1e}")
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// Static cantilever estimate of the tip bending angle under the peak
/// inertial load plus the mean lift per span.
struct BendEstimate {
    q_inertial: f64,
    q_aero: f64,
    rigidity: f64,
    tip_deflection: f64,
    tip_angle: f64,
    /// E that makes the estimated tip angle equal to the target.
    e_for_target: f64,
    /// First bending frequency of the cantilever plate over the drive
    /// frequency, (1.875²/2π) √(D/(ρ_w h R⁴)) / f.
    bending_frequency_ratio: f64,
}

fn bend_estimate(p: &Params, e: f64, lift: f64, target_deg: f64) -> BendEstimate {
    let w = &p.wing;
    let omega = 2.0 * PI * p.drive.frequency_hz;
    let phi_m = p.drive.amplitude_deg.to_radians();
    // Tip-region acceleration r·(2πf)²·φ_m at r = r_0 + R.
    let r = w.root_offset_m + w.span_m;
    let q_inertial = w.density_kg_m3 * w.thickness_m * w.chord_m * r * omega.powi(2) * phi_m;
    let q_aero = lift / w.span_m;
    let rigidity = e * w.thickness_m.powi(3) / (12.0 * (1.0 - w.poisson_ratio.powi(2)));
    let tip_deflection = (q_inertial + q_aero) * w.span_m.powi(4) / (8.0 * rigidity * w.chord_m);
    let tip_angle = tip_deflection / w.span_m;
    BendEstimate {
        q_inertial,
        q_aero,
        rigidity,
        tip_deflection,
        tip_angle,
        e_for_target: e * tip_angle / target_deg.to_radians(),
        bending_frequency_ratio: 1.8751f64.powi(2) / (2.0 * PI)
            * (rigidity / (w.density_kg_m3 * w.thickness_m * w.span_m.powi(4))).sqrt()
            / p.drive.frequency_hz,
    }
}

// ---------------------------------------------------------------- tables

const HEADER: &str = "| case | E | thorax | L̄ (N) | P̄ (W) | P̄₊ (W) | PL (N/W) | φ_w amp (°) | α amp (°) | tip twist (°) | tip bend (°) | φ_w lag (°) | α lag (°) | tip-bend peak | \\|tip bend\\| at reversal (°) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

fn peak_text(m: &Metrics) -> String {
    let near = m.bend_peak_offset.abs() <= NEAR_REVERSAL;
    format!(
        "{:.2}° at {:+.2} T from reversal ({})",
        m.bend_peak,
        m.bend_peak_offset,
        if near {
            "near reversal"
        } else {
            "not near reversal"
        }
    )
}

fn row(label: &str, r: &Run) -> String {
    let c = &r.case;
    match &r.outcome {
        Ok(m) => format!(
            "| {label} | {} | {} | {:.4} | {:.4} | {:.4} | {:.3} | {:.1} | {:.1} | {:.2} | {:.2} | {:.1} | {:.1} | {} | {:.2} |\n",
            c.e(),
            c.thorax(),
            m.lift,
            m.power,
            m.power_pos,
            m.pl,
            m.phi_w,
            m.alpha,
            m.twist,
            m.bend,
            m.lag,
            m.alpha_lag,
            peak_text(m),
            m.bend_at_reversal,
        ),
        Err(_) => format!(
            "| {label} | {} | {} | failed{} |||||||||||\n",
            c.e(),
            c.thorax(),
            "¹"
        ),
    }
}

fn failure_notes(runs: &[(&str, &Run)]) -> String {
    let mut s = String::new();
    for (label, r) in runs {
        if let Err(e) = &r.outcome {
            write!(
                s,
                "- ¹ {label} ({}, {}): **{e}**.",
                r.case.e(),
                r.case.thorax()
            )
            .unwrap();
            if let Some(d) = &r.diagnostic {
                s += &diagnostic_text(d);
            }
            s += "\n";
        }
    }
    s
}

fn diagnostic_text(d: &Diagnostic) -> String {
    let mut s = String::new();
    if d.cycles > 0 {
        write!(
            s,
            " Marched plainly from rest, cycle {} has a cycle-start mismatch of {:.1e}, max |tip bend| {:.0}°, max |tip twist| {:.0}°, φ_w amplitude {:.1}°, α amplitude {:.1}°, and that cycle's L̄ = {:.4} N, P̄ = {:.4} W",
            d.cycles, d.mismatch, d.bend_max, d.twist_max, d.phi_w, d.alpha, d.lift, d.power
        )
        .unwrap();
    }
    if let Some(f) = &d.failed {
        write!(s, "; {f}").unwrap();
    }
    if d.failed.is_none() && d.mismatch <= d.tol {
        s += ": the plain march does converge, so a periodic state exists and it is the accelerated periodic search (`numerics.acceleration = \"anderson\"`) that missed it";
    }
    s + "."
}

/// `s` followed, after a blank line, by the failure notes of `runs`, if any.
fn with_notes(mut s: String, runs: &[(&str, &Run)]) -> String {
    let notes = failure_notes(runs);
    if !notes.is_empty() {
        s += "\n";
        s += &notes;
    }
    s
}

fn table(rows: &[(&str, &Run)]) -> String {
    let s = rows
        .iter()
        .fold(HEADER.to_string(), |s, (label, r)| s + &row(label, r));
    with_notes(s, rows)
}

/// The k_φ sweep: ratios to the rigid thorax and the φ_w resonance position.
fn sweep_table(runs: &[Run], rigid: Option<&Metrics>, inertia: &Inertia) -> String {
    let mut s = String::from(
        "| k_φ (N·m/rad) | k_φ/(I_a ω²) | f_φ/f | L̄ (N) | L̄/L̄_rigid | P̄ (W) | P̄/P̄_rigid | P̄₊ (W) | PL (N/W) | φ_w amp (°) | φ_w 3rd harm. (°) | φ_w lag (°) | α amp (°) | α lag (°) | tip bend (°) | steps/cycle |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut notes = Vec::new();
    for r in runs {
        let c = &r.case;
        let (kr, fr) = if c.is_rigid() {
            ("∞".to_string(), "∞".to_string())
        } else {
            let (_, ka) = inertia.stiffness(1.0);
            let (fa, fs) = inertia.frequency_ratio(c.k());
            (format!("{:.3}", c.k() / ka), format!("{fa:.2}–{fs:.2}"))
        };
        let name = if c.is_rigid() {
            "rigid".into()
        } else {
            sci(c.k())
        };
        match (r.ok(), rigid) {
            (Some(m), Some(g)) => writeln!(
                s,
                "| {name} | {kr} | {fr} | {:.4} | {:.3} | {:.4} | {:.3} | {:.4} | {:.3} | {:.1} | {:.2} | {:.1} | {:.1} | {:.1} | {:.2} | {} |",
                m.lift,
                m.lift / g.lift,
                m.power,
                m.power / g.power,
                m.power_pos,
                m.pl,
                m.phi_w,
                m.phi_w_h3,
                m.lag,
                m.alpha,
                m.alpha_lag,
                m.bend,
                m.steps_per_cycle
            )
            .unwrap(),
            _ => {
                writeln!(s, "| {name} | {kr} | {fr} | failed¹ |||||||||||||").unwrap();
                notes.push(("k sweep", r));
            }
        }
    }
    with_notes(s, &notes)
}

/// The smallest swept k_φ from which on every compliant case runs and
/// satisfies `pred`.
fn threshold(runs: &[Run], pred: impl Fn(&Metrics) -> bool) -> String {
    let mut from = None;
    for r in runs.iter().rev().filter(|r| !r.case.is_rigid()) {
        match r.ok() {
            Some(m) if pred(m) => from = Some(r.case.k()),
            _ => break,
        }
    }
    from.map_or("none".into(), sci)
}

/// The swept k_φ whose L̄ exceeds the rigid thorax's, as a range.
fn above_rigid(runs: &[Run], rigid: &Metrics) -> String {
    let ks: Vec<f64> = compliant_ok(runs)
        .filter(|(_, m)| m.lift > rigid.lift * 1.001)
        .map(|(r, _)| r.case.k())
        .collect();
    match (ks.first(), ks.last()) {
        (Some(a), Some(b)) if a == b => format!("k_φ = {}", sci(*a)),
        (Some(a), Some(b)) => format!("k_φ from {} to {}", sci(*a), sci(*b)),
        _ => "no k_φ".into(),
    }
}

/// The compliant sweep cases with negative mean lift, and how their pitch
/// phase compares with the rigid thorax's.
fn negative_lift_text(runs: &[Run], rigid: Option<&Metrics>) -> String {
    let neg: Vec<(f64, &Metrics)> = compliant_ok(runs)
        .filter(|(_, m)| m.lift < 0.0)
        .map(|(r, m)| (r.case.k(), m))
        .collect();
    if neg.is_empty() {
        return String::new();
    }
    let ks: Vec<String> = neg.iter().map(|(k, _)| sci(*k)).collect();
    let lags: Vec<String> = neg
        .iter()
        .map(|(_, m)| format!("{:.0}°", m.alpha_lag))
        .collect();
    format!(
        "Suspicious: at k_φ = {} the mean lift is negative although φ_w follows the driver (amplitude ≥ {:.0}°); the pitch has switched phase \
(α lag {} against {:.0}° for the rigid thorax), so the wing meets the air at a negative angle of attack over much of the stroke (at k_φ = 1e-2 α has the opposite sign to the rigid case's at mid-stroke, and the cycle loses the half-stroke symmetry) — a different periodic branch of the passive pitch.",
        ks.join(", "),
        neg.iter().map(|(_, m)| m.phi_w).fold(f64::INFINITY, f64::min),
        lags.join(", "),
        rigid.map_or(f64::NAN, |m| m.alpha_lag)
    )
}

/// The sweep case that best reproduces the reported compliant/rigid ratios
/// among the compliant cases that lag slightly.
fn best_ratio_match<'a>(runs: &'a [Run], rigid: &Metrics) -> Option<(&'a Run, f64)> {
    compliant_ok(runs)
        .filter(|(_, m)| m.lag.abs() < SLIGHT_LAG_DEG)
        .map(|(r, m)| {
            let d = (m.lift / rigid.lift - REPORTED_LIFT_RATIO).abs()
                + (m.power / rigid.power - REPORTED_POWER_RATIO).abs();
            (r, d)
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

// ---------------------------------------------------------------- runs

/// `n` span stations in the words of the span rule.
fn span_words(rule: SpanRule, n: usize) -> String {
    match rule {
        SpanRule::Gauss => format!("{n} Gauss points along the span"),
        SpanRule::Midpoint => format!("{n} midpoint strips"),
    }
}

/// The file numerics doubled one at a time: (steps per cycle, strips).
fn refined_numerics(p: &Params) -> [(usize, usize); 2] {
    let (steps, strips) = (p.numerics.steps_per_cycle, p.numerics.strips);
    [(2 * steps, strips), (steps, 2 * strips)]
}

/// Every case of the report, in the order the run details list them: the
/// hawkmoth table, the E sweep (rigid), the hawkmoth k_φ sweep, the beetle
/// table and k_φ sweep, and the numerics check of the shipped hawkmoth case.
fn cases(hawk: &Params, bug: &Params) -> Vec<Case> {
    let shipped_k = hawk.thorax.k_phi_nm_per_rad;
    let beetle_k = bug.thorax.k_phi_nm_per_rad;
    let printed_e = Some(PRINTED_HAWKMOTH_E_PA);
    let hawk_table = [
        (printed_e, Thorax::Rigid),
        (printed_e, Thorax::Compliant(PRINTED_K_PHI)),
        (None, Thorax::Rigid),
        (None, Thorax::Compliant(shipped_k)),
        (printed_e, Thorax::Compliant(shipped_k)),
        (None, Thorax::Compliant(PRINTED_K_PHI)),
    ]
    .map(|(e, t)| Case::new(hawk, e, t));
    // The E sweep re-uses the table's 1 MPa and shipped-E rigid runs.
    let e_sweep = E_SWEEP
        .iter()
        .filter(|&&e| e != PRINTED_HAWKMOTH_E_PA && e != hawk.wing.youngs_modulus_pa)
        .map(|&e| Case::new(hawk, Some(e), Thorax::Rigid));
    // The k_φ sweeps re-use the tables' printed and shipped k_φ runs.
    let k_sweep = |base: &Params, skip: [f64; 2]| -> Vec<Case> {
        K_SWEEP
            .iter()
            .filter(|k| !skip.contains(k))
            .map(|&k| Case::new(base, None, Thorax::Compliant(k)))
            .collect()
    };
    let beetle_table = [
        Thorax::Rigid,
        Thorax::Compliant(PRINTED_K_PHI),
        Thorax::Compliant(beetle_k),
    ]
    .map(|t| Case::new(bug, None, t));
    let numerics_check = refined_numerics(hawk).into_iter().flat_map(|(n, s)| {
        [Thorax::Rigid, Thorax::Compliant(shipped_k)]
            .map(|t| Case::new(hawk, None, t).with_numerics(n, s))
    });
    hawk_table
        .into_iter()
        .chain(e_sweep)
        .chain(k_sweep(hawk, [PRINTED_K_PHI, shipped_k]))
        .chain(beetle_table)
        .chain(k_sweep(bug, [PRINTED_K_PHI, beetle_k]))
        .chain(numerics_check)
        .collect()
}

/// The run of `runs` with modulus `e` and thorax `thorax`.
fn find(runs: &[Run], e: f64, thorax: Thorax) -> &Run {
    runs.iter()
        .find(|r| {
            let p = &r.case.params;
            p.wing.youngs_modulus_pa == e
                && match thorax {
                    Thorax::Rigid => r.case.is_rigid(),
                    Thorax::Compliant(k) => !r.case.is_rigid() && r.case.k() == k,
                }
        })
        .expect("case was run")
}

/// The runs of `runs` that satisfy `keep`, stably sorted by `key`.
fn sorted(runs: &[Run], keep: impl Fn(&Run) -> bool, key: impl Fn(&Run) -> f64) -> Vec<Run> {
    let mut v: Vec<Run> = runs.iter().filter(|r| keep(r)).cloned().collect();
    v.sort_by(|a, b| key(a).total_cmp(&key(b)));
    v
}

/// The k_φ sweep at modulus `e`, the rigid thorax last.
fn k_sweep(runs: &[Run], e: f64) -> Vec<Run> {
    sorted(
        runs,
        |r| r.case.params.wing.youngs_modulus_pa == e,
        |r| {
            if r.case.is_rigid() {
                f64::INFINITY
            } else {
                r.case.k()
            }
        },
    )
}

/// The (k_φ, value) of the case with the largest `f`.
fn strongest(cases: &[(f64, &Metrics)], f: impl Fn(&Metrics) -> f64) -> (f64, f64) {
    cases
        .iter()
        .map(|(k, m)| (*k, f(m)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((f64::NAN, f64::NAN))
}

/// C_N(90°) of the plate of `p` at aspect ratio `aspect_ratio`.
fn normal_coefficient_90(p: &Params, aspect_ratio: f64) -> f64 {
    flapopt::physics::aero::Aero::new(p.air.density_kg_m3, p.wing.chord_m, aspect_ratio)
        .normal_coefficient(PI / 2.0)
}

// ---------------------------------------------------------------- report

/// All runs of the report and what its sections derive from them.
struct Report {
    hawk: Params,
    bug: Params,
    /// Hawkmoth runs at the file numerics, beetle runs, and hawkmoth runs of
    /// the numerics check.
    hawk_runs: Vec<Run>,
    beetle_runs: Vec<Run>,
    step_runs: Vec<Run>,
    /// The shipped hawkmoth case, rigid and compliant thorax.
    rigid: Metrics,
    compliant: Metrics,
    /// Hawkmoth rigid runs by E; the k_φ sweeps at the files' E, rigid last.
    e_sweep: Vec<Run>,
    k_sweep: Vec<Run>,
    beetle_sweep: Vec<Run>,
    inertia: Inertia,
    beetle_inertia: Inertia,
    est_printed: BendEstimate,
    est_shipped: BendEstimate,
    est_beetle: BendEstimate,
    simulations: usize,
    /// Wall-clock time of the simulations (s).
    elapsed_s: f64,
}

impl Report {
    /// Runs every case on two threads (`start`: when the program started).
    fn run(start: Instant) -> Report {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("thread pool");
        let hawk = hawkmoth();
        let bug = beetle();
        let all = cases(&hawk, &bug);
        let runs = pool.install(|| run_all(&all));
        let (hawk_runs, beetle_runs): (Vec<Run>, Vec<Run>) = runs
            .into_iter()
            .partition(|r| r.case.params.drive.frequency_hz == hawk.drive.frequency_hz);
        let (step_runs, hawk_runs): (Vec<Run>, Vec<Run>) = hawk_runs.into_iter().partition(|r| {
            let (n, f) = (&r.case.params.numerics, &hawk.numerics);
            n.steps_per_cycle != f.steps_per_cycle || n.strips != f.strips
        });
        let shipped_e = hawk.wing.youngs_modulus_pa;
        let beetle_e = bug.wing.youngs_modulus_pa;
        let shipped =
            |t: Thorax, what: &str| find(&hawk_runs, shipped_e, t).ok().expect(what).clone();
        let rigid = shipped(Thorax::Rigid, "the shipped rigid hawkmoth case runs");
        let compliant = shipped(
            Thorax::Compliant(hawk.thorax.k_phi_nm_per_rad),
            "the shipped compliant hawkmoth case runs",
        );
        let beetle_lift = find(&beetle_runs, beetle_e, Thorax::Rigid)
            .ok()
            .map_or(0.0, |m| m.lift);
        let estimate =
            |p: &Params, e: f64, lift: f64| bend_estimate(p, e, lift, REPORTED_TIP_BEND_DEG);
        Report {
            e_sweep: sorted(
                &hawk_runs,
                |r| r.case.is_rigid(),
                |r| r.case.params.wing.youngs_modulus_pa,
            ),
            k_sweep: k_sweep(&hawk_runs, shipped_e),
            beetle_sweep: k_sweep(&beetle_runs, beetle_e),
            inertia: Inertia::of(&hawk),
            beetle_inertia: Inertia::of(&bug),
            est_printed: estimate(&hawk, PRINTED_HAWKMOTH_E_PA, rigid.lift),
            est_shipped: estimate(&hawk, shipped_e, rigid.lift),
            est_beetle: estimate(&bug, beetle_e, beetle_lift),
            simulations: all.len(),
            elapsed_s: start.elapsed().as_secs_f64(),
            hawk,
            bug,
            hawk_runs,
            beetle_runs,
            step_runs,
            rigid,
            compliant,
        }
    }

    fn shipped_e(&self) -> f64 {
        self.hawk.wing.youngs_modulus_pa
    }

    fn shipped_k(&self) -> f64 {
        self.hawk.thorax.k_phi_nm_per_rad
    }

    fn hawk_run(&self, e: f64, thorax: Thorax) -> &Run {
        find(&self.hawk_runs, e, thorax)
    }

    fn beetle_run(&self, thorax: Thorax) -> &Run {
        find(&self.beetle_runs, self.bug.wing.youngs_modulus_pa, thorax)
    }

    /// The shipped E with the printed k_φ.
    fn mixed_k(&self) -> &Run {
        self.hawk_run(self.shipped_e(), Thorax::Compliant(PRINTED_K_PHI))
    }

    /// Compliant over rigid L̄ and P̄ of the shipped hawkmoth case.
    fn ratios(&self) -> (f64, f64) {
        (
            self.compliant.lift / self.rigid.lift,
            self.compliant.power / self.rigid.power,
        )
    }

    /// Title, what was run, and the legend of the table columns.
    fn introduction(&self) -> String {
        let mut d = String::new();
        let w = &mut d;
        writeln!(w, "# Reproduction of the published cases\n").unwrap();
        writeln!(
            w,
            "Generated by `cargo run --release --example reproduce` (do not edit: the text lives in `examples/reproduce.rs`). \
It runs the cases of docs/model.md §6 from the shipped problem files (`problems/hawkmoth_benchmark.toml`, `problems/beetle_validation.toml`) \
with only the named fields changed, at the files' numerics ({}, {} steps per cycle, periodic tolerance {:.0e}). \
{} simulations took {:.0} s on 2 threads.\n",
            span_words(self.hawk.numerics.span_rule, self.hawk.numerics.strips),
            self.hawk.numerics.steps_per_cycle,
            self.hawk.numerics.periodic_tol,
            self.simulations,
            self.elapsed_s
        )
        .unwrap();
        writeln!(
            w,
            "Columns: L̄ mean lift; P̄ net mean driver power (negative work recovered, the paper's convention); \
P̄₊ mean of max(P, 0); PL = L̄/P̄; amplitudes are half the peak-to-peak range over the final cycle; \
φ_w lag and α lag are the first-harmonic phase lags of φ_w and α behind the driver φ; \
tip-bend peak is the largest |ζ2| of the final cycle and its time from the nearest stroke reversal \
(extreme of φ_w) in cycles T (\"near\" means within ±{NEAR_REVERSAL} T); the last column is |ζ2| at the two reversals (mean).\n"
        )
        .unwrap();
        d
    }

    /// The summary: both readings of the doubtful values, and what is not
    /// reproduced.
    fn summary(&self) -> String {
        let (sr, sc) = (&self.rigid, &self.compliant);
        let (shipped_e, shipped_k) = (self.shipped_e(), self.shipped_k());
        let (ratio_l, ratio_p) = self.ratios();
        let mixed_k = self.mixed_k();
        let printed_rigid = self.hawk_run(PRINTED_HAWKMOTH_E_PA, Thorax::Rigid);
        let printed_compliant =
            self.hawk_run(PRINTED_HAWKMOTH_E_PA, Thorax::Compliant(PRINTED_K_PHI));
        let (ks, ka) = self.inertia.stiffness(1.0);
        let mut d = String::new();
        let w = &mut d;
        writeln!(w, "## Summary\n").unwrap();
        writeln!(
            w,
            "- **Printed values (E = {}, k_φ = {} N·m/rad)**: {}. The printed E = 1 MPa is about {:.0}× too soft for a ~{REPORTED_TIP_BEND_DEG}° tip bend by the static estimate below, and neither k_φ reading rescues it; the printed k_φ on its own (with E = {}) makes the wing flap at {:.1}° instead of {}°, {:.0}° out of phase with the driver, with L̄ = {:.4} N.",
            pa(PRINTED_HAWKMOTH_E_PA),
            sci(PRINTED_K_PHI),
            match (&printed_rigid.outcome, &printed_compliant.outcome) {
                (Err(_), Err(_)) => "neither the rigid nor the compliant case reaches a periodic state (the wing folds: tens of degrees of tip bending and twist)".to_string(),
                _ => "see the table".to_string(),
            },
            self.est_shipped.e_for_target.max(self.est_printed.e_for_target) / PRINTED_HAWKMOTH_E_PA,
            pa(shipped_e),
            mixed_k.get(|m| m.phi_w),
            self.hawk.drive.amplitude_deg,
            mixed_k.get(|m| m.lag),
            mixed_k.get(|m| m.lift),
        )
        .unwrap();
        writeln!(
            w,
            "- **E**: the static estimate gives E ≈ {} for a {REPORTED_TIP_BEND_DEG}° tip bend; the simulated E sweep gives {:.2}° at {} — the shipped reading E = {} (the printed value read as GPa instead of MPa) reproduces the reported magnitude.",
            pa3(self.est_printed.e_for_target),
            sr.bend,
            pa(shipped_e),
            pa(shipped_e),
        )
        .unwrap();
        writeln!(
            w,
            "- **k_φ**: the wing's inertial stiffness is I·(2πf)² = {:.2e} N·m/rad ({:.2e} with added mass), {:.0}× the printed k_φ, so the printed spring puts the wing far above its φ_w resonance. \
The shipped reading k_φ = {} N·m/rad (×{:.0} the printed value) reproduces the reported behaviour qualitatively: φ_w lags by {:.1}°, L̄ changes by {} and P̄ by {} (reported: {} and {}), and pitching is delayed by {:.1}° but {} by {:.1}° (reported: delayed and smaller).",
            ks,
            ka,
            ka / PRINTED_K_PHI,
            sci(shipped_k),
            shipped_k / PRINTED_K_PHI,
            sc.lag,
            pct(ratio_l),
            pct(ratio_p),
            pct(REPORTED_LIFT_RATIO),
            pct(REPORTED_POWER_RATIO),
            sc.alpha_lag - sr.alpha_lag,
            if sc.alpha < sr.alpha { "smaller" } else { "larger" },
            (sc.alpha - sr.alpha).abs(),
        )
        .unwrap();
        if let Some((r, _)) = best_ratio_match(&self.k_sweep, sr) {
            let m = r.ok().expect("best match ran");
            writeln!(
                w,
                "- The k_φ that best reproduces the reported ratios among the slightly lagging cases of the sweep is {} N·m/rad (L̄ {}, P̄ {}, lag {:.1}°). It lies in the band where φ_w's natural frequency is about 3f (a super-harmonic resonance, see below), where L̄ and P̄ change by tens of percent over a factor 1.5 in k_φ; the match there is a narrow feature of our quasi-steady model rather than robust evidence for that value, so the shipped file keeps the ×100 reading {}.",
                sci(r.case.k()),
                pct(m.lift / sr.lift),
                pct(m.power / sr.power),
                m.lag,
                sci(shipped_k)
            )
            .unwrap();
        }
        writeln!(
            w,
            "- **Not reproduced**: P̄ is {:.0}–{:.0} % above the reported values, and our tip bending peaks at mid-stroke ({:+.2} T from reversal; {:.2}° there against {:.2}° at reversal), not near stroke reversal; see \"Where we differ\".\n",
            100.0 * (sr.power / REPORTED_POWER_W.0 - 1.0),
            100.0 * (sc.power / REPORTED_POWER_W.1 - 1.0),
            sc.bend_peak_offset,
            sc.bend_peak,
            sc.bend_at_reversal,
        )
        .unwrap();
        d
    }

    /// §1: the hawkmoth table (printed, shipped and mixed readings) and the
    /// compliant/rigid ratios against the reported ones.
    fn hawkmoth_table(&self) -> String {
        let (sr, sc) = (&self.rigid, &self.compliant);
        let (shipped_e, shipped_k) = (self.shipped_e(), self.shipped_k());
        let (ratio_l, ratio_p) = self.ratios();
        let h = |e: f64, t: Thorax| self.hawk_run(e, t);
        let mut d = String::new();
        let w = &mut d;
        writeln!(w, "## 1. Hawkmoth benchmark\n").unwrap();
        writeln!(
            w,
            "Reported (docs/model.md §6): ignoring TM L̄ = {} N, P̄ = {} W (PL = {:.3} N/W); considering TM L̄ = {} N, P̄ = {} W (PL = {:.3} N/W); \
tip bending peaks near stroke reversal at about {REPORTED_TIP_BEND_DEG}° with TM; with TM the flapping lags slightly and pitching is delayed and smaller.\n",
            REPORTED_LIFT_N.0,
            REPORTED_POWER_W.0,
            REPORTED_PL.0,
            REPORTED_LIFT_N.1,
            REPORTED_POWER_W.1,
            REPORTED_PL.1
        )
        .unwrap();
        w.push_str(&table(&[
            ("(a) printed", h(PRINTED_HAWKMOTH_E_PA, Thorax::Rigid)),
            (
                "(a) printed",
                h(PRINTED_HAWKMOTH_E_PA, Thorax::Compliant(PRINTED_K_PHI)),
            ),
            ("(b) shipped", h(shipped_e, Thorax::Rigid)),
            ("(b) shipped", h(shipped_e, Thorax::Compliant(shipped_k))),
            (
                "printed E, shipped k_φ",
                h(PRINTED_HAWKMOTH_E_PA, Thorax::Compliant(shipped_k)),
            ),
            ("shipped E, printed k_φ", self.mixed_k()),
        ]));
        writeln!(w).unwrap();
        writeln!(
            w,
            "| compliant / rigid | L̄ ratio | P̄ ratio | PL ratio | φ_w lag (°) | α amp change (°) | α lag change (°) |\n|---|---|---|---|---|---|---|"
        )
        .unwrap();
        writeln!(
            w,
            "| reported | {:.3} | {:.3} | {:.3} | \"slight\" | \"smaller\" | \"delayed\" |",
            REPORTED_LIFT_RATIO,
            REPORTED_POWER_RATIO,
            REPORTED_PL.1 / REPORTED_PL.0
        )
        .unwrap();
        writeln!(
            w,
            "| (b) shipped, k_φ = {} | {:.3} | {:.3} | {:.3} | {:.1} | {:+.1} | {:+.1} |\n",
            sci(shipped_k),
            ratio_l,
            ratio_p,
            sc.pl / sr.pl,
            sc.lag,
            sc.alpha - sr.alpha,
            sc.alpha_lag - sr.alpha_lag
        )
        .unwrap();
        d
    }

    /// §1: the shipped hawkmoth case with steps per cycle and strips doubled.
    fn numerics_check(&self) -> String {
        let (sr, sc) = (&self.rigid, &self.compliant);
        let numerics = &self.hawk.numerics;
        let (strips, steps) = (
            span_words(numerics.span_rule, numerics.strips),
            numerics.steps_per_cycle,
        );
        let mut d = String::new();
        let w = &mut d;
        writeln!(
            w,
            "Numerical check of the shipped case (file numerics: {strips}, {steps} steps per cycle):\n\n| numerics | rigid L̄ (N) | rigid P̄ (W) | compliant L̄ (N) | compliant P̄ (W) |\n|---|---|---|---|---|\n| file | {:.5} | {:.5} | {:.5} | {:.5} |",
            sr.lift, sr.power, sc.lift, sc.power
        )
        .unwrap();
        for (n, st) in refined_numerics(&self.hawk) {
            let pick = |rigid: bool| {
                self.step_runs
                    .iter()
                    .find(|r| {
                        let q = &r.case.params.numerics;
                        r.case.is_rigid() == rigid && q.steps_per_cycle == n && q.strips == st
                    })
                    .and_then(Run::ok)
                    .map_or("failed | failed".to_string(), |m| {
                        format!("{:.5} | {:.5}", m.lift, m.power)
                    })
            };
            writeln!(
                w,
                "| {}, {n} steps | {} | {} |",
                span_words(numerics.span_rule, st),
                pick(true),
                pick(false)
            )
            .unwrap();
        }
        writeln!(w).unwrap();
        d
    }

    /// §2: the readings of the printed E and k_φ.
    fn doubtful_values(&self) -> String {
        [
            "## 2. The two doubtful printed values\n\n".to_string(),
            self.bending_estimate(),
            self.e_sweep(),
            self.inertial_stiffness(),
            self.k_phi_sweep(),
        ]
        .concat()
    }

    /// §2(i): the static cantilever estimate of the tip bend, by E.
    fn bending_estimate(&self) -> String {
        let (hawk, bug) = (&self.hawk, &self.bug);
        let (est_printed, est_shipped) = (&self.est_printed, &self.est_shipped);
        let mut d = String::new();
        let w = &mut d;
        writeln!(w, "### 2(i) Young's modulus\n").unwrap();
        writeln!(
            w,
            "Static estimate: the plate is a cantilever of span R, chord c, bending rigidity D = E h³/(12(1−ν²)), under a uniform load per span \
q = ρ_w h c · r (2πf)² φ_m (the peak flapping acceleration of the tip region, r = r_0 + R, normal to the plate at stroke reversal) plus L̄/R (the mean lift per span; \
L̄ from the simulated rigid case). Then w_tip = q R⁴/(8 D c) and the tip bending angle is ζ2 ≈ w_tip/R (ζ is the angle of the bent chordwise strip, docs/model.md §2). \
Linear theory is meaningless once w_tip/R is not small; it then only says how far too soft the plate is.\n"
        )
        .unwrap();
        writeln!(
            w,
            "| case | E | q inertial (N/m) | q aero (N/m) | D (N·m) | w_tip (m) | w_tip/R | tip angle | E for {REPORTED_TIP_BEND_DEG}° | f_bend/f |\n|---|---|---|---|---|---|---|---|---|---|"
        )
        .unwrap();
        for (name, p, e, est) in [
            (
                "hawkmoth, printed",
                hawk,
                PRINTED_HAWKMOTH_E_PA,
                est_printed,
            ),
            ("hawkmoth, shipped", hawk, self.shipped_e(), est_shipped),
            (
                "beetle, printed",
                bug,
                bug.wing.youngs_modulus_pa,
                &self.est_beetle,
            ),
        ] {
            let angle = if est.tip_angle < 0.5 {
                format!("{:.2}°", est.tip_angle.to_degrees())
            } else {
                format!("{:.1} rad (linear theory void)", est.tip_angle)
            };
            writeln!(
                w,
                "| {name} | {} | {:.3} | {:.3} | {:.3e} | {:.3e} | {:.3} | {angle} | {} | {:.2} |",
                pa(e),
                est.q_inertial,
                est.q_aero,
                est.rigidity,
                est.tip_deflection,
                est.tip_deflection / p.wing.span_m,
                pa3(est.e_for_target),
                est.bending_frequency_ratio
            )
            .unwrap();
        }
        writeln!(
            w,
            "\nSo E = 1 MPa gives an estimated tip bend of {:.0} rad — the 1 mm plate would fold — and ~{REPORTED_TIP_BEND_DEG}° needs E ≈ {}: \
the printed value read with GPa for MPa. A second argument: at 1 MPa the plate's first bending frequency is {:.2} f, \
so the drive shakes the wing above its own first bending resonance and the bend cannot be the small quasi-static deflection reported, while at {} it is {:.1} f and the bend is quasi-static. \
The simulations agree (rigid thorax, shipped k_α and drive):\n",
            est_printed.tip_angle,
            pa3(est_printed.e_for_target),
            est_printed.bending_frequency_ratio,
            pa(self.shipped_e()),
            est_shipped.bending_frequency_ratio
        )
        .unwrap();
        d
    }

    /// §2(i): the simulated E sweep, rigid thorax.
    fn e_sweep(&self) -> String {
        let rows: Vec<(&str, &Run)> = self.e_sweep.iter().map(|r| ("E sweep", r)).collect();
        let mut d = table(&rows);
        writeln!(
            d,
            "\nThe tip bend scales roughly as 1/E down to ~100 MPa; below that the plate bends by tens of degrees, twists, and at 10 MPa or less no periodic state exists (the plain march keeps wandering). \
The lift is nearly independent of E from 300 MPa up, so E = 1 GPa is an essentially stiff wing with the reported ~2° tip bend.\n"
        )
        .unwrap();
        d
    }

    /// §2(ii): the flapping-axis inertia and what it makes of the two k_φ
    /// readings.
    fn inertial_stiffness(&self) -> String {
        let sr = &self.rigid;
        let (shipped_e, shipped_k) = (self.shipped_e(), self.shipped_k());
        let (inertia, mixed_k) = (&self.inertia, self.mixed_k());
        let (ks, ka) = inertia.stiffness(1.0);
        let mut d = String::new();
        let w = &mut d;
        writeln!(w, "### 2(ii) Thorax stiffness\n").unwrap();
        writeln!(
            w,
            "The flapping-axis inertia of the wing at rest is I = M[φ_w, φ_w] = {:.3e} kg·m² from the mass matrix (= ρ_w h c R³/3 for r_0 = 0), \
and I_a = {:.3e} kg·m² with the added mass of the plate moving normal to itself (`acceleration_jacobian`; the added mass shrinks as the wing pitches away from vertical). \
At ω = 2π·{} Hz the inertial stiffness is I ω² = {:.3e} N·m/rad (I_a ω² = {:.3e}). \
For a series spring k_φ driving that inertia the undamped amplitude ratio is φ_w/φ = k_φ/(k_φ − I ω²):\n",
            inertia.structural,
            inertia.with_added_mass,
            self.hawk.drive.frequency_hz,
            ks,
            ka
        )
        .unwrap();
        writeln!(w, "| k_φ (N·m/rad) | k_φ/(I ω²) | ratio (I) | ratio (I_a) | undamped lag |\n|---|---|---|---|---|").unwrap();
        for k in [PRINTED_K_PHI, shipped_k] {
            let rs = k / (k - ks);
            let ra = k / (k - ka);
            writeln!(
                w,
                "| {} | {:.3}–{:.3} | {rs:+.3} | {ra:+.3} | {} |",
                sci(k),
                k / ka,
                k / ks,
                if k < ks { "180°" } else { "0°" }
            )
            .unwrap();
        }
        writeln!(
            w,
            "\nWith the printed k_φ the wing runs far above its φ_w resonance: it would move only about {:.0}–{:.0} % of the driver's amplitude, in antiphase — the opposite of \"the flapping motion lags slightly\". \
The simulation with E = {} confirms it (φ_w amplitude {:.1}°, lag {:.1}°, L̄ = {:.4} N, about {:.0} % of the rigid thorax's). \
A spring that lets the wing follow with a slight lag must be several times stiffer than I ω², i.e. k_φ ≳ 10⁻² N·m/rad. The sweep (E = {}):\n",
            100.0 * (PRINTED_K_PHI / (ka - PRINTED_K_PHI)),
            100.0 * (PRINTED_K_PHI / (ks - PRINTED_K_PHI)),
            pa(shipped_e),
            mixed_k.get(|m| m.phi_w),
            mixed_k.get(|m| m.lag),
            mixed_k.get(|m| m.lift),
            100.0 * mixed_k.get(|m| m.lift) / sr.lift,
            pa(shipped_e),
        )
        .unwrap();
        d
    }

    /// §2(ii): the hawkmoth k_φ sweep, its resonances, and which k_φ is meant.
    fn k_phi_sweep(&self) -> String {
        let (sr, sc) = (&self.rigid, &self.compliant);
        let (ratio_l, ratio_p) = self.ratios();
        let (inertia, k_sweep) = (&self.inertia, &self.k_sweep);
        let mut d = sweep_table(k_sweep, Some(sr), inertia);
        let w = &mut d;
        let hawk_ok: Vec<(f64, &Metrics)> = compliant_ok(k_sweep)
            .map(|(r, m)| (r.case.k(), m))
            .collect();
        let primary = strongest(&hawk_ok, |m| m.phi_w);
        let beyond: Vec<(f64, &Metrics)> = hawk_ok
            .iter()
            .filter(|(k, _)| *k > 2.0 * primary.0)
            .copied()
            .collect();
        let third = strongest(&beyond, |m| m.phi_w_h3);
        let dip = {
            let (k, neg) = strongest(&beyond, |m| -m.lift);
            (k, -neg / sr.lift)
        };
        writeln!(
            w,
            "\nf_φ/f is φ_w's natural frequency on the spring, √(k_φ/I)/(2πf), with I_a and I (the true value lies between, as the added mass varies with pitch). \
The drive's harmonic φ excites φ_w at f, but the aerodynamic torque on φ_w (drag ∝ |V|V) and the pitch coupling also contain 3f, 5f, …, so φ_w resonates where \
k_φ ≈ I (2π n f)², in N·m/rad {}. \
The sweep shows that: the primary resonance (largest φ_w amplitude, {:.1}° at k_φ = {}, lag passing through 90°); the third harmonic of φ_w peaking at {:.1}° at k_φ = {}, \
in the band where L̄ and P̄ dip well below the rigid values (lowest L̄/L̄_rigid {:.3} at k_φ = {}); smaller wiggles near the fifth harmonic; and a smooth approach to the rigid limit at large k_φ (docs/model.md §5 requires that). \
The results are therefore not monotonic in k_φ, and an optimizer over k_φ ∈ [3e-3, 0.3] (the shipped `[optimize]` range) sees a rugged objective.\n",
            inertia.resonances(),
            primary.1,
            sci(primary.0),
            third.1,
            sci(third.0),
            dip.1,
            sci(dip.0),
        )
        .unwrap();
        writeln!(
            w,
            "Which k_φ is meant: every k_φ ≥ {} in the sweep gives \"a slight lag\" (< {SLIGHT_LAG_DEG}°), and L̄ stays at or below the rigid value for every k_φ ≥ {}; \
{} raise L̄ above the rigid value (near the primary resonance the wing overshoots the driver), the opposite of the report, and below that the wing barely moves. \
The shipped {} (the printed value ×100, a unit slip of the kind that turned GPa into MPa) gives the reported signs of the lift and power changes but only {:.0} % and {:.0} % of their size, \
and its pitching is delayed ({:+.1}°) and {} ({:+.1}°). {}\n",
            threshold(k_sweep, |m| m.lag.abs() < SLIGHT_LAG_DEG),
            threshold(k_sweep, |m| m.lift <= sr.lift * 1.001),
            above_rigid(k_sweep, sr),
            sci(self.shipped_k()),
            100.0 * (1.0 - ratio_l) / (1.0 - REPORTED_LIFT_RATIO),
            100.0 * (1.0 - ratio_p) / (1.0 - REPORTED_POWER_RATIO),
            sc.alpha_lag - sr.alpha_lag,
            if sc.alpha < sr.alpha { "smaller" } else { "not smaller" },
            sc.alpha - sr.alpha,
            match best_ratio_match(k_sweep, sr) {
                Some((r, _)) => {
                    let m = r.ok().expect("ran");
                    format!(
                        "The reported sizes (L̄ {}, P̄ {}) are best matched by k_φ = {} (L̄ {}, P̄ {}, lag {:.1}°, α amplitude {:+.1}° and lag {:+.1}° against rigid), inside the third-harmonic band; \
we report it as the closest match, but keep the ×100 reading in the shipped file: the band's values hinge on our quasi-steady coefficients and added mass (they set where I (6πf)² falls), \
and the paper's own model differs from ours by ~50 % in P̄ (below), so matching its ratios there is not a strong argument for a particular k_φ.",
                        pct(REPORTED_LIFT_RATIO),
                        pct(REPORTED_POWER_RATIO),
                        sci(r.case.k()),
                        pct(m.lift / sr.lift),
                        pct(m.power / sr.power),
                        m.lag,
                        m.alpha - sr.alpha,
                        m.alpha_lag - sr.alpha_lag
                    )
                }
                None => "No slightly-lagging sweep case exists to compare ratios.".into(),
            }
        )
        .unwrap();
        d
    }

    /// §3: the beetle table and its k_φ sweep.
    fn beetle(&self) -> String {
        let bug = &self.bug;
        let beetle_rigid = self.beetle_run(Thorax::Rigid);
        let beetle_printed = self.beetle_run(Thorax::Compliant(PRINTED_K_PHI));
        let beetle_shipped = self.beetle_run(Thorax::Compliant(bug.thorax.k_phi_nm_per_rad));
        let (bks, bka) = self.beetle_inertia.stiffness(1.0);
        let mut d = String::new();
        let w = &mut d;
        writeln!(w, "## 3. Beetle validation case\n").unwrap();
        writeln!(
            w,
            "Printed k_φ = {} N·m/rad (docs/model.md §6) against the shipped reading {} (the same ×100 as the hawkmoth); E = {} as printed. \
The beetle wing's inertial stiffness is I ω² = {:.2e} N·m/rad ({:.2e} with added mass), again above the printed k_φ.\n",
            sci(PRINTED_K_PHI),
            sci(bug.thorax.k_phi_nm_per_rad),
            pa(bug.wing.youngs_modulus_pa),
            bks,
            bka
        )
        .unwrap();
        w.push_str(&table(&[
            ("beetle", beetle_rigid),
            ("beetle, printed k_φ", beetle_printed),
            ("beetle, shipped k_φ", beetle_shipped),
        ]));
        writeln!(
            w,
            "\nThe printed k_φ again leaves the wing nearly still{}; the shipped reading follows the driver with a {:.1}° lag. \
The printed E = {} gives the beetle wing {:.0}° of tip bending and {:.0}° of tip twist amplitude (the static estimate above puts this wing deep in the nonlinear range too; docs/model.md does not flag the value, so it stays as printed, but it deserves the same scrutiny as the hawkmoth's E). \
The k_φ sweep of the beetle is rougher than the hawkmoth's: the smoothed-triangle drive (K = {}) is rich in odd harmonics, and I (2π n f)² is, in N·m/rad, {}. \
Several compliant cases have no periodic state; where the plain march does reach the tolerance, the failure is the periodic-state accelerator's, not the physics', and its note says so. \
{}\n",
            if beetle_printed.ok().is_none() {
                " (and here without a periodic state)"
            } else {
                ""
            },
            beetle_shipped.get(|m| m.lag),
            pa(bug.wing.youngs_modulus_pa),
            beetle_rigid.get(|m| m.bend),
            beetle_rigid.get(|m| m.twist),
            bug.drive.triangle_k,
            self.beetle_inertia.resonances(),
            negative_lift_text(&self.beetle_sweep, beetle_rigid.ok())
        )
        .unwrap();
        w.push_str(&sweep_table(
            &self.beetle_sweep,
            beetle_rigid.ok(),
            &self.beetle_inertia,
        ));
        writeln!(w).unwrap();
        d
    }

    /// §4: where and why the results differ from the paper's.
    fn differences(&self) -> String {
        let (sr, hawk, est_shipped) = (&self.rigid, &self.hawk, &self.est_shipped);
        let [lt, lr, lc, la] = sr.lift_parts;
        let aspect_ratio = hawk.wing.span_m / hawk.wing.chord_m;
        // Inertial share of the static estimate; a load growing linearly to the
        // tip bends the cantilever 11/15 as much as that tip value spread uniformly.
        let inertial_bend = (est_shipped.tip_angle * est_shipped.q_inertial
            / (est_shipped.q_inertial + est_shipped.q_aero))
            .to_degrees();
        let mut d = String::new();
        let w = &mut d;
        writeln!(w, "## 4. Where we differ from the paper, and why\n").unwrap();
        writeln!(
            w,
            "No coefficient is tuned to the paper's numbers. The lift is close (rigid {:.4} N against {} N, {}); the power is not (rigid {:.4} W against {} W, {}). \
In the periodic state the mean driver power equals the mean power delivered to the air ({:.4} W here; the inertial and elastic parts average to zero), so the difference is aerodynamic. \
Plausible reasons, none of which we adjust:\n",
            sr.lift,
            REPORTED_LIFT_N.0,
            pct(sr.lift / REPORTED_LIFT_N.0),
            sr.power,
            REPORTED_POWER_W.0,
            pct(sr.power / REPORTED_POWER_W.0),
            sr.aero
        )
        .unwrap();
        writeln!(
            w,
            "1. **Normal-force model.** Every translational force is normal to the plate, so its drag-to-lift ratio is tan(AoA) — {:.2} at our mid-stroke angle of attack \
(90° − |α| = {:.0}°) — with no leading-edge suction to reduce it, and C_N(α_e) = 2π AR sin α_e/(2 + √(AR² + 4)) with AR = R/c = {:.1} (C_N(90°) = {:.2}, also C_rot) sets its size. \
We spend P̄/L̄ = {:.1} W/N against the paper's {:.1} W/N. A lower mid-stroke angle of attack in the paper's solution, a different C_N fit, or AR taken for the wing pair \
(2R/c, C_N(90°) = {:.2}) would each move both L̄ and P̄.\n\
2. **Passive pitch.** With k_α = 5e-4 N·m/rad the wing pitches by ±{:.0}° and reaches mid-stroke at an angle of attack of about {:.0}°; P̄ depends strongly on that angle, which in turn depends on the pitch inertia and \
the rotational damping term (−½ρ C_rot Ω² c³/3, centred at 3c/4). Its mean lift share is small ({:.4} N) but it dissipates power on every pitch reversal.\n\
3. **Added mass.** The added-mass terms are in the implicit system (docs/model.md §4); they hardly dissipate on average but they shift the pitch dynamics and the φ_w resonances \
(I_a/I = {:.2} here). Lift parts of the shipped rigid case: translational {lt:.4} N, rotational {lr:.4} N, coupling {lc:.4} N, added mass {la:.4} N.\n\
4. **Clarified position field.** docs/model.md §2 reads Eq. 2 with the stretched position (1 + u/R)x0 and R_x(η) twist in the sense of R_α; as printed the paper's field would let bending move nothing at u = 0. \
If the paper's code used its printed field, its bending/twist coupling to the aerodynamics differs from ours; this also bears on the timing of the bending peak.\n\
5. **Power convention.** We report net power (negative work recovered) as the paper does; without recovery P̄₊ is {:.4} W (rigid), so the convention explains at most {:.0} % here.\n\
6. **Tip-bending timing.** Our tip bend is quasi-static (first bending frequency {:.1} f at {}) and follows the larger of two loads: the inertial load at stroke reversal, when the plate is upright \
and the flapping acceleration is largest, and the aerodynamic normal load at mid-stroke. Our bend at reversal is {:.2}° (the inertial part of the static estimate of §2(i) is {:.2}° for the uniform tip-value load, {:.2}° for the true linearly growing load) \
and the mid-stroke aerodynamic bend {:.2}°; both scale as 1/E, so no E moves the peak to reversal. A bend peak near reversal, as reported, means the paper's aerodynamic normal load is smaller \
relative to the inertial one — consistent with its lower P̄.\n",
            sr.midstroke_aoa.to_radians().tan(),
            sr.midstroke_aoa,
            aspect_ratio,
            normal_coefficient_90(hawk, aspect_ratio),
            sr.power / sr.lift,
            REPORTED_POWER_W.0 / REPORTED_LIFT_N.0,
            normal_coefficient_90(hawk, 2.0 * hawk.wing.span_m / hawk.wing.chord_m),
            sr.alpha,
            sr.midstroke_aoa,
            lr,
            self.inertia.with_added_mass / self.inertia.structural,
            sr.power_pos,
            100.0 * (sr.power_pos / sr.power - 1.0),
            est_shipped.bending_frequency_ratio,
            pa(self.shipped_e()),
            sr.bend_at_reversal,
            inertial_bend,
            inertial_bend * 11.0 / 15.0,
            sr.bend_peak,
        )
        .unwrap();
        d
    }

    /// §5: cycles and steps per cycle of every run at the file numerics.
    fn run_details(&self) -> String {
        let mut d = String::new();
        let w = &mut d;
        writeln!(
            w,
            "## 5. Run details\n\nCycles to the periodic state and steps per cycle used (doubled automatically when Newton–Raphson failed at the requested step):\n"
        )
        .unwrap();
        for (name, group) in [("hawkmoth", &self.hawk_runs), ("beetle", &self.beetle_runs)] {
            let items: Vec<String> = group
                .iter()
                .map(|r| match r.ok() {
                    Some(m) => format!(
                        "{} {}: {} cycles at {} steps",
                        r.case.e(),
                        r.case.thorax(),
                        m.cycles,
                        m.steps_per_cycle
                    ),
                    None => format!("{} {}: failed", r.case.e(), r.case.thorax()),
                })
                .collect();
            writeln!(w, "- {name}: {}.", items.join("; ")).unwrap();
        }
        d
    }
}

fn main() {
    let start = Instant::now();
    let r = Report::run(start);
    let d = [
        r.introduction(),
        r.summary(),
        r.hawkmoth_table(),
        r.numerics_check(),
        r.doubtful_values(),
        r.beetle(),
        r.differences(),
        r.run_details(),
    ]
    .concat();
    print!("{d}");
    std::fs::write("docs/reproduction.md", &d).expect("write docs/reproduction.md");
    eprintln!("total run time {:.1} s", start.elapsed().as_secs_f64());
}
