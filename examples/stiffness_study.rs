//! The root-stiffness study, in our model: k_α × k_φ maps
//! of the hawkmoth benchmark, the best lift per power with a rigid and with
//! a compliant thorax for both power conventions, their time histories,
//! and what the model says about the thorax spring.
//!
//!     cargo run --release --example stiffness_study            # writes docs/stiffness-study.md
//!     cargo run --release --example stiffness_study -- --quick # coarse, for development
//!
//! Every number of the document comes from this run.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use csv::StringRecord;
use plotters::prelude::*;

use flapopt::physics::model::Model;
use flapopt::physics::{dof, DofVec};
use flapopt::plot::map::{write_map, write_sweep_plots};
use flapopt::plot::style::{draw_legend, ensure_font, FAMILY};
use flapopt::plot::timeseries::{cycle_fraction_and_downstrokes, draw_downstrokes};
use flapopt::problem::sweep::Sweep;
use flapopt::study::{Axis, Grid, Quantity, Shard};
use flapopt::table::sweep::{human, sweep_header, sweep_row, SweepTable};
use flapopt::table::timeseries::{timeseries_columns, write_columns_csv};
use flapopt::{
    optimize, parse_overrides, simulate, DesignVariable, Method, Params, ProblemFile, Settings,
    SimResult,
};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

const DOC: &str = "docs/stiffness-study.md";
const IMG: &str = "docs/img/stiffness-study";

/// How much work the run does.
struct Config {
    /// Numerics of the maps and optimisations (the optima are re-simulated
    /// at the problem file's own numerics).
    strips: usize,
    steps: usize,
    grid: usize,
    budget_rigid: usize,
    budget_compliant: usize,
}

impl Config {
    fn new(quick: bool) -> Config {
        match quick {
            true => Config {
                strips: 10,
                steps: 100,
                grid: 5,
                budget_rigid: 20,
                budget_compliant: 30,
            },
            false => Config {
                strips: 10,
                steps: 100,
                grid: 15,
                budget_rigid: 40,
                budget_compliant: 90,
            },
        }
    }

    fn overrides(&self, extra: &[&str]) -> Vec<String> {
        let mut o = vec![
            format!("numerics.strips={}", self.strips),
            format!("numerics.steps_per_cycle={}", self.steps),
        ];
        o.extend(extra.iter().map(|s| s.to_string()));
        o
    }
}

fn load(overrides: &[String]) -> Res<ProblemFile> {
    Ok(ProblemFile::load(None, &parse_overrides(overrides)?)?)
}

fn min_lift(problem: &ProblemFile) -> f64 {
    problem
        .optimize
        .as_ref()
        .and_then(|o| o.min_lift_n)
        .expect("the benchmark has optimize.min_lift_n")
}

// ---------------------------------------------------------------- 1. maps

/// L̄/P̄₊: the lift per power without energy recovery.
const PL_POSITIVE: Quantity = Quantity {
    column: "lift_per_positive_power_n_per_w",
    symbol: "PL₊",
    name: "lift per positive power",
    unit: "N/W",
    plotted: true,
    get: |r| r.mean_lift_n / r.mean_positive_power_w,
};

const P_POSITIVE: Quantity = Quantity {
    column: "mean_positive_power_w",
    symbol: "P̄₊",
    name: "mean positive power",
    unit: "W",
    plotted: true,
    get: |r| r.mean_positive_power_w,
};

struct Maps {
    table: SweepTable,
    axes: Vec<Axis>,
    failed: usize,
    seconds: f64,
}

impl Maps {
    fn col(&self, c: &str) -> Vec<Option<f64>> {
        self.table.values(c)
    }

    /// The best point of `pl` among those with L̄ ≥ `lift`: (index, PL).
    fn best(&self, pl: &[Option<f64>], lift: f64) -> Option<(usize, f64)> {
        let l = self.col("mean_lift_n");
        pl.iter()
            .zip(&l)
            .enumerate()
            .filter_map(|(i, (p, l))| Some((i, (*p)?, (*l)?)))
            .filter(|&(_, _, l)| l >= lift)
            .map(|(i, p, _)| (i, p))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }
}

fn run_maps(cfg: &Config, problem: ProblemFile) -> Res<Maps> {
    let var = |v: DesignVariable| {
        let s = &problem.optimize.as_ref().unwrap().variables[&v];
        Axis::parse(
            "--x",
            &format!("{}={}..{}:{}:log", v.key(), s.min, s.max, cfg.grid),
        )
    };
    let (x, y) = (var(DesignVariable::KAlpha)?, var(DesignVariable::KPhi)?);
    let started = Instant::now();
    let sweep = Sweep::new(problem, "built-in", Grid::new(x, Some(y))?, Shard::ALL)?;
    let rows = Mutex::new(Vec::new());
    sweep
        .run(rayon::current_num_threads(), &|p| {
            rows.lock().unwrap().push(StringRecord::from(sweep_row(&p)));
            Ok::<(), std::convert::Infallible>(())
        })?
        .unwrap_or_else(|never| match never {});
    let axes = sweep.grid.axes.clone();
    let table = SweepTable::new(sweep_header(&axes), rows.into_inner()?);
    let lift_n = sweep.min_lift_n();
    write_sweep_plots(Path::new(IMG), &axes, lift_n, &table)?;
    let maps = Maps {
        failed: table.failed(),
        table,
        axes,
        seconds: started.elapsed().as_secs_f64(),
    };
    let lift = maps.col("mean_lift_n");
    let iso = lift_n.map(|l| (l, lift.as_slice()));
    let pl_pos = pl_positive(&maps);
    let axes = (&maps.axes[0], &maps.axes[1]);
    let ppos = maps.col(P_POSITIVE.column);
    write_map(
        &img(&format!("map_{}.png", P_POSITIVE.column)),
        axes,
        &P_POSITIVE,
        &ppos,
        iso,
    )?;
    write_map(
        &img(&format!("map_{}.png", PL_POSITIVE.column)),
        axes,
        &PL_POSITIVE,
        &pl_pos,
        iso,
    )?;
    Ok(maps)
}

fn pl_positive(maps: &Maps) -> Vec<Option<f64>> {
    maps.col("mean_lift_n")
        .iter()
        .zip(maps.col("mean_positive_power_w"))
        .map(|(l, p)| Some((*l)? / p?))
        .collect()
}

fn img(name: &str) -> std::path::PathBuf {
    Path::new(IMG).join(name)
}

fn maps_section(maps: &Maps, lift: f64, cfg: &Config) -> String {
    let stable = maps.col("stable");
    let converged = stable.iter().flatten().count();
    let unstable = stable.iter().flatten().filter(|&&v| v == 0.0).count();
    let mut s = String::new();
    let w = &mut s;
    let (x, y) = (&maps.axes[0], &maps.axes[1]);
    writeln!(
        w,
        "## 1. k_α × k_φ maps (compliant thorax, amplitude {}°)\n",
        human(maps.amplitude())
    )
    .unwrap();
    writeln!(
        w,
        "{} × {} log-spaced points over the shipped `[optimize]` box (k_α {}–{}, k_φ {}–{} N·m/rad), \
         at {} strips × {} steps per cycle, {} failed (grey, hatched), {:.0} s. Red: the iso-line L̄ = {} N \
         (feasible on the side of larger L̄). {} of the {} converged points have an unstable orbit \
         (largest Floquet multiplier above 1): the stability at these coarse numerics is not the \
         file's (docs/numerics.md, *Newton shooting*, compares the two).\n",
        x.n, y.n, human(x.min), human(x.max), human(y.min), human(y.max),
        cfg.strips, cfg.steps, maps.failed, maps.seconds, human(lift), unstable, converged
    )
    .unwrap();
    for (file, what) in [
        ("map_mean_lift_n.png", "mean lift L̄"),
        (
            "map_mean_power_w.png",
            "net mean power P̄ (negative work recovered)",
        ),
        (
            "map_mean_positive_power_w.png",
            "mean positive power P̄₊ (no recovery)",
        ),
        ("map_lift_per_power_n_per_w.png", "PL = L̄/P̄ (net)"),
        (
            "map_lift_per_positive_power_n_per_w.png",
            "PL₊ = L̄/P̄₊ (positive)",
        ),
        ("map_phi_w_amplitude_deg.png", "φ_w amplitude"),
        ("map_alpha_amplitude_deg.png", "α amplitude"),
    ] {
        writeln!(w, "![{what}](img/stiffness-study/{file})\n\n*{what}.*\n").unwrap();
    }
    let net = maps.col("lift_per_power_n_per_w");
    for (name, pl) in [("net PL", net), ("PL₊", pl_positive(maps))] {
        match maps.best(&pl, lift) {
            Some((i, v)) => {
                let c = maps.coords(i);
                writeln!(w, "- best grid point with L̄ ≥ {} N for {name}: {} N/W at k_α = {}, k_φ = {} N·m/rad.", human(lift), human(v), human(c.0), human(c.1)).unwrap();
            }
            None => writeln!(w, "- no grid point reaches L̄ ≥ {} N.", human(lift)).unwrap(),
        }
    }
    s
}

impl Maps {
    fn coords(&self, i: usize) -> (f64, f64) {
        let nx = self.axes[0].n;
        (self.axes[0].value(i % nx), self.axes[1].value(i / nx))
    }

    fn amplitude(&self) -> f64 {
        Params::hawkmoth_benchmark().drive.amplitude_deg
    }
}

// ---------------------------------------------------------------- 2. optima

/// One optimum: its thorax, power convention, design and results (at the
/// study's numerics and at the file's).
struct Optimum {
    thorax: &'static str,
    power: &'static str,
    design: Vec<(DesignVariable, f64)>,
    /// The optimum in the optimizer's coordinates (a warm start).
    x: Vec<f64>,
    pl_study: f64,
    evaluations: usize,
    alternatives: usize,
    result: SimResult,
}

impl Optimum {
    fn pl(&self) -> f64 {
        let p = match self.power {
            "net" => self.result.mean_power_w,
            _ => self.result.mean_positive_power_w,
        };
        self.result.mean_lift_n / p
    }

    /// PL in the other convention.
    fn pl_other(&self) -> f64 {
        let p = match self.power {
            "net" => self.result.mean_positive_power_w,
            _ => self.result.mean_power_w,
        };
        self.result.mean_lift_n / p
    }

    fn get(&self, v: DesignVariable) -> Option<f64> {
        self.design.iter().find(|d| d.0 == v).map(|d| d.1)
    }
}

/// Optimise `thorax` for `power`, from `start` (the optimizer's
/// coordinates) or the file's start.
fn run_optimum(
    cfg: &Config,
    thorax: &'static str,
    power: &'static str,
    start: Option<Vec<f64>>,
) -> Res<Optimum> {
    let mut problem = load(&cfg.overrides(&[
        &format!("thorax.model={thorax}"),
        &format!("optimize.power={power}"),
    ]))?;
    let rigid = thorax == "rigid";
    if rigid {
        problem
            .optimize
            .as_mut()
            .unwrap()
            .variables
            .remove(&DesignVariable::KPhi);
    }
    let design = problem.design(None)?;
    let settings = Settings {
        method: Method::Global,
        budget: if rigid {
            cfg.budget_rigid
        } else {
            cfg.budget_compliant
        },
        seed: 1,
        start: start.or(design.start()),
        ..Settings::default()
    };
    let run = optimize(&design, &settings, None)?;
    let best = run.best_record().ok_or("no feasible design")?;
    let values = design.to_physical(&best.x);
    let vars: Vec<DesignVariable> = design.variables().iter().map(|v| v.0).collect();
    // The optimum at the problem file's own numerics.
    let mut params = design.params_at(&best.x);
    params.numerics = Params::hawkmoth_benchmark().numerics;
    Ok(Optimum {
        thorax,
        power,
        design: vars.into_iter().zip(values).collect(),
        x: best.x.clone(),
        pl_study: best.objective().unwrap_or(f64::NAN),
        evaluations: run.evaluations,
        alternatives: run.alternatives.len(),
        result: simulate(&params)?,
    })
}

fn optima_section(cfg: &Config, optima: &[Optimum], lift: f64, seconds: f64) -> String {
    let mut s = String::new();
    let w = &mut s;
    writeln!(w, "## 2. Best lift per power at L̄ ≥ {} N\n", human(lift)).unwrap();
    writeln!(
        w,
        "Each case optimised over its own variables with `Method::Global` (seed 1; budget {} rigid, {} compliant) \
         at {} strips × {} steps per cycle, then re-simulated at the file's numerics (50 strips, 400 steps), \
         which the table shows ({:.0} s for the four runs). The net-power runs start from the file's start point, the positive-power runs \
         from the same thorax's net optimum (a start kept from when the global method from the file's start point often ended in the stiff-k_φ basin under positive power; it no longer does, docs/optimizers.md). \
         PL is in the case's own convention (L̄/P̄ for net, L̄/P̄₊ for positive), 'other PL' in the other one; \
         lag is φ_w's first-harmonic lag behind the driver φ.\n",
        cfg.budget_rigid, cfg.budget_compliant, cfg.strips, cfg.steps, seconds
    )
    .unwrap();
    writeln!(w, "| power | thorax | k_α (N·m/rad) | k_φ (N·m/rad) | amplitude φ (°) | PL (N/W) | other PL (N/W) | PL at study numerics | L̄ (N) | P̄ (W) | P̄₊ (W) | φ_w amp (°) | α amp (°) | φ_w lag (°) | φ_w 3rd harm. (°) | evaluations | alternatives |").unwrap();
    writeln!(
        w,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    .unwrap();
    for o in optima {
        let r = &o.result;
        let k = |v| o.get(v).map_or("rigid".to_string(), human);
        writeln!(
            w,
            "| {} | {} | {} | {} | {:.1} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.1} | {:.1} | {:.1} | {:.2} | {} | {} |",
            o.power, o.thorax, k(DesignVariable::KAlpha), k(DesignVariable::KPhi),
            o.get(DesignVariable::Amplitude).unwrap_or(f64::NAN), o.pl(), o.pl_other(), o.pl_study,
            r.mean_lift_n, r.mean_power_w, r.mean_positive_power_w,
            r.amplitude_deg.phi_w, r.amplitude_deg.alpha, r.phase_lag_deg,
            harmonic_deg(&r.final_cycle.t_s, &r.final_cycle.phi_w, 3),
            o.evaluations, o.alternatives
        )
        .unwrap();
    }
    s
}

/// Amplitude (°) of harmonic `n` of a one-cycle signal sampled at `t`.
fn harmonic_deg(t: &[f64], x: &[f64], n: usize) -> f64 {
    let period = t[t.len() - 1] - t[0];
    let dt = period / (t.len() - 1) as f64;
    let (mut c, mut s) = (0.0, 0.0);
    for (&ti, &xi) in t.iter().zip(x).take(t.len() - 1) {
        let th = 2.0 * PI * n as f64 * (ti - t[0]) / period;
        c += xi * th.cos() * dt;
        s += xi * th.sin() * dt;
    }
    2.0 / period * c.hypot(s) * 180.0 / PI
}

// ---------------------------------------------------------------- 3. time histories

fn time_histories(optima: &[Optimum]) -> Res<String> {
    ensure_font()?;
    let mut s = String::from("## 3. Time histories of the optima\n\nFinal cycle at the file's numerics, t/T from the driver's cycle start; the data are `timeseries_<power>_<thorax>.csv` beside the figures (the columns of `flapopt simulate --out`).\n\n");
    for power in ["net", "positive"] {
        let pair: Vec<&Optimum> = optima.iter().filter(|o| o.power == power).collect();
        for o in &pair {
            let cols = timeseries_columns(&o.result.final_cycle);
            write_columns_csv(&img(&format!("timeseries_{power}_{}.csv", o.thorax)), &cols)?;
        }
        let file = format!("timeseries_{power}.png");
        draw_histories(&img(&file), power, &pair)?;
        writeln!(s, "![time histories, {power} power](img/stiffness-study/{file})\n\n*Optima for {power} power: rigid (blue) vs compliant thorax (orange); thin dashed: the driver angle φ (with the rigid thorax it is φ_w, hidden under it); grey: downstrokes (dφ/dt > 0). Panels: φ_w, α, lift, driver power.*\n")?;
    }
    Ok(s)
}

/// A curve: its legend label, colour, whether it is dashed, its points.
type Series = (String, RGBColor, bool, Vec<(f64, f64)>);

const COLOURS: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(230, 120, 20)];

fn draw_histories(path: &Path, power: &str, pair: &[&Optimum]) -> Res<()> {
    let root = BitMapBackend::new(path, (1000, 1100)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!("best PL at {power} power: rigid vs compliant thorax"),
        (FAMILY, 24),
    )?;
    let panels = root.split_evenly((4, 1));
    // Both optima share the driver's frequency and phase: one set of bands.
    let shade = pair
        .first()
        .map(|o| cycle_fraction_and_downstrokes(&o.result.final_cycle).1)
        .unwrap_or_default();
    type Get = fn(&flapopt::TimeSeries) -> Vec<f64>;
    let rows: [(&str, Get, Option<Get>); 4] = [
        (
            "flapping angle φ_w (°)",
            |t| t.phi_w.iter().map(|v| v.to_degrees()).collect(),
            Some(|t| t.phi.iter().map(|v| v.to_degrees()).collect()),
        ),
        (
            "root pitch α (°)",
            |t| t.alpha.iter().map(|v| v.to_degrees()).collect(),
            None,
        ),
        ("lift L (N)", |t| t.lift_n.clone(), None),
        ("driver power P (W)", |t| t.power_w.clone(), None),
    ];
    for (area, (label, get, driver)) in panels.iter().zip(rows) {
        let mut series: Vec<Series> = pair
            .iter()
            .zip(COLOURS)
            .flat_map(|(o, c)| {
                let ts = &o.result.final_cycle;
                let (x, _) = cycle_fraction_and_downstrokes(ts);
                let mut v = vec![(
                    o.thorax.to_string(),
                    c,
                    false,
                    x.iter().copied().zip(get(ts)).collect(),
                )];
                if let Some(d) = driver {
                    v.push((
                        format!("driver φ, {}", o.thorax),
                        c,
                        true,
                        x.iter().copied().zip(d(ts)).collect(),
                    ));
                }
                v
            })
            .collect();
        series.sort_by_key(|s| s.2); // the driver's dashed lines on top
        panel(area, label, &series, &shade)?;
    }
    root.present()?;
    Ok(())
}

fn panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    label: &str,
    series: &[Series],
    shade: &[(f64, f64)],
) -> Res<()> {
    let ys = series.iter().flat_map(|s| s.3.iter().map(|p| p.1));
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
        (l.min(y), h.max(y))
    });
    // Headroom above the data for the legend (upper right), so it never
    // hides a curve, as in the `simulate --plot` pictures.
    let span = (hi - lo).max(1e-12);
    let y = (lo - 0.08 * span)..(hi + 0.6 * span);
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(0f64..1.0, y.clone())?;
    chart
        .configure_mesh()
        .x_desc("t/T")
        .y_desc(label)
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .draw()?;
    draw_downstrokes(&mut chart, shade, y)?;
    for (name, c, dashed, pts) in series {
        let style = c.stroke_width(if *dashed { 1 } else { 3 });
        let drawn = match dashed {
            true => chart.draw_series(DashedLineSeries::new(pts.clone(), 6, 4, style))?,
            false => chart.draw_series(LineSeries::new(pts.clone(), style))?,
        };
        drawn
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

// ---------------------------------------------------------------- 4. what the model says

/// The flapping-axis inertia at rest: structural and with added mass.
fn inertia(p: &Params) -> Res<(f64, f64)> {
    let model = Model::new(p)?;
    let z = DofVec::zeros();
    Ok((
        model.mass_matrix(&z)[(dof::PHI_W, dof::PHI_W)],
        model.acceleration_jacobian(&z, &z)[(dof::PHI_W, dof::PHI_W)],
    ))
}

/// Reported by the paper (docs/model.md §6): PL ignoring and considering the
/// thoracic muscle, and P̄ ignoring it (W).
const PAPER_PL: (f64, f64) = (0.300, 0.282);
const PAPER_P_RIGID: f64 = 0.09;

fn find<'a>(optima: &'a [Optimum], power: &str, thorax: &str) -> Res<&'a Optimum> {
    Ok(optima
        .iter()
        .find(|o| o.power == power && o.thorax == thorax)
        .ok_or("missing optimum")?)
}

/// The compliant optimum's PL over the rigid one's, in % (for `power`).
fn gain(optima: &[Optimum], power: &str) -> Res<f64> {
    Ok((find(optima, power, "compliant")?.pl() / find(optima, power, "rigid")?.pl() - 1.0) * 100.0)
}

fn recovered(r: &SimResult) -> f64 {
    (r.mean_positive_power_w - r.mean_power_w) / r.mean_positive_power_w * 100.0
}

/// The shipped benchmark design at the file's numerics, rigid and compliant.
fn benchmark() -> Res<Vec<SimResult>> {
    ["rigid", "compliant"]
        .iter()
        .map(|t| Ok(simulate(&load(&[format!("thorax.model={t}")])?.params)?))
        .collect()
}

fn conclusions(optima: &[Optimum], benchmark: &[SimResult]) -> Res<String> {
    let p = Params::hawkmoth_benchmark();
    let (i_s, i_a) = inertia(&p)?;
    let w2 = (2.0 * PI * p.drive.frequency_hz).powi(2);
    let k_phi_min = ProblemFile::hawkmoth_benchmark()
        .optimize
        .and_then(|o| o.variables.get(&DesignVariable::KPhi).map(|v| v.min))
        .unwrap_or(f64::NAN);
    let mut s = String::new();
    let w = &mut s;
    writeln!(w, "## 4. What the model says about the thorax spring\n")?;
    writeln!(
        w,
        "Flapping inertia of the wing at rest I = {:.3e} kg·m² (I_a = {:.3e} with added mass), so I(2πf)² = {:.2e} N·m/rad \
         ({:.2e} with added mass); the super-harmonic bands k_φ ≈ I(2πnf)² are n = 3: {:.2e}–{:.2e}, n = 5: {:.2e}–{:.2e}.\n",
        i_s, i_a, i_s * w2, i_a * w2, i_s * 9.0 * w2, i_a * 9.0 * w2, i_s * 25.0 * w2, i_a * 25.0 * w2
    )?;
    for power in ["net", "positive"] {
        let rigid = find(optima, power, "rigid")?;
        let comp = find(optima, power, "compliant")?;
        let k = comp.get(DesignVariable::KPhi).unwrap_or(f64::NAN);
        let (r, c) = (&rigid.result, &comp.result);
        let amp = |o: &Optimum| o.get(DesignVariable::Amplitude).unwrap_or(f64::NAN);
        let gain = gain(optima, power)?;
        let verdict = match gain {
            g if g > 1.0 => "raises",
            g if g < -1.0 => "lowers",
            _ => "does not measurably change (within the ~1 % seed spread of docs/optimizers.md)",
        };
        let f_ratio = |i: f64| (k / i).sqrt() / (2.0 * PI * p.drive.frequency_hz);
        writeln!(
            w,
            "- **{power} power**: the thorax spring {verdict} the best lift per power: compliant {:.4} N/W, rigid {:.4} N/W ({gain:+.1} %). \
             The compliant optimum's k_φ = {} N·m/rad is {:.0}–{:.0} × I(2πf)²: φ_w's natural frequency on the spring is {:.1}–{:.1} f \
             (the resonances are at 1, 3, 5, … f). φ_w lags φ by {:.1}°, its amplitude is {:.1}° on a driver amplitude of {:.1}° \
             (the rigid optimum flaps at {:.1}°), and its third harmonic is {:.2}° (rigid {:.2}°). \
             L̄ {:.4} vs {:.4} N, P̄ {:.4} vs {:.4} W, P̄₊ {:.4} vs {:.4} W (compliant vs rigid). \
             The negative driver work (P̄₊ − P̄, recovered under net power, lost under P̄₊) is {:.1} % of P̄₊ for the compliant optimum and {:.1} % for the rigid one.",
            comp.pl(), rigid.pl(), human(k), k / (i_a * w2), k / (i_s * w2), f_ratio(i_a), f_ratio(i_s),
            c.phase_lag_deg, c.amplitude_deg.phi_w, amp(comp), amp(rigid),
            harmonic_deg(&c.final_cycle.t_s, &c.final_cycle.phi_w, 3), harmonic_deg(&r.final_cycle.t_s, &r.final_cycle.phi_w, 3),
            c.mean_lift_n, r.mean_lift_n, c.mean_power_w, r.mean_power_w, c.mean_positive_power_w, r.mean_positive_power_w,
            recovered(c), recovered(r)
        )?;
        let energy = if recovered(c) < recovered(r) {
            format!(" The spring, not the driver, takes up and returns the wing's kinetic energy at stroke reversal: the driver's negative work falls from {:.1} % to {:.1} % of P̄₊, which matters most where it is not recovered (P̄₊).", recovered(r), recovered(c))
        } else {
            String::new()
        };
        let bound = if k <= 1.01 * k_phi_min {
            format!(" This k_φ is on the lower bound {} of the `[optimize]` box: the optimum wants a softer spring, closer to the primary resonance, where the file's comment explains why the box stops (the gain there hinges on the quasi-steady damping).", human(k_phi_min))
        } else {
            String::new()
        };
        let why = if f_ratio(i_a) < 2.0 {
            format!("Why: k_φ sits just above the primary φ_w resonance, so the spring amplifies the stroke (φ_w/φ = {:.2}) and the driver moves less for the same wing stroke; the wing lags and carries a third harmonic, and the lift is reached with a {:.1}° stroke instead of the rigid optimum's {:.1}°.{energy}{bound}", c.amplitude_deg.phi_w / amp(comp), c.amplitude_deg.phi_w, amp(rigid))
        } else if f_ratio(i_a) < 3.0 {
            format!("Why: k_φ lies between the primary and the third-harmonic φ_w resonances (natural frequency {:.1}–{:.1} f): the spring still amplifies the stroke (φ_w/φ = {:.2}), so the driver moves less ({:.1}° against the rigid optimum's {:.1}°) for a {:.1}° wing stroke, and the nearness of 3f gives φ_w a third harmonic of {:.2}°.{energy}{bound}", f_ratio(i_a), f_ratio(i_s), c.amplitude_deg.phi_w / amp(comp), amp(comp), amp(rigid), c.amplitude_deg.phi_w, harmonic_deg(&c.final_cycle.t_s, &c.final_cycle.phi_w, 3))
        } else {
            format!("Why: the best k_φ is stiff (far above the 1f and 3f resonances), φ_w follows φ (φ_w/φ = {:.2}) and the optimum is in effect the rigid one.{energy}", c.amplitude_deg.phi_w / amp(comp))
        };
        writeln!(w, "  {why}")?;
    }
    let net_c = find(optima, "net", "compliant")?;
    let pos_c = find(optima, "positive", "compliant")?;
    writeln!(
        w,
        "- Cross-check of the conventions: the net-power compliant optimum has PL₊ = {:.4} N/W, the positive-power compliant optimum {:.4} N/W; \
         the positive-power rigid optimum {:.4} N/W.",
        net_c.pl_other(), pos_c.pl(), find(optima, "positive", "rigid")?.pl()
    )?;
    let (br, bc) = (&benchmark[0], &benchmark[1]);
    writeln!(
        w,
        "\n**Against the paper (docs/model.md §6, docs/reproduction.md).** At the benchmark's own design (k_α = {}, k_φ = {} N·m/rad, {}°; \
         not an optimum) the model gives PL = {:.3} N/W rigid and {:.3} N/W compliant (ratio {:.3}); the paper reports {:.3} and {:.3} (ratio {:.3}). \
         The direction {}, the size does not: our P̄ is higher than the paper's ({:.3} W against {:.3} W rigid), \
         and the shipped k_φ = 3e-2 is our ×100 reading of a printed value that would put the wing far above its φ_w resonance. \
         The paper does not optimise the springs: at its fixed design the model also finds the spring costing lift per power, while at each thorax's own optimum (above) the spring changes the best PL by {:+.1} % (net) and {:+.1} % (positive); that is our model's answer, with no coefficient tuned to the paper.",
        human(p.hinge.k_alpha_nm_per_rad), human(p.thorax.k_phi_nm_per_rad), human(p.drive.amplitude_deg),
        br.lift_per_power_n_per_w, bc.lift_per_power_n_per_w, bc.lift_per_power_n_per_w / br.lift_per_power_n_per_w,
        PAPER_PL.0, PAPER_PL.1, PAPER_PL.1 / PAPER_PL.0,
        if (bc.lift_per_power_n_per_w < br.lift_per_power_n_per_w) == (PAPER_PL.1 < PAPER_PL.0) { "agrees" } else { "disagrees" },
        br.mean_power_w, PAPER_P_RIGID, gain(optima, "net")?, gain(optima, "positive")?
    )?;
    Ok(s)
}

// ---------------------------------------------------------------- main

fn main() -> Res<()> {
    let quick = std::env::args().any(|a| a == "--quick");
    let cfg = Config::new(quick);
    let started = Instant::now();
    std::fs::create_dir_all(IMG)?;
    let base = load(&cfg.overrides(&[]))?;
    let lift = min_lift(&base);
    let maps = run_maps(&cfg, base)?;
    let t_opt = Instant::now();
    let mut optima: Vec<Optimum> = Vec::new();
    for power in ["net", "positive"] {
        for thorax in ["rigid", "compliant"] {
            // Positive power starts from the same thorax's net optimum.
            let start = find(&optima, "net", thorax).ok().map(|o| o.x.clone());
            optima.push(run_optimum(&cfg, thorax, power, start)?);
        }
    }
    let opt_seconds = t_opt.elapsed().as_secs_f64();
    let mut doc = String::from("# Root- and thorax-stiffness study (hawkmoth benchmark)\n\n");
    let body = [
        maps_section(&maps, lift, &cfg),
        optima_section(&cfg, &optima, lift, opt_seconds),
        time_histories(&optima)?,
        conclusions(&optima, &benchmark()?)?,
    ];
    writeln!(
        doc,
        "Generated by `cargo run --release --example stiffness_study` (do not edit: the text lives in `examples/stiffness_study.rs`); \
         this run took {:.0} s on {} threads (load average {}).{}\n",
        started.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
        load_average(),
        if quick { " **Quick run (coarse numerics, small grid): development only.**" } else { "" }
    )?;
    for b in body {
        doc.push_str(&b);
        doc.push('\n');
    }
    std::fs::write(DOC, doc)?;
    println!("wrote {DOC} in {:.0} s", started.elapsed().as_secs_f64());
    Ok(())
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".to_string())
}
