"""Tracking metrics of the paper (Sec. 5.2.2, Eqs. 44-46).

All functions take uniformly or non-uniformly sampled signals as numpy arrays and integrate
with the trapezoidal rule, so a log at any rate gives the same figures up to discretisation.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def _as_1d(t: ArrayLike, e: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    t_arr = np.asarray(t, dtype=float)
    e_arr = np.asarray(e, dtype=float)
    if t_arr.ndim != 1 or e_arr.shape[0] != t_arr.shape[0]:
        raise ValueError(f"time ({t_arr.shape}) and signal ({e_arr.shape}) lengths differ")
    if t_arr.size < 2:
        raise ValueError("need at least two samples")
    if np.any(np.diff(t_arr) <= 0.0):
        raise ValueError("time must be strictly increasing")
    return t_arr, e_arr


def iae_normalised(t: ArrayLike, e: ArrayLike) -> float:
    """Normalised integral of the absolute error, Eq. 45: (1/T) * integral |e| dt."""
    t_arr, e_arr = _as_1d(t, e)
    span = t_arr[-1] - t_arr[0]
    return float(np.trapezoid(np.abs(e_arr), t_arr) / span)


def mse(e: ArrayLike) -> float:
    """Mean square error of the samples (Table V of the paper)."""
    e_arr = np.asarray(e, dtype=float)
    if e_arr.size == 0:
        raise ValueError("empty signal")
    return float(np.mean(e_arr**2))


def relative_index(iae_1: float, iae_2: float) -> float:
    """Lambda(1, 2) of Eq. 46, in per cent.

    Positive means controller 2 has the lower IAE (is better), as the paper states.
    """
    mean = 0.5 * (iae_1 + iae_2)
    if not mean > 0.0:
        raise ValueError("both IAE values are zero (or negative): Lambda is undefined")
    return (iae_1 - iae_2) / mean * 100.0
