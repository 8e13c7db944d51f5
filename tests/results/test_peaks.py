"""Peak tables and envelopes against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from recla.cms.recovery import CaseResponse
from recla.dynamics.integrate import Response
from recla.errors import InputError
from recla.results.peaks import case_peaks, envelope, extremes


def _case(time, y):
    empty = Response(d=np.zeros((0, time.size)), v=np.zeros((0, time.size)),
                     a=np.zeros((0, time.size)))
    return CaseResponse(time=time, component=empty, outputs=empty, recovered={"atm": y})


def test_extremes_of_sines_are_their_amplitudes_at_the_right_times():
    time = np.linspace(0.0, 1.0, 4001)
    y = np.vstack([2 * np.sin(2 * np.pi * time), -3 * np.sin(2 * np.pi * 2 * time)])
    top, t_top, bottom, t_bottom = extremes(time, y)
    np.testing.assert_allclose(top, [2, 3], rtol=1e-6)
    np.testing.assert_allclose(bottom, [-2, -3], rtol=1e-6)
    np.testing.assert_allclose(t_top, [0.25, 0.375])
    np.testing.assert_allclose(t_bottom, [0.75, 0.125])


def test_ties_go_to_the_first_sample():
    time = np.arange(4.0)
    top, t_top, bottom, t_bottom = extremes(time, np.array([[1.0, 5.0, 5.0, -1.0]]))
    assert (top[0], bottom[0]) == (5.0, -1.0)
    assert (t_top[0], t_bottom[0]) == (1.0, 3.0)


def test_envelope_keeps_the_case_that_set_each_extreme():
    time = np.linspace(0.0, 1.0, 11)
    a = _case(time, np.vstack([time, -time]))
    b = _case(time, np.vstack([2 * time, -0.5 * time]))
    peaks = case_peaks({"a": a, "b": b}, {"recovery/atm": ("x", "y")})
    assert [p.case for p in peaks] == ["a", "b"] and peaks[0].labels == ("x", "y")
    (env,) = envelope(peaks)
    np.testing.assert_allclose(env.max, [2.0, 0.0])
    np.testing.assert_allclose(env.min, [0.0, -1.0])
    assert env.case_max == ("b", "a") and env.case_min == ("a", "a")
    np.testing.assert_allclose(peaks[1].absmax, [2.0, 0.5])


def test_mismatched_rows_are_refused():
    time = np.linspace(0.0, 1.0, 11)
    peaks = case_peaks({"a": _case(time, np.ones((2, 11))), "b": _case(time, np.ones((3, 11)))})
    with pytest.raises(InputError, match="different row counts"):
        envelope(peaks)
