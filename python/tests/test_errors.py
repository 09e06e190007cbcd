"""Bad input raises ValueError with the command line's one-line message."""

import pytest

import flapopt
from conftest import cli_error


@pytest.mark.parametrize("key, value, text", [
    ("hinge.k_alpha_nm_per_rad", -1, "-1"),
    ("wing.nonexistent", 3, "3"),
    ("numerics.strips", "abc", "abc"),
    ("numerics.strips", 2, "2"),
])
def test_set_raises_the_command_lines_message(key, value, text):
    p = flapopt.Problem.benchmark()
    with pytest.raises(ValueError) as e:
        p.set(key, value)
    assert str(e.value) == cli_error("simulate", "--set", f"{key}={text}")
    assert p.overrides == []  # a refused value leaves the problem as it was


def test_unreadable_file():
    with pytest.raises(ValueError) as e:
        flapopt.Problem.load("/nonexistent/problem.toml")
    assert str(e.value) == cli_error("simulate", "/nonexistent/problem.toml")


def test_bad_toml_text():
    with pytest.raises(ValueError, match="origin.toml"):
        flapopt.Problem.from_toml("[wing\nspan_m = 1", origin="origin.toml")


def test_optimize_arguments(small):
    with pytest.raises(ValueError) as e:
        small.optimize(min_lift=-1.0, budget=2)
    assert str(e.value) == cli_error("optimize", "--min-lift", "-1", "--budget", "2")
    with pytest.raises(ValueError) as e:
        small.optimize(budget=0)
    assert str(e.value) == cli_error("optimize", "--budget", "0")
    with pytest.raises(ValueError, match='unknown method "gradient"'):
        small.optimize(method="gradient")


def test_sweep_axes(small):
    with pytest.raises(ValueError, match="n = 1"):
        small.sweep(x=("k_alpha_nm_per_rad", 1e-4, 3e-3, 1))
    with pytest.raises(ValueError, match="log scale"):
        small.sweep(x=("k_alpha_nm_per_rad", 0.0, 3e-3, 3, "log"))
    # A swept field is refused like --set, before anything runs.
    with pytest.raises(ValueError) as e:
        small.sweep(x=("hinge.k_alpha_nm_per_rad", -1.0, 1e-3, 2))
    assert str(e.value) == cli_error("simulate", "--set", "hinge.k_alpha_nm_per_rad=-1.0")
