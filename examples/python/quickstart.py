"""flapopt from Python: simulate, optimise for a lift, plot the lift trace and
a small k_α × k_φ map.

    pip install ./python            # once (builds the Rust extension)
    python examples/python/quickstart.py [--full] [--out DIR]

Coarse numerics by default (10 strips, 100 steps per cycle: a few seconds on
2 cores); --full uses the problem's own. Plots need matplotlib (skipped with
a note when it is missing).
"""

import argparse
import time
from pathlib import Path

import numpy as np

import flapopt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="the problem's own numerics")
    ap.add_argument("--out", type=Path, default=Path("."), help="where the PNGs go")
    ap.add_argument("--budget", type=int, default=24, help="simulations of the optimisation")
    args = ap.parse_args()

    problem = flapopt.Problem.benchmark()
    if not args.full:
        problem.set("numerics.strips", 10)
        problem.set("numerics.steps_per_cycle", 100)

    # One simulation: cycle means, stability, the final cycle's time series.
    problem.set("hinge.k_alpha_nm_per_rad", 7e-4)
    r = problem.simulate()
    print(f"simulate: L = {r.mean_lift_n:.4f} N, P = {r.mean_power_w:.4f} W, "
          f"PL = {r.lift_per_power_n_per_w:.3f} N/W, orbit {r.verdict}, {r.cycles} cycles")

    # Optimise lift per power at a mean lift of at least 0.018 N.
    def progress(record):
        if record["feasible"]:
            print(f"  evaluation {record['evaluation']:3d}: PL {record['lift_per_power_n_per_w']:.4f} N/W")

    t0 = time.perf_counter()
    run = problem.optimize(method="surrogate", budget=args.budget, seed=1, min_lift=0.018, callback=progress)
    print(f"optimize: {run.evaluations} simulations in {time.perf_counter() - t0:.1f} s, stopped by {run.stop_reason}")
    if run.best is not None:
        best = run.best
        print("  best:", ", ".join(f"{k} = {v:.4g}" for k, v in best["variables"].items()),
              f"-> PL {best['lift_per_power_n_per_w']:.4f} N/W, L = {best['result'].mean_lift_n:.4f} N")

    # A small k_α × k_φ map (x fastest; reshape to (ny, nx)).
    t0 = time.perf_counter()
    grid = problem.sweep(x=("k_alpha_nm_per_rad", 1e-4, 3e-3, 7, "log"),
                         y=("k_phi_nm_per_rad", 4e-3, 2e-2, 5, "log"))
    pl = grid["lift_per_power_n_per_w"].reshape(grid["shape"])
    print(f"sweep: {pl.size} points in {time.perf_counter() - t0:.1f} s, "
          f"best PL {np.nanmax(pl):.4f} N/W, {sum(f is not None for f in grid['failure'])} failed")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plots")
        return
    args.out.mkdir(parents=True, exist_ok=True)
    ts = r.timeseries
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(ts["t_s"] * 1e3, ts["lift_n"] * 1e3, label="lift")
    ax.plot(ts["t_s"] * 1e3, ts["lift_added_mass_n"] * 1e3, "--", label="added mass part")
    ax.axhline(r.mean_lift_n * 1e3, color="k", lw=0.8, label="mean")
    ax.set(xlabel="t (ms)", ylabel="lift (mN)", title="Final cycle, k_α = 7e-4 N·m/rad")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out / "quickstart_lift.png", dpi=120)

    ka = grid["k_alpha_nm_per_rad"].reshape(grid["shape"])
    kp = grid["k_phi_nm_per_rad"].reshape(grid["shape"])
    fig, ax = plt.subplots(figsize=(6, 4))
    mesh = ax.pcolormesh(ka, kp, pl, shading="nearest")
    lift = grid["mean_lift_n"].reshape(grid["shape"])
    ax.contour(ka, kp, lift, levels=[0.018], colors="w")
    ax.set(xscale="log", yscale="log", xlabel="k_α (N·m/rad)", ylabel="k_φ (N·m/rad)",
           title="lift per power (N/W); white: L = 0.018 N")
    fig.colorbar(mesh)
    fig.tight_layout()
    fig.savefig(args.out / "quickstart_map.png", dpi=120)
    print(f"wrote {args.out / 'quickstart_lift.png'} and {args.out / 'quickstart_map.png'}")


if __name__ == "__main__":
    main()
