"""The heat solve's step as it was before issue 22's fifth round: one fresh array per expression.

:func:`reference_conduct` is :func:`puu_pin.process.thermal.conduct` with that loop (the same
grid, operator, factorisation and dose rate); tests/test_thermal_buffers.py holds the buffered
loop to it, bit for bit.
"""

from __future__ import annotations

import numpy as np

from puu_pin.process import thermal
from puu_pin.process.properties import BoneThermal


def reference_conduct(grid, t, power, props=None, ends="body", probes=None) -> thermal.ThermalResult:
    """``conduct`` with the former step (its checks left to the tested route)."""
    from scipy.sparse import diags

    props = props or BoneThermal()
    tt = np.asarray(t, dtype=float)
    dt = float(np.diff(tt)[0])
    cap = (props.density * props.specific_heat * grid.volume).ravel()
    L, boundary = thermal._operator(grid, props, ends)
    shape = (grid.z.size, grid.r.size)
    cap_dt = cap / dt
    solve = thermal._solver(diags(cap_dt) + L, shape)  # b left as it was, as before
    theta = np.zeros(cap.size)
    peak = np.zeros(cap.size)
    dose = np.zeros(cap.size)
    probe_idx = None if probes is None else np.ravel_multi_index(np.asarray(probes, int).T, shape)
    probe = np.zeros((tt.size, 0 if probe_idx is None else probe_idx.size))
    base = props.body_temperature_c
    heat_in = heat_lost = 0.0
    for k in range(1, tt.size):
        q = np.asarray(power(k, tt[k]), dtype=float)
        dose += dt / 60.0 * thermal.dose_rate(base + theta)
        theta = solve(cap_dt * theta + q.ravel())
        np.maximum(peak, theta, out=peak)
        heat_in += dt * float(q.sum())
        heat_lost += dt * float(boundary @ theta)
        if probe_idx is not None:
            probe[k] = theta[probe_idx]
    probe += base
    return thermal.ThermalResult(
        grid,
        tt,
        (base + theta).reshape(shape),
        (base + peak).reshape(shape),
        dose.reshape(shape),
        probe,
        heat_in,
        float(cap @ theta),
        heat_lost,
    )
