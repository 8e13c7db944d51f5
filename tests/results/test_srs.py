"""Shock response spectra: against scipy's lsim of the oscillator, closed forms, the grid."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.signal import lsim

from recla.errors import InputError
from recla.results.srs import default_frequencies, shock_response_spectra

SR = 2000.0


def _base_motion():
    time = np.arange(0, 2.0 + 0.5 / SR, 1 / SR)
    rng = np.random.default_rng(7)
    y = sum(rng.normal() * np.sin(2 * np.pi * f * time + rng.uniform(0, 6))
            for f in (3.0, 11.0, 27.0, 61.0))
    return time, np.vstack([y * np.hanning(time.size), 3 * np.sin(2 * np.pi * 20 * time)])


def _lsim_srs(time, u, f_n, Q):
    """Peak |x''| of the oscillator on base acceleration ``u``, integrated by scipy: relative
    motion z'' + 2 zeta w z' + w^2 z = -u'', absolute acceleration x'' = -w^2 z - 2 zeta w z'."""
    w, zeta = 2 * np.pi * f_n, 1 / (2 * Q)
    A = np.array([[0.0, 1.0], [-(w**2), -2 * zeta * w]])
    system = (A, np.array([[0.0], [-1.0]]), np.array([[-(w**2), -2 * zeta * w]]), [[0.0]])
    _, x, _ = lsim(system, u, time, interp=True)
    return np.max(np.abs(x))


@pytest.mark.parametrize("Q", [10.0, 25.0, 50.0])
def test_srs_equals_an_independent_integration_of_the_oscillator(Q):
    time, y = _base_motion()
    freq = np.array([2.5, 11.0, 20.0, 47.0, 130.0])  # sr / f >= 12: no resampling
    srs = shock_response_spectra(time, y, freq, [Q])[0]
    expected = np.array([[_lsim_srs(time, row, f, Q) for f in freq] for row in y])
    np.testing.assert_allclose(srs, expected, rtol=1e-7)


@pytest.mark.parametrize("Q", [10.0, 25.0, 50.0])
def test_sine_at_resonance_reaches_the_steady_transmissibility(Q):
    f = 20.0
    time = np.arange(0, 12 * 2 * Q / (2 * np.pi * f), 1 / SR)
    srs = shock_response_spectra(time, np.sin(2 * np.pi * f * time)[None], np.array([f]), [Q])
    assert srs[0, 0, 0] == pytest.approx(Q * np.sqrt(1 + 1 / Q**2), rel=3e-3)


def test_a_stiff_oscillator_follows_the_base():
    time, y = _base_motion()
    top = default_frequencies(SR, 2.0, fmax=SR / 5)[-1]
    srs = shock_response_spectra(time, y[:1], np.array([top]))
    peak = np.max(np.abs(y[0]))
    r = 61.0 / top  # the highest content against the oscillator: quasi-static gain bound
    for q in range(3):
        assert peak * (1 - 1e-3) <= srs[q, 0, 0] <= peak / (1 - r**2)


def test_numpy_print_options_are_kept():
    before = np.get_printoptions()
    time, y = _base_motion()
    shock_response_spectra(time, y[:1], np.array([10.0]), [10.0])
    assert np.get_printoptions() == before
    # In a fresh process (this one's tests import pyyeti themselves): pyyeti's import sets
    # numpy's legacy printing, and recla puts it back.
    code = ("import numpy as np; from recla.results.srs import shock_response_spectra as s; "
            "t = np.linspace(0, 1, 101); s(t, np.sin(t)[None, :], np.array([5.0]), [10.0]); "
            "print(repr(np.float64(0.1)))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() in ("np.float64(0.1)", "0.1")


def test_default_grid():
    f = default_frequencies(1000.0, 4.0)
    assert f.size == 161 and f[0] == 2.0 and f[-1] == pytest.approx(200.0)
    np.testing.assert_allclose(f[24], 4.0)  # 24 points an octave
    assert default_frequencies(10_000.0, 0.5)[0] == 4.0  # two cycles in 0.5 s
    assert default_frequencies(200.0, 4.0)[-1] == pytest.approx(40.0)  # sr / 5
    with pytest.raises(InputError, match="Nyquist"):
        default_frequencies(200.0, 4.0, fmax=150.0)
    for bad in (0.5, math.nan, math.inf):
        with pytest.raises(InputError, match=r"Q must be a finite number above 0\.5"):
            shock_response_spectra(np.arange(10.0), np.zeros((1, 10)), f[:2], [bad])
