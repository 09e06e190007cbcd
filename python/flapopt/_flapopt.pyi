"""Type stubs of flapopt's extension module (re-exported by ``flapopt``)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Axis = Union[Tuple[str, float, float, int], Tuple[str, float, float, int, str]]
"""A sweep axis: ``(name, min, max, n)`` or ``(name, min, max, n, "log")``.

``name`` is a design variable (``k_alpha_nm_per_rad``, ``k_phi_nm_per_rad``,
``amplitude_deg``, ``frequency_hz``) or a dotted problem field
(``wing.youngs_modulus_pa``); values run from min to max (both included)
on a linear or log scale, like ``flapopt sweep --x NAME=MIN..MAX:N[:log]``.
"""

class SimulationError(RuntimeError):
    """A simulation produced no result (it diverged or found no periodic
    state); the message is the command line's."""

class Problem:
    """A problem file (TOML) with its overrides, validated.

    Every change is validated as the command line validates
    ``FILE --set key=value``; a refused key or value raises ``ValueError``
    with the command line's one-line message and leaves the problem as it was.
    """

    @staticmethod
    def load(path: Union[str, "PathLike[str]"]) -> "Problem":
        """Load a problem file (``flapopt simulate FILE``)."""
    @staticmethod
    def from_toml(text: str, origin: str = "<string>") -> "Problem":
        """A problem from TOML text; ``origin`` names it in error messages."""
    @staticmethod
    def benchmark() -> "Problem":
        """The built-in hawkmoth benchmark (the command line's default)."""
    def set(self, key: str, value: Union[float, int, bool, str]) -> None:
        """Override one field, e.g. ``set("hinge.k_alpha_nm_per_rad", 7e-4)``
        (the same dotted keys as ``--set``). Raises ``ValueError``."""
    @property
    def overrides(self) -> List[str]:
        """The overrides applied so far, as ``key=value`` texts."""
    def to_dict(self) -> Dict[str, Any]:
        """The problem as run (file plus overrides), as nested dicts."""
    def simulate(self) -> "SimResult":
        """Simulate to the periodic steady state (``flapopt simulate``).

        Raises ``SimulationError`` when no periodic state is found and
        ``KeyboardInterrupt`` on Ctrl-C (after the simulation in flight)."""
    def optimize(
        self,
        method: Optional[str] = None,
        budget: Optional[int] = None,
        seed: Optional[int] = None,
        min_lift: Optional[float] = None,
        callback: Optional[Callable[[Dict[str, Any]], Optional[bool]]] = None,
    ) -> "OptResult":
        """Maximise lift per power under the problem's ``[optimize]`` section
        (``flapopt optimize``).

        ``method`` is one of ``"nelder-mead"``, ``"pso"``, ``"surrogate"``,
        ``"hybrid"``, ``"global"``, ``"sqp"``; ``method``, ``budget`` (simulations) and
        ``seed`` default to the file's ``optimize.*`` values, then to the
        optimizer's defaults; ``min_lift`` (N) replaces the lift constraint.
        Equal seeds give the command line's run.

        ``callback(record)`` is called once per finished evaluation, with a
        dict: ``evaluation`` (how many finished before it, 0-based),
        ``variables`` (design variable
        → physical value), ``lift_per_power_n_per_w`` (None if it failed),
        ``violation``, ``feasible``, ``failure`` (None or the reason). It
        returns True to stop the run (the evaluations in flight finish;
        ``stop_reason`` is then ``"interrupted"``); an exception it raises
        stops the run and is re-raised. Ctrl-C raises ``KeyboardInterrupt``
        after the evaluations in flight; the exception's ``result`` holds
        the finished ones."""
    def sweep(self, x: Axis, y: Optional[Axis] = None) -> Dict[str, Any]:
        """Simulate every point of a 1-D or 2-D grid (``flapopt sweep``), in
        parallel on flapopt's threads.

        Returns columns over the ``nx * ny`` points, x varying fastest (so
        ``column.reshape(d["shape"])`` is a ``(ny, nx)`` map): the axis
        names' values, then float64 arrays ``mean_lift_n`` (N),
        ``mean_power_w`` (W), ``mean_positive_power_w`` (W),
        ``lift_per_power_n_per_w`` (N/W), ``phase_lag_deg``,
        ``amplitude_phi_w_deg``, ``amplitude_alpha_deg``,
        ``max_floquet_modulus``, ``stable`` (1.0 or 0.0),
        ``max_floquet_modulus_error`` (NaN where the verdict was not
        refined), ``verdict_resolved`` (1.0 or 0.0) — NaN where the
        point failed — and ``failure`` (list of None or the reason),
        ``shape`` ``(ny, nx)``. ``pandas.DataFrame({k: v for k, v in
        d.items() if k != "shape"})`` makes a table of it."""

class SimResult:
    """The result of one simulation (``flapopt simulate``)."""

    @property
    def mean_lift_n(self) -> float:
        """Mean lift L̄ over the final cycle (N)."""
    @property
    def mean_power_w(self) -> float:
        """Net mean driver power P̄ (W)."""
    @property
    def mean_positive_power_w(self) -> float:
        """Mean of max(P, 0) (W)."""
    @property
    def mean_aero_dissipation_w(self) -> float:
        """Mean power delivered to the air (W)."""
    @property
    def lift_per_power_n_per_w(self) -> float:
        """L̄ / P̄ (N/W)."""
    @property
    def phase_lag_deg(self) -> float:
        """Phase lag of φ_w behind φ, first harmonic (degrees)."""
    @property
    def converged(self) -> bool:
        """Whether the periodic search met its tolerance."""
    @property
    def cycles(self) -> int:
        """Cycles integrated (including the final one)."""
    @property
    def elapsed_s(self) -> float:
        """Wall time of the Rust simulation alone (s), without the binding's
        own work; NaN for the results of an optimisation."""
    @property
    def verdict(self) -> str:
        """Orbit stability: ``"stable"``, ``"UNSTABLE"`` or ``"UNKNOWN"``."""
    @property
    def amplitude_deg(self) -> Dict[str, float]:
        """Half peak-to-peak amplitudes (degrees): ``phi_w``, ``alpha``,
        ``tip_twist``, ``tip_bending``."""
    @property
    def stability(self) -> Dict[str, Any]:
        """Floquet multipliers (``multipliers``: list of [re, im]),
        ``max_floquet_modulus``, ``stable``, the in-plane pair's modulus."""
    @property
    def stats(self) -> Dict[str, Any]:
        """Work counters: ``cycles``, ``steps``, ``newton_iterations``, ...,
        ``steps_per_cycle``, and ``verdict_refinement`` (a dict: ``solves``,
        ``cycles``, ``steps``, ``newton_iterations``, ``jacobians`` of the
        verdict's refinement at finer steps, zero where none was made)."""
    @property
    def status(self) -> Dict[str, Any]:
        """How the periodic state was found: ``solver``, ``requested``,
        ``periodic_residual``, ``periodic_tol``, ``converged``, ..."""
    @property
    def timeseries(self) -> Dict[str, npt.NDArray[np.float64]]:
        """The final cycle, one float64 array of shape ``(steps_per_cycle,)``
        per quantity, one sample at the end of every step, at ``t_s`` (s): angles ``phi``, ``phi_w``,
        ``alpha``, ``tip_twist``, ``tip_bending`` (rad), ``u_m`` (m), lift
        ``lift_n`` and its parts (N), power ``power_w`` and its parts (W),
        torque (N·m) — the columns of ``timeseries.csv``."""
    def to_dict(self) -> Dict[str, Any]:
        """What ``flapopt simulate --format json`` prints, as dicts (every
        float equal to the command line's)."""

class OptResult:
    """The result of one optimisation (``flapopt optimize``)."""

    @property
    def method(self) -> str:
        """The method that ran."""
    @property
    def evaluations(self) -> int:
        """Simulations made."""
    @property
    def stop_reason(self) -> str:
        """``"budget"``, ``"tolerance"``, ``"converged"``, ``"stalled"``,
        ``"interrupted"`` or ``"collapsed"``."""
    @property
    def best(self) -> Optional[Dict[str, Any]]:
        """The best feasible design, or None: a dict like a callback record
        (see ``Problem.optimize``) whose ``evaluation`` is its row in
        ``history``, plus ``result`` (its ``SimResult``)."""
    @property
    def history(self) -> Dict[str, Any]:
        """Every evaluation in order, as arrays of shape ``(evaluations,)``:
        one per design variable (physical units), ``lift_per_power_n_per_w``
        (NaN where it failed), ``violation``, ``feasible`` (bool),
        ``best_so_far`` (NaN before the first feasible point), and
        ``failure`` (list of None or the reason)."""
    @property
    def alternatives(self) -> List[Dict[str, Any]]:
        """The distinct feasible local optima, best first: records like
        ``best`` plus ``margin`` (relative PL margin to the best)."""
