"""Metrics of Eqs. 45-46 against analytic values."""

import math

import numpy as np
import pytest

from rovhil.metrics import iae_normalised, mse, relative_index


def test_iae_of_sine_is_two_over_pi() -> None:
    # (1/T) * integral_0^T |sin(2 pi t / T)| dt = 2/pi for whole periods.
    t = np.linspace(0.0, 10.0, 100001)
    e = np.sin(2.0 * math.pi * t / 2.0)
    assert iae_normalised(t, e) == pytest.approx(2.0 / math.pi, rel=1e-6)


def test_iae_independent_of_sampling_rate() -> None:
    coarse = np.linspace(0.0, 4.0, 401)
    fine = np.linspace(0.0, 4.0, 40001)
    f = lambda t: 0.3 * t  # noqa: E731  (ramp: IAE = 0.3 * T / 2)
    assert iae_normalised(coarse, f(coarse)) == pytest.approx(0.6, rel=1e-9)
    assert iae_normalised(fine, f(fine)) == pytest.approx(0.6, rel=1e-9)


def test_mse_and_lambda_known_values() -> None:
    assert mse([1.0, -1.0, 2.0, 0.0]) == pytest.approx(1.5)
    # Controller 2 twice as good: (2 - 1) / 1.5 = +66.67 %.
    assert relative_index(2.0, 1.0) == pytest.approx(200.0 / 3.0)
    assert relative_index(1.0, 2.0) == pytest.approx(-200.0 / 3.0)
    assert relative_index(1.0, 1.0) == 0.0


def test_bad_inputs_raise() -> None:
    with pytest.raises(ValueError):
        iae_normalised([0.0, 0.0, 1.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError):
        iae_normalised([0.0, 1.0], [1.0])
    with pytest.raises(ValueError):
        relative_index(0.0, 0.0)
    with pytest.raises(ValueError):
        mse([])
