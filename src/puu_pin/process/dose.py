"""Thermal dose: cumulative equivalent minutes at 43 degC (CEM43) and the bone-necrosis threshold.

CEM43 = sum over the exposure of dt [min] * R ** (43 - T), with R = 0.5 at or above 43 degC and
R = 0.25 below (S. A. Sapareto, W. C. Dewey, "Thermal dose determination in cancer therapy",
International Journal of Radiation Oncology, Biology, Physics 10(6), 787-800, 1984).

Threshold used by puu_pin for thermal necrosis of bone: 16 CEM43, the dose of 47 degC held for
1 min, the exposure at which A. R. Eriksson and T. Albrektsson ("Temperature threshold levels for
heat-induced bone tissue injury: a vital-microscopic study in the rabbit", Journal of Prosthetic
Dentistry 50(1), 101-107, 1983) saw bone tissue injury. P. S. Yarmolenko et al. ("Thresholds for
thermal damage to normal tissues: an update", International Journal of Hyperthermia 27(4),
320-343, 2011) review CEM43 thresholds of other tissues; the threshold is a parameter.
"""

from __future__ import annotations

import numpy as np

from puu_pin.exceptions import InvalidValueError

BREAKPOINT_C = 43.0
"""Temperature of the reference dose and of the change of R [degC] (Sapareto & Dewey 1984)."""

NECROSIS_CEM43 = 16.0
"""Bone necrosis threshold [CEM43 min]: 47 degC for 1 min (Eriksson & Albrektsson 1983)."""


DOSE_CAP_C = 100.0
"""Temperatures above this count as this in the dose [degC]: the rate is then 2^57 and any
threshold is passed at once; the cap only keeps the power finite."""


def dose_rate(temperature_c) -> np.ndarray:
    """Equivalent minutes at 43 degC per minute of exposure at temperature_c [degC]."""
    temp = np.minimum(np.asarray(temperature_c, dtype=float), DOSE_CAP_C)
    # R ** (43 - T) = 2 ** (-log2(1 / R) (43 - T)), log2(1 / R) = 1 or 2 (an exact scaling): exp2
    # gives the same number to an ulp for a third of pow's time (the heat solve calls this on
    # every cell at every step); an absurd -1e308 degC scales to -inf, and 2 ** -inf = 0 as pow gave
    with np.errstate(over="ignore"):
        return np.exp2(np.where(temp >= BREAKPOINT_C, -1.0, -2.0) * (BREAKPOINT_C - temp))


def cem43(t, temperature_c) -> float:
    """Thermal dose [CEM43 min] of a temperature history (Sapareto & Dewey 1984).

    The temperature is held over each interval [t_k, t_k+1] at its value at t_k (the last sample
    ends the history), so a constant 47 degC held 60 s gives exactly 16 min.

    Args:
        t: (N,) strictly increasing times [s], N >= 2.
        temperature_c: (N,) temperatures [degC].

    Raises:
        InvalidValueError: Times not increasing, shapes that differ, NaN.
    """
    tt = np.asarray(t, dtype=float)
    temp = np.asarray(temperature_c, dtype=float)
    if tt.ndim != 1 or tt.size < 2 or not np.all(np.isfinite(tt)) or np.any(np.diff(tt) <= 0):
        raise InvalidValueError("t", t, "a finite, strictly increasing 1-D array of at least 2 times [s]")
    if temp.shape != tt.shape or not np.all(np.isfinite(temp)):
        raise InvalidValueError("temperature_c", temperature_c, f"finite values [degC], shape {tt.shape}")
    return float(np.sum(np.diff(tt) / 60.0 * dose_rate(temp[:-1])))
