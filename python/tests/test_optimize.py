"""optimize() against `flapopt optimize`, callbacks, Ctrl-C, history arrays."""

import os
import signal
import threading

import numpy as np
import pytest

from conftest import cli_json

RUN = dict(method="pso", budget=8, seed=3)
ARGS = ("--method", "pso", "--budget", "8", "--seed", "3")


def test_optimisation_equals_the_command_line(small):
    r = small.optimize(**RUN)
    expected = cli_json("optimize", *ARGS)
    assert r.method == expected["method"] == "pso"
    assert r.evaluations == expected["evaluations"] == 8
    assert r.stop_reason == expected["stop_reason"]
    best = expected["best"]
    assert r.best["evaluation"] == best["index"]
    assert r.best["variables"] == best["variables"]
    assert r.best["lift_per_power_n_per_w"] == best["lift_per_power_n_per_w"]
    assert r.best["result"].to_dict() == best["result"]
    assert [a["evaluation"] for a in r.alternatives] == [a["index"] for a in expected["alternatives"]]
    assert [a["margin"] for a in r.alternatives] == [a["margin_to_best"] for a in expected["alternatives"]]


def test_history_arrays(small):
    r = small.optimize(**RUN)
    h = r.history
    n = r.evaluations
    for key in ("k_alpha_nm_per_rad", "k_phi_nm_per_rad", "amplitude_deg",
                "lift_per_power_n_per_w", "violation", "best_so_far"):
        assert h[key].shape == (n,) and h[key].dtype == np.float64, key
    assert h["feasible"].shape == (n,) and h["feasible"].dtype == np.bool_
    assert len(h["failure"]) == n
    # best_so_far is the running maximum of the feasible objectives.
    pl = np.where(h["feasible"], h["lift_per_power_n_per_w"], -np.inf)
    running = np.maximum.accumulate(pl)
    assert np.array_equal(np.where(np.isfinite(running), running, np.nan), h["best_so_far"], equal_nan=True)
    assert h["best_so_far"][-1] == r.best["lift_per_power_n_per_w"]
    # The best record is the history's row it names.
    i = r.best["evaluation"]
    assert h["k_alpha_nm_per_rad"][i] == r.best["variables"]["k_alpha_nm_per_rad"]


def test_a_callback_stops_the_run(small):
    seen = []

    def stop_at_three(record):
        seen.append(record)
        return len(seen) >= 3

    r = small.optimize(method="pso", budget=60, seed=1, callback=stop_at_three)
    assert r.stop_reason == "interrupted"
    # The evaluations in flight when it said stop finish (at most one batch).
    assert 3 <= r.evaluations < 60
    assert len(seen) >= 3
    assert {"evaluation", "variables", "lift_per_power_n_per_w", "violation", "feasible", "failure"} <= set(seen[0])


def test_a_callback_error_stops_the_run_and_is_raised(small):
    def fail(record):
        raise RuntimeError("callback says no")

    with pytest.raises(RuntimeError, match="callback says no") as e:
        small.optimize(method="pso", budget=60, seed=1, callback=fail)
    assert e.value.result.stop_reason == "interrupted"
    assert e.value.result.evaluations < 60


def test_ctrl_c_raises_keyboard_interrupt_after_the_evaluations_in_flight(small):
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            small.optimize(method="pso", budget=400, seed=2)
    finally:
        timer.cancel()
    r = e.value.result
    assert r.stop_reason == "interrupted"
    assert 0 < r.evaluations < 400
