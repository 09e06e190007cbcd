"""simulate() against `flapopt simulate --format json`, and the arrays."""

import numpy as np

import flapopt
from conftest import ROOT, SMALL, cli_json


def test_simulate_equals_the_command_line_to_the_bit(small):
    small.set("hinge.k_alpha_nm_per_rad", 7e-4)
    r = small.simulate()
    expected = cli_json("simulate", "--set", "hinge.k_alpha_nm_per_rad=0.0007")
    got = r.to_dict()
    # Every key of the command line's report (which adds the problem as run
    # and the version), every float equal (==, not ≈).
    assert set(expected) - set(got) == {"problem", "version"}
    assert got == {k: expected[k] for k in got}
    # The problem as run: the physical sections, with the overrides applied.
    problem = small.to_dict()
    assert {k: problem[k] for k in expected["problem"]} == expected["problem"]
    assert r.mean_lift_n == expected["mean_lift_n"]
    assert r.mean_power_w == expected["mean_power_w"]
    assert r.lift_per_power_n_per_w == expected["lift_per_power_n_per_w"]
    assert r.amplitude_deg == expected["amplitude_deg"]
    assert r.stats == expected["stats"]
    assert r.stability == expected["stability"]
    assert r.verdict == ("stable" if expected["stability"]["stable"] else "UNSTABLE")


def test_a_problem_file_equals_the_command_line():
    path = ROOT / "problems" / "robobee.toml"
    p = flapopt.Problem.load(path)
    for k, v in SMALL.items():
        p.set(k, v)
    expected = cli_json("simulate", str(path))
    assert p.simulate().to_dict() == {k: v for k, v in expected.items() if k not in ("problem", "version")}


def test_timeseries_shapes_and_units(small):
    r = small.simulate()
    ts = r.timeseries
    n = r.stats["steps_per_cycle"]  # one sample at the end of every step
    for name, column in ts.items():
        assert column.dtype == np.float64 and column.shape == (n,), name
    for name in ("t_s", "phi", "phi_w", "alpha", "lift_n", "power_w"):
        assert name in ts
    # t_s (s): the step ends T/n, 2T/n, ..., T of one period T = 1/f.
    period = 1.0 / small.to_dict()["drive"]["frequency_hz"]
    assert np.allclose(ts["t_s"], period * np.arange(1, n + 1) / n, rtol=1e-12, atol=0)
    # Lift in N: the mean of the samples is the reported mean lift
    # (relative difference measured 1.3e-16).
    assert abs(ts["lift_n"].mean() - r.mean_lift_n) < 1e-12 * abs(r.mean_lift_n)
    # Angles in rad: the half peak-to-peak of phi_w is amplitude_deg in degrees.
    half = 0.5 * (ts["phi_w"].max() - ts["phi_w"].min())
    assert abs(np.degrees(half) - r.amplitude_deg["phi_w"]) < 1e-9 * r.amplitude_deg["phi_w"]
