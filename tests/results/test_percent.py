"""Percent differences against pyyeti's rptpct1 (doabsmax), and the relative filter."""

from __future__ import annotations

import re

import numpy as np
import pytest

from recla.results.peaks import Peaks
from recla.results.percent import compare_peaks, histogram, pct_diff, statistics, within

# [max, min] per row: a governs by its max, by its min, a row below, sign flips
SELF = np.array([[104.0, -20.0], [-30.0, -97.5], [10.0, -55.0], [-5.0, -12.0], [3.0, -40.0],
                 [0.2, -0.1], [66.0, -1.0]])
REF = np.array([[100.0, -20.0], [40.0, -100.0], [50.0, -52.0], [12.5, 1.0], [2.0, -44.0],
                [0.25, -0.05], [50.0, -49.0]])


def _pyyeti_rptpct(tmp_path, self_, ref, **kwargs):
    options = np.get_printoptions()
    from pyyeti import cla

    np.set_printoptions(**options)
    path = tmp_path / "x.cmp"
    info = cla.rptpct1(self_, ref, str(path), doabsmax=True, domagpct=False,
                       dohistogram=False, **kwargs)
    return info["amx"], path.read_text()


def _peaks(mxmn, case="c"):
    n = mxmn.shape[0]
    return Peaks(case=case, group="recovery/x", labels=tuple(f"r{k}" for k in range(n)),
                 max=mxmn[:, 0], t_max=np.zeros(n), min=mxmn[:, 1], t_min=np.zeros(n))


def test_pct_diff_is_pyyetis_rptpct_with_doabsmax(tmp_path):
    theirs, text = _pyyeti_rptpct(tmp_path, SELF, REF)
    (diff,) = compare_peaks([_peaks(SELF)], [_peaks(REF)])
    assert not diff.filtered.any()
    np.testing.assert_allclose(diff.pct, theirs["pct"], rtol=1e-13)
    np.testing.assert_allclose(diff.pct[:4], [4.0, -2.5, 100 * 3 / 52, -4.0], rtol=1e-13)
    centres, counts, share = histogram(diff.pct)
    np.testing.assert_allclose(np.column_stack([centres, counts, share]), theirs["hsto"])
    for x, value in within(diff.pct):
        assert f"{value:.1f}% of values are within {x}%" in text
    stats = re.search(r"\[Min, Max, Mean, StdDev\] = \[(.*)\]", text).group(1)
    assert [float(v) for v in stats.split(",")] == pytest.approx(statistics(diff.pct), abs=6e-3)


def test_a_reference_peak_below_1e_6_of_its_group_gets_no_pct():
    a = np.array([10.0, 2e-5, 3.0, 0.0])
    b = np.array([10.0, 9e-6, 0.0, 0.0])
    pct, filtered = pct_diff(a, b)
    assert filtered.tolist() == [False, True, True, True]
    assert pct[0] == 0.0 and np.isnan(pct[1:]).all()
    pct, filtered = pct_diff(a, np.array([10.0, 1e-5, 1.0, 1.0]))  # exactly 1e-6: kept
    assert not filtered.any()
    assert pct[1] == pytest.approx(100.0)
    assert pct_diff(a, np.zeros(4))[1].all()  # an all-zero reference: nothing to compare


def test_rows_are_matched_by_index_and_extra_rows_are_filtered():
    longer = np.vstack([SELF, [[5.0, -5.0]]])
    (diff,) = compare_peaks([_peaks(longer), _peaks(SELF, "other")], [_peaks(REF)])
    assert diff.case == "c" and diff.labels[-1] == "r7"
    assert diff.filtered[-1] and np.isnan(diff.reference_peak[-1])
    assert diff.compared.size == SELF.shape[0]
