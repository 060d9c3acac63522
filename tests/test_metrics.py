"""Metrics: RMSE, NRMSE with the nominal floor, peak error and its time."""

import numpy as np
import pytest

from bondbench.compare.metrics import compare_signal


def test_metrics_of_a_known_offset_and_spike():
    t = np.linspace(0, 1, 101)
    ref = np.sin(2 * np.pi * t)
    other = ref + 0.01
    other[30] += 0.2
    m = compare_signal("x", t, ref, other, floor=1e-3)
    err = other - ref
    assert m.rmse == pytest.approx(np.sqrt(np.mean(err**2)))
    assert m.nrmse == pytest.approx(m.rmse / np.ptp(ref))
    assert m.peak_error == pytest.approx(0.21) and m.worst_t == pytest.approx(0.3)


def test_floor_keeps_near_zero_signals_from_failing():
    t = np.linspace(0, 1, 11)
    ref = np.full_like(t, 1e-9)
    other = ref + 1e-6
    m = compare_signal("roll", t, ref, other, floor=1e-3)
    assert m.nrmse == pytest.approx(1e-3)
