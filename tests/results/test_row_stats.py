"""The one-pass row statistics of comparisons: the compiled loop gives numpy's bits."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from recla.results.row_stats import _compiled, row_deviation, row_deviation_numpy

needs_numba = pytest.mark.skipif(_compiled() is None, reason="numba does not import")


def same(a: tuple[np.ndarray, ...], b: tuple[np.ndarray, ...]) -> bool:
    return all(np.array_equal(x, z, equal_nan=True) for x, z in zip(a, b, strict=True))


def test_closed_form() -> None:
    """Rows whose maxima are known: a sine against a shifted sine."""
    t = np.linspace(0.0, 1.0, 1001)
    y = np.vstack([np.sin(2 * np.pi * t), -3.0 * np.ones_like(t)])
    y_ref = np.vstack([np.sin(2 * np.pi * t) + 0.25, np.zeros_like(t)])
    dev, peak, peak_ref = row_deviation(y, y_ref)
    np.testing.assert_allclose(dev, [0.25, 3.0], rtol=1e-15)
    np.testing.assert_allclose(peak, [1.0, 3.0], rtol=1e-6)
    np.testing.assert_allclose(peak_ref, [1.25, 0.0], rtol=1e-6)


@needs_numba
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_rows_as_numpy(bad: float) -> None:
    """A NaN or an infinity in either array gives numpy's answer for that row."""
    rng = np.random.default_rng(3)
    y = rng.standard_normal((12, 300))
    y_ref = y + 1e-3 * rng.standard_normal(y.shape)
    y[2, 5], y_ref[4, 9], y[7, 0], y_ref[7, 0] = bad, bad, bad, bad
    with np.errstate(invalid="ignore"):
        assert same(row_deviation(y, y_ref), row_deviation_numpy(y, y_ref))


finite = st.floats(-1e300, 1e300, allow_nan=False)
shapes = st.tuples(st.integers(1, 7), st.integers(1, 40))


@needs_numba
@settings(max_examples=60, deadline=None)
@given(st.data())
def test_fuzz_same_bits_as_numpy(data: st.DataObject) -> None:
    """Any finite rows (overflowing differences included): the same bits as numpy."""
    shape = data.draw(shapes)
    y = data.draw(arrays(np.float64, shape, elements=finite))
    y_ref = data.draw(arrays(np.float64, shape, elements=finite))
    with np.errstate(over="ignore", invalid="ignore"):
        assert same(row_deviation(y, y_ref), row_deviation_numpy(y, y_ref))


def test_views_and_empty_rows() -> None:
    """A strided view is read as its values; no rows gives empty answers."""
    rng = np.random.default_rng(4)
    y, y_ref = rng.standard_normal((5, 50)), rng.standard_normal((5, 50))
    assert same(row_deviation(y[:, ::2], y_ref[:, ::2]),
                row_deviation_numpy(y[:, ::2].copy(), y_ref[:, ::2].copy()))
    assert all(a.shape == (0,) for a in row_deviation(np.zeros((0, 4)), np.zeros((0, 4))))
