#!/usr/bin/env python3
"""SciPy's SLSQP on the Hock-Schittkowski problems of flapopt's test suite.

The problems, boxes, starts and optima are those of
src/optimize/test_problems.rs (HS18, HS21, HS24, HS29, HS30, HS35, HS65,
minimise f s.t. g >= 0), with their analytic gradients. For each problem
it prints the objective evaluations SLSQP makes until the first feasible
point within 1e-6 (relative) of f* (violating no
constraint by more than 1e-8), and the totals of objective and
gradient calls of the whole run: the counts docs/optimizers.md compares
with `flapopt`'s sqp method (tests/optimize_sqp.rs). Run it with
scripts/slsqp_hs.sh, which makes a virtual environment with SciPy.
"""

import math

import numpy as np
import scipy
from scipy.optimize import minimize

SQRT3 = math.sqrt(3.0)
C24 = 27.0 * SQRT3
TOL = 1e-6
# Largest constraint violation a counted point may have (the rule of
# tests/optimize_sqp.rs: SQP iterates meet an active constraint to rounding).
FEASIBLE = 1e-8


def problem(name, lower, upper, start, f_star, f, df, g, dg):
    return dict(name=name, lower=lower, upper=upper, start=start, f_star=f_star,
                f=f, df=df, g=g, dg=dg)


PROBLEMS = [
    problem("HS18", [2, 0], [50, 50], [2, 2], 5.0,
            lambda x: 0.01 * x[0] ** 2 + x[1] ** 2,
            lambda x: [0.02 * x[0], 2 * x[1]],
            lambda x: [x[0] * x[1] - 25, x[0] ** 2 + x[1] ** 2 - 25],
            lambda x: [[x[1], x[0]], [2 * x[0], 2 * x[1]]]),
    problem("HS21", [2, -50], [50, 50], [2, -1], -99.96,
            lambda x: 0.01 * x[0] ** 2 + x[1] ** 2 - 100,
            lambda x: [0.02 * x[0], 2 * x[1]],
            lambda x: [10 * x[0] - x[1] - 10],
            lambda x: [[10, -1]]),
    problem("HS24", [0, 0], [10, 10], [1, 0.5], -1.0,
            lambda x: ((x[0] - 3) ** 2 - 9) * x[1] ** 3 / C24,
            lambda x: [2 * (x[0] - 3) * x[1] ** 3 / C24, 3 * ((x[0] - 3) ** 2 - 9) * x[1] ** 2 / C24],
            lambda x: [x[0] / SQRT3 - x[1], x[0] + SQRT3 * x[1], 6 - x[0] - SQRT3 * x[1]],
            lambda x: [[1 / SQRT3, -1], [1, SQRT3], [-1, -SQRT3]]),
    problem("HS29", [-10] * 3, [10] * 3, [1, 1, 1], -16 * math.sqrt(2),
            lambda x: -x[0] * x[1] * x[2],
            lambda x: [-x[1] * x[2], -x[0] * x[2], -x[0] * x[1]],
            lambda x: [48 - x[0] ** 2 - 2 * x[1] ** 2 - 4 * x[2] ** 2],
            lambda x: [[-2 * x[0], -4 * x[1], -8 * x[2]]]),
    problem("HS30", [1, -10, -10], [10] * 3, [1, 1, 1], 1.0,
            lambda x: x[0] ** 2 + x[1] ** 2 + x[2] ** 2,
            lambda x: [2 * x[0], 2 * x[1], 2 * x[2]],
            lambda x: [x[0] ** 2 + x[1] ** 2 - 1],
            lambda x: [[2 * x[0], 2 * x[1], 0]]),
    problem("HS35", [0] * 3, [10] * 3, [0.5] * 3, 1 / 9,
            lambda x: 9 - 8 * x[0] - 6 * x[1] - 4 * x[2] + 2 * x[0] ** 2 + 2 * x[1] ** 2
            + x[2] ** 2 + 2 * x[0] * x[1] + 2 * x[0] * x[2],
            lambda x: [-8 + 4 * x[0] + 2 * x[1] + 2 * x[2], -6 + 4 * x[1] + 2 * x[0],
                       -4 + 2 * x[2] + 2 * x[0]],
            lambda x: [3 - x[0] - x[1] - 2 * x[2]],
            lambda x: [[-1, -1, -2]]),
    problem("HS65", [-4.5, -4.5, -5], [4.5, 4.5, 5], [-4.5, 4.5, 0], 0.9535288567,
            lambda x: (x[0] - x[1]) ** 2 + (x[0] + x[1] - 10) ** 2 / 9 + (x[2] - 5) ** 2,
            lambda x: [2 * (x[0] - x[1]) + 2 * (x[0] + x[1] - 10) / 9,
                       -2 * (x[0] - x[1]) + 2 * (x[0] + x[1] - 10) / 9, 2 * (x[2] - 5)],
            lambda x: [48 - x[0] ** 2 - x[1] ** 2 - x[2] ** 2],
            lambda x: [[-2 * x[0], -2 * x[1], -2 * x[2]]]),
]


def run(p):
    seen = []
    grads = [0]

    def f(x):
        seen.append(np.array(x, dtype=float))
        return p["f"](x)

    def df(x):
        grads[0] += 1
        return np.array(p["df"](x), dtype=float)

    cons = {"type": "ineq",
            "fun": lambda x: np.array(p["g"](x), dtype=float),
            "jac": lambda x: np.array(p["dg"](x), dtype=float)}
    res = minimize(f, np.array(p["start"], dtype=float), jac=df, method="SLSQP",
                   bounds=list(zip(p["lower"], p["upper"])), constraints=[cons],
                   options={"ftol": 1e-14, "maxiter": 200})
    hit = None
    for k, x in enumerate(seen):
        feasible = all(v >= -FEASIBLE for v in p["g"](x)) and all(
            lo <= v <= hi for v, lo, hi in zip(x, p["lower"], p["upper"]))
        if feasible and abs(p["f"](x) - p["f_star"]) <= TOL * abs(p["f_star"]):
            hit = k + 1
            break
    return hit, len(seen), grads[0], res


def main():
    print(f"SciPy {scipy.__version__}, NumPy {np.__version__}: SLSQP, analytic gradients, "
          f"first evaluation within {TOL:g} of f* and {FEASIBLE:g} of feasibility")
    print(f"{'problem':8} {'to 1e-6':>8} {'f calls':>8} {'grad calls':>10}  f found")
    for p in PROBLEMS:
        hit, nf, ng, res = run(p)
        print(f"{p['name']:8} {str(hit):>8} {nf:8d} {ng:10d}  {res.fun:.10g}")


if __name__ == "__main__":
    main()
