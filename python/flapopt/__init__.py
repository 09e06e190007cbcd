"""flapopt: spring design for flexible flapping wings, from Python.

Load a problem, change fields with the command line's dotted keys, then
simulate, optimise or sweep it::

    import flapopt
    p = flapopt.Problem.benchmark()
    p.set("hinge.k_alpha_nm_per_rad", 7e-4)
    r = p.simulate()
    r.mean_lift_n, r.timeseries["lift_n"]

The simulator and optimizers are flapopt's Rust library; every call runs
with the interpreter released and Ctrl-C stops after the evaluations in
flight (raising ``KeyboardInterrupt``).
"""

from ._flapopt import OptResult, Problem, SimResult, SimulationError, __version__

__all__ = ["Problem", "SimResult", "OptResult", "SimulationError", "__version__"]
