//! Orthogonal collocation against Newmark shooting for the Floquet verdict
//! (docs/numerics.md, *Collocation against Newmark shooting*): `cargo run
//! --release --example collocation_study [repetitions]` (default 3; times
//! are medians over the repetitions).
//!
//! # The collocation equations
//!
//! The periodic orbit of the implicit second-order equations
//! f(w, ẇ, ẅ; t) = 0 (docs/model.md §5, [`Dynamics`]) is the periodic
//! solution of the first-order system x = (w, v), ẇ = v, f(w, v, v̇; t) = 0.
//! The cycle [0, T] is cut into N equal intervals of length h. On
//! interval i, from its mesh value x_i = (w_i, v_i), the collocation
//! polynomial of degree m + 1 in w is fixed by its accelerations a_ij at
//! the m Gauss–Legendre points t_i + c_j h (the unknowns); with the Gauss
//! Runge–Kutta matrix A (a_jl = ∫₀^{c_j} ℓ_l, ℓ_l the Lagrange basis on the
//! c's) and weights b its values there are
//!
//!   V_ij = v_i + h Σ_l A_jl a_il,   W_ij = w_i + h c_j v_i + h² Σ_l (A²)_jl a_il,
//!
//! and the collocation and continuity equations are
//!
//!   F_ij = f(W_ij, V_ij, a_ij; t_i + c_j h) = 0,
//!   w_{i+1} = w_i + h v_i + h² Σ_l (bᵀA)_l a_il,   v_{i+1} = v_i + h Σ_l b_l a_il,
//!
//! with x_N = x_0 (periodicity; the equations are forced, so no phase
//! condition). This is m-stage Gauss collocation, the method of AUTO-07p,
//! MatCont and BifurcationKit's `PeriodicOrbitOCollProblem` (de Boor &
//! Swartz 1973; Doedel, Keller & Kernévez 1991): order 2m at the mesh
//! points, and its stability function is the (m, m) Padé approximant of
//! e^z.
//!
//! # Newton with condensation
//!
//! Newton's method on all the equations at once, linearised with the exact
//! partial derivatives of [`Dynamics::tangent`] at every collocation point:
//! on interval i, J_i δa_i + B_i δx_i = −F_i with the (7m × 7m) block J_i
//! (blocks δ_jl ∂f/∂ẅ + h A_jl ∂f/∂ẇ + h² (A²)_jl ∂f/∂w at point j) and
//! B_i (blocks ∂f/∂w, ∂f/∂ẇ + h c_j ∂f/∂w). Eliminating δa_i (the
//! condensation of the interval unknowns) leaves
//!
//!   δx_{i+1} = T_i δx_i + r_i,   T_i = E − G J_i⁻¹ B_i,   r_i = Φ_i − G J_i⁻¹ F_i − x_{i+1},
//!
//! E, G the continuity equations' coefficients of x_i and a_i and Φ_i
//! their right-hand side. The periodic condition gives
//! (I − M) δx_0 = R with M = T_{N−1} ⋯ T_0 and R the accumulated r; a
//! forward sweep returns every δx_i and δa_i. M is the product of the
//! interval transfer matrices: at the solution it is the monodromy of the
//! collocation orbit, whose eigenvalues are its Floquet multipliers (the
//! standard approach of AUTO, which condenses the same way). They are
//! analysed by [`analyse`] exactly as the Newmark monodromy is (the
//! in-plane pair excluded).
//!
//! Newton starts from the default solver's periodic orbit at the file's
//! steps ([`flapopt::simulate`], its final cycle interpolated linearly),
//! and stops when the scaled correction is below 1e-7. Each iteration
//! costs N·m residuals and tangents. The cycle means L̄ and P̄ are the Gauss
//! sums Σ_ij h b_j L(t_ij) / T of the same points.
//!
//! # What is compared
//!
//! Newmark shooting at N = 400 … 12 800 steps per cycle from the same
//! periodic state ([`steady_state_from`], the file's solver) against
//! collocation with m = 3 and 4 on uniform meshes of N intervals per
//! period, over the whole period and (`coll. T/2`) over its first half
//! with the end condition x(T/2) = R̂ x(0) of the half-period symmetry
//! ([`Dynamics::half_period_reflection`], R̂ = diag(R, R)), whose full-cycle
//! monodromy is (R̂ M_h)², M_h the half period's product: the largest multiplier
//! (in-plane pair excluded), L̄, P̄, the wall time (median of the
//! repetitions), the tangent evaluations and the iterations (Newmark: the
//! shooting's cycles; collocation: Newton's iterations).
use std::path::Path;
use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use flapopt::integrate::dynamics::Dynamics;
use flapopt::integrate::floquet::analyse;
use flapopt::integrate::periodic::{steady_state_from, Scale};
use flapopt::integrate::state::{Monodromy, NX};
use flapopt::physics::model::Model;
use flapopt::physics::{dof, DofVec, NDOF};
use flapopt::problem::ProblemFile;

/// An m-point Gauss–Legendre collocation tableau on [0, 1].
struct Tableau {
    c: Vec<f64>,
    b: Vec<f64>,
    /// The Runge–Kutta matrix A, a_jl = ∫₀^{c_j} ℓ_l(s) ds.
    a: DMatrix<f64>,
}

/// P_m(z) and P_m'(z).
fn legendre(m: usize, z: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, z);
    for k in 1..m {
        let p2 = ((2 * k + 1) as f64 * z * p1 - k as f64 * p0) / (k + 1) as f64;
        (p0, p1) = (p1, p2);
    }
    (p1, m as f64 * (z * p1 - p0) / (z * z - 1.0))
}

impl Tableau {
    fn gauss(m: usize) -> Tableau {
        let mut nodes: Vec<(f64, f64)> = (0..m)
            .map(|i| {
                let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (m as f64 + 0.5)).cos();
                for _ in 0..100 {
                    let (p, dp) = legendre(m, z);
                    z -= p / dp;
                    if (p / dp).abs() < 1e-16 {
                        break;
                    }
                }
                let dp = legendre(m, z).1;
                ((1.0 + z) / 2.0, 1.0 / ((1.0 - z * z) * dp * dp))
            })
            .collect();
        nodes.sort_by(|x, y| x.0.total_cmp(&y.0));
        let (c, b): (Vec<f64>, Vec<f64>) = nodes.into_iter().unzip();
        let lagrange = |l: usize, s: f64| {
            (0..m)
                .filter(|&k| k != l)
                .map(|k| (s - c[k]) / (c[l] - c[k]))
                .product::<f64>()
        };
        // ℓ_l has degree m − 1: the m-point rule on [0, c_j] is exact.
        let a = DMatrix::from_fn(m, m, |j, l| {
            c[j] * (0..m).map(|k| b[k] * lagrange(l, c[j] * c[k])).sum::<f64>()
        });
        for (row, cj) in a.row_iter().zip(&c) {
            let sum: f64 = row.sum();
            assert!(
                (sum - cj).abs() < 1e-14,
                "Gauss tableau: row sum {sum} ≠ c {cj}"
            );
        }
        Tableau { c, b, a }
    }
}

/// A collocation orbit: the mesh values x_i = (w_i, v_i) and each
/// interval's accelerations a_ij (7m, point by point).
#[derive(Clone)]
struct Orbit {
    x: Vec<DVector<f64>>,
    a: Vec<DVector<f64>>,
}

/// The converged collocation orbit, its monodromy and what it cost.
struct Solved {
    orbit: Orbit,
    monodromy: Monodromy,
    iterations: usize,
    tangents: usize,
}

/// Gauss collocation on a uniform mesh over one period, or over its first
/// half for a symmetric orbit.
struct Collocation<'a> {
    model: &'a Model,
    tab: Tableau,
    /// The intervals solved (half the mesh's on the half period).
    n: usize,
    h: f64,
    /// The end condition x_n = P x_0: P = I over the period, the reflection
    /// R̂ = diag(R, R) over the half period (x(T/2) = R̂ x(0)).
    mirror: DMatrix<f64>,
    half: bool,
    a2: DMatrix<f64>,
    /// (bᵀA)_l.
    ba: Vec<f64>,
}

/// The state (w, ẇ, ẅ) at one collocation point.
type Point = (DofVec, DofVec, DofVec);

impl<'a> Collocation<'a> {
    /// m points per interval, `n` intervals per period; `half`: the
    /// symmetric orbit on the half period ([`Dynamics::half_period_reflection`]).
    fn new(model: &'a Model, m: usize, n: usize, half: bool) -> Self {
        assert!(
            !model.pinned(),
            "the study treats compliant thoraxes (every coordinate free)"
        );
        let tab = Tableau::gauss(m);
        let a2 = &tab.a * &tab.a;
        let ba = (0..m)
            .map(|l| (0..m).map(|j| tab.b[j] * tab.a[(j, l)]).sum())
            .collect();
        let mirror = match (half, model.half_period_reflection()) {
            (true, Some(r)) => DMatrix::from_diagonal(&DVector::from_iterator(
                NX,
                r.iter().chain(r.iter()).copied(),
            )),
            (true, None) => panic!("the equations have no half-period symmetry"),
            (false, _) => DMatrix::identity(NX, NX),
        };
        Collocation {
            model,
            h: model.period() / n as f64,
            tab,
            n: if half { n / 2 } else { n },
            mirror,
            half,
            a2,
            ba,
        }
    }

    fn m(&self) -> usize {
        self.tab.c.len()
    }

    /// The time of point j of interval i.
    fn time(&self, i: usize, j: usize) -> f64 {
        (i as f64 + self.tab.c[j]) * self.h
    }

    /// The points of one interval from its mesh value and accelerations.
    fn points(&self, x: &DVector<f64>, a: &DVector<f64>) -> Vec<Point> {
        let h = self.h;
        let w0 = DofVec::from_fn(|k, _| x[k]);
        let v0 = DofVec::from_fn(|k, _| x[NDOF + k]);
        let acc = |l: usize| DofVec::from_fn(|k, _| a[NDOF * l + k]);
        (0..self.m())
            .map(|j| {
                let (mut v, mut w) = (v0, w0 + v0 * (h * self.tab.c[j]));
                for l in 0..self.m() {
                    v += acc(l) * (h * self.tab.a[(j, l)]);
                    w += acc(l) * (h * h * self.a2[(j, l)]);
                }
                (w, v, acc(j))
            })
            .collect()
    }

    /// One Newton step on all the collocation equations; returns the
    /// updated orbit, the scaled size of the correction and the full
    /// cycle's monodromy at the orbit it started from.
    fn newton_step(&self, o: &Orbit, tangents: &mut usize) -> Option<(Orbit, f64, DMatrix<f64>)> {
        let (m, h, nm) = (self.m(), self.h, NDOF * self.m());
        let mut lin = Vec::with_capacity(self.n);
        for i in 0..self.n {
            let (mut jm, mut bm) = (DMatrix::zeros(nm, nm), DMatrix::zeros(nm, NX));
            let mut f = DVector::zeros(nm);
            for (j, (w, v, a)) in self.points(&o.x[i], &o.a[i]).iter().enumerate() {
                let d = self.model.input(self.time(i, j));
                f.rows_mut(NDOF * j, NDOF)
                    .copy_from(&Dynamics::residual(self.model, &d, w, v, a));
                let t = Dynamics::tangent(self.model, w, v, a);
                *tangents += 1;
                for l in 0..m {
                    let mut block =
                        t.f_wd * (h * self.tab.a[(j, l)]) + t.f_w * (h * h * self.a2[(j, l)]);
                    if j == l {
                        block += t.f_wdd;
                    }
                    jm.view_mut((NDOF * j, NDOF * l), (NDOF, NDOF))
                        .copy_from(&block);
                }
                bm.view_mut((NDOF * j, 0), (NDOF, NDOF)).copy_from(&t.f_w);
                bm.view_mut((NDOF * j, NDOF), (NDOF, NDOF))
                    .copy_from(&(t.f_wd + t.f_w * (h * self.tab.c[j])));
            }
            let lu = jm.lu();
            let (y, z) = (lu.solve(&bm)?, lu.solve(&f)?);
            // G (14 × 7m): h² (bᵀA)_l in the w rows, h b_l in the v rows.
            let g = |q: &DMatrix<f64>| {
                let mut out = DMatrix::zeros(NX, q.ncols());
                for l in 0..m {
                    let rows = q.rows(NDOF * l, NDOF);
                    let mut w = out.rows_mut(0, NDOF);
                    w += rows * (h * h * self.ba[l]);
                    let mut v = out.rows_mut(NDOF, NDOF);
                    v += rows * (h * self.tab.b[l]);
                }
                out
            };
            let mut e = DMatrix::identity(NX, NX);
            e.view_mut((0, NDOF), (NDOF, NDOF)).fill_with_identity();
            e.view_mut((0, NDOF), (NDOF, NDOF)).scale_mut(h);
            let zm = DMatrix::from_column_slice(nm, 1, z.as_slice());
            let next = if i + 1 == self.n {
                &self.mirror * &o.x[0]
            } else {
                o.x[i + 1].clone()
            };
            let r = &e * &o.x[i]
                + g(&DMatrix::from_column_slice(nm, 1, o.a[i].as_slice())).column(0)
                - g(&zm).column(0)
                - next;
            lin.push((e - g(&y), r, y, z));
        }
        let (mut mono, mut acc) = (DMatrix::identity(NX, NX), DVector::zeros(NX));
        for (t, r, _, _) in &lin {
            mono = t * mono;
            acc = t * acc + r;
        }
        let mut dx = (&self.mirror - &mono).lu().solve(&acc)?;
        let scale = Scale::of(self.model);
        let (mut next, mut size) = (o.clone(), 0.0_f64);
        for (i, (t, r, y, z)) in lin.iter().enumerate() {
            let da = -(z + y * &dx);
            for k in 0..NX {
                size = size.max((dx[k] / scale.factor(k)).abs());
            }
            for (k, d) in da.iter().enumerate() {
                let u = if k % NDOF == dof::U { scale.span } else { 1.0 };
                size = size.max((d / (u * scale.rate * scale.rate)).abs());
            }
            next.x[i] += &dx;
            next.a[i] += da;
            dx = t * dx + r;
        }
        // The full cycle: (R̂ M_h)² on the half period (the second half is
        // the first reflected).
        let once = &self.mirror * mono;
        let full = if self.half { &once * &once } else { once };
        size.is_finite().then_some((next, size, full))
    }

    /// Newton to a scaled correction below `tol` (at most 15 iterations).
    fn solve(&self, mut o: Orbit, tol: f64) -> Option<Solved> {
        let mut tangents = 0;
        for iterations in 1..=15 {
            let (next, size, mono) = self.newton_step(&o, &mut tangents)?;
            o = next;
            if size < tol {
                return Some(Solved {
                    orbit: o,
                    monodromy: Monodromy::from_fn(|i, j| mono[(i, j)]),
                    iterations,
                    tangents,
                });
            }
        }
        None
    }

    /// L̄ and P̄ by the Gauss sums over the collocation points.
    fn means(&self, o: &Orbit) -> (f64, f64) {
        let (mut lift, mut power) = (0.0, 0.0);
        for i in 0..self.n {
            for (j, (w, v, a)) in self.points(&o.x[i], &o.a[i]).iter().enumerate() {
                let d = self.model.input(self.time(i, j));
                let f = self.model.forces(&d, w, v, a);
                lift += self.tab.b[j] * f.lift.iter().sum::<f64>();
                power += self.tab.b[j] * self.model.power(&d, w, v, &f).driver;
            }
        }
        (lift / self.n as f64, power / self.n as f64)
    }

    /// The start: the mesh values and accelerations of a Newmark cycle
    /// (`states` at t = 0, Δt, …, T), interpolated linearly.
    fn start(&self, states: &[Point], dt: f64) -> Orbit {
        let at = |t: f64| {
            let k = ((t / dt).floor() as usize).min(states.len() - 2);
            let s = t / dt - k as f64;
            let (p, q) = (&states[k], &states[k + 1]);
            (p.0.lerp(&q.0, s), p.1.lerp(&q.1, s), p.2.lerp(&q.2, s))
        };
        let x = (0..self.n)
            .map(|i| {
                let (w, v, _) = at(i as f64 * self.h);
                DVector::from_iterator(NX, w.iter().chain(v.iter()).copied())
            })
            .collect();
        let a = (0..self.n)
            .map(|i| {
                DVector::from_iterator(
                    NDOF * self.m(),
                    (0..self.m())
                        .flat_map(|j| at(self.time(i, j)).2.iter().copied().collect::<Vec<_>>()),
                )
            })
            .collect();
        Orbit { x, a }
    }
}

/// The median of `reps` runs of `f` (ms) and its last value.
fn timed<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let t0 = Instant::now();
        last = Some(f());
        times.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    (
        times[times.len() / 2],
        last.expect("at least one repetition"),
    )
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    // (name, problem file, design: k_α, k_φ, amplitude; None: the file's).
    type Design = (&'static str, Option<&'static str>, Option<(f64, f64, f64)>);
    let designs: [Design; 6] = [
        ("benchmark file design", None, None),
        ("RoboBee file design", Some("problems/robobee.toml"), None),
        (
            "Nano Hummingbird file design",
            Some("problems/nano_hummingbird.toml"),
            None,
        ),
        (
            "benchmark optimum",
            None,
            Some((3.3617720e-4, 1.01936107e-2, 51.541654)),
        ),
        (
            "RoboBee optimum",
            Some("problems/robobee.toml"),
            Some((3.8437822e-6, 3.3709176e-5, 20.0)),
        ),
        (
            "Nano Hummingbird optimum",
            Some("problems/nano_hummingbird.toml"),
            Some((
                1.401308019763772e-3,
                2.9964081856424178e-2,
                55.98750434800276,
            )),
        ),
    ];
    println!("medians of {reps} runs; ms wall time on this machine");
    for (name, file, design) in designs {
        let mut p = ProblemFile::load(file.map(Path::new), &[])
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .params;
        if let Some((k_alpha, k_phi, amplitude)) = design {
            p.hinge.k_alpha_nm_per_rad = k_alpha;
            p.thorax.k_phi_nm_per_rad = k_phi;
            p.drive.amplitude_deg = amplitude;
        }
        p.numerics.allow_suspect = true;
        let model = Model::new(&p).expect("valid design");
        let (cold_ms, r) = timed(reps, || {
            flapopt::simulate(&p).expect("the default solver converges")
        });
        println!(
            "\n{name} (k_α {:e}, k_φ {:e}, {}°, ζ_s {}): default solver at {} steps {cold_ms:.0} ms, \
             |μ| {:.4} (at {} steps)",
            p.hinge.k_alpha_nm_per_rad,
            p.thorax.k_phi_nm_per_rad,
            p.drive.amplitude_deg,
            p.wing.structural_damping_ratio,
            r.stats.steps_per_cycle,
            r.stability.max_floquet_modulus,
            r.stability.verdict_steps,
        );
        let orbit = (
            DofVec::from(r.periodic_state.w),
            DofVec::from(r.periodic_state.wd),
        );
        let march = r
            .final_march
            .0
            .as_deref()
            .expect("the default solver keeps its cycle");
        let states: Vec<Point> = std::iter::once(&march.start)
            .chain(&march.states)
            .map(|s| (s.w, s.wd, s.wdd))
            .collect();
        let dt = model.period() / r.stats.steps_per_cycle as f64;
        println!("  method        setting     max |μ|   L̄ (N)           P̄ (W)           ms     tangents  iterations");
        for steps in [400, 800, 1600, 3200, 6400, 12800] {
            let mut set = flapopt::simulate::settings(&p);
            set.steps_per_cycle = steps;
            let (ms, got) = timed(reps, || steady_state_from(&model, &set, Some(&orbit)));
            match got {
                Ok(q) => {
                    let mu = q.monodromy.as_ref().map_or(f64::NAN, |(m, _)| {
                        analyse(&Scale::of(&model).monodromy(m)).max_floquet_modulus
                    });
                    let s = q.cycle.series(&model);
                    println!(
                        "  Newmark       N = {steps:<6}  {mu:.5}  {:.10e}  {:.10e}  {ms:>6.0}  {:>8}  {:>6}",
                        flapopt::simulate::mean(&s.lift_n),
                        flapopt::simulate::mean(&s.power_w),
                        q.stats.jacobians,
                        q.stats.cycles,
                    );
                }
                Err(e) => println!("  Newmark       N = {steps:<6}  fails: {e:?}"),
            }
        }
        for half in [false, true] {
            let method = if half { "coll. T/2" } else { "collocation" };
            for m in [3, 4] {
                for n in [50, 100, 200, 400] {
                    let c = Collocation::new(&model, m, n, half);
                    let (ms, got) = timed(reps, || c.solve(c.start(&states, dt), 1e-7));
                    match got {
                        Some(s) => {
                            let mu = analyse(&Scale::of(&model).monodromy(&s.monodromy))
                                .max_floquet_modulus;
                            let (lift, power) = c.means(&s.orbit);
                            println!(
                                "  {method:<13} m {m}, N {n:<4} {mu:.5}  {lift:.10e}  {power:.10e}  {ms:>6.0}  {:>8}  {:>6}",
                                s.tangents, s.iterations
                            );
                        }
                        None => println!(
                            "  {method:<13} m {m}, N {n:<4} Newton fails from the default orbit"
                        ),
                    }
                }
            }
        }
    }
}
