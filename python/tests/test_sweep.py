"""sweep() columns: shapes, axis values, and each point equal to simulate()."""

import numpy as np


def test_a_2d_sweep(small):
    d = small.sweep(x=("k_alpha_nm_per_rad", 1e-4, 3e-3, 3, "log"), y=("k_phi_nm_per_rad", 5e-3, 1.5e-2, 2))
    assert d["shape"] == (2, 3)
    ka, kp = d["k_alpha_nm_per_rad"], d["k_phi_nm_per_rad"]
    for name in ("mean_lift_n", "mean_power_w", "lift_per_power_n_per_w", "max_floquet_modulus", "stable", "max_floquet_modulus_error", "verdict_resolved"):
        assert d[name].shape == (6,) and d[name].dtype == np.float64, name
    assert len(d["failure"]) == 6
    # x varies fastest; the ends are exactly min and max, log-spaced between.
    grid_x = ka.reshape(d["shape"])
    assert list(grid_x[0]) == list(grid_x[1])
    assert (grid_x[0][0], grid_x[0][-1]) == (1e-4, 3e-3)
    assert abs(grid_x[0][1] - np.sqrt(1e-4 * 3e-3)) < 1e-15
    assert list(kp.reshape(d["shape"])[:, 0]) == [5e-3, 1.5e-2]
    # Each point is the simulation of the problem with those values set.
    i = 4
    small.set("hinge.k_alpha_nm_per_rad", float(ka[i]))
    small.set("thorax.k_phi_nm_per_rad", float(kp[i]))
    r = small.simulate()
    assert d["failure"][i] is None
    assert d["mean_lift_n"][i] == r.mean_lift_n
    assert d["lift_per_power_n_per_w"][i] == r.lift_per_power_n_per_w
