"""Frequencies rounded on their own, refined from the shapes, and the shapes checked against
the component (recla.cla.frequencies).

A Craig-Bampton component's modal rows of a coupled mode's equation of motion involve the
component only, ``(K_c phi)_q = omega^2 (M_c phi)_q``, so exact shapes give back the exact
frequency of every mode that moves the component. docs/accuracy.md, "The frequencies
rounded too".
"""

from __future__ import annotations

import numpy as np
import pytest

from recla.cla.frequencies import (
    ModalRowWarning,
    modal_row_fit,
    refined_frequencies,
    with_refined_frequencies,
)
from recla.cla.package import run_cla, truncated
from recla.demos.accuracy_cases import sclv_cases
from recla.dynamics.rigid import DOUBLE, FLOAT32
from recla.reanalysis import methods
from recla.reanalysis.solve import reanalyze
from recla.results.compare import compare
from recla.studies.precision import rounded, rounded_package


@pytest.fixture(scope="module")
def sclv_45():
    cases = sclv_cases(n_modes=(45,))
    full = run_cla(cases.main, cases.original, residual=True)
    return truncated(full, 45, residual=True), cases.changes["stiffness"]


def test_float64_frequencies_are_never_replaced(sclv_45):
    exact, _ = sclv_45
    found = refined_frequencies(exact)
    assert found.unit_roundoff == DOUBLE and found.n_refined == 0
    assert with_refined_frequencies(exact) is exact


def test_float32_frequencies_come_back_from_exact_shapes(sclv_45):
    """36 of the 40 elastic frequencies fit their modal rows better than float32: refined,
    they agree with the exact ones to 2e-10 where float32 held them to 5.7e-8. The others
    keep the given value; the rigid-body modes stay at zero."""
    exact, _ = sclv_45
    given = exact.with_(frequency_hz=rounded(exact.frequency_hz, "float32"))
    found = refined_frequencies(given)
    assert found.unit_roundoff == FLOAT32
    elastic = exact.frequency_hz > 0
    assert 30 <= found.n_refined < int(elastic.sum())
    r = found.refined
    assert np.abs(found.frequency_hz[r] / exact.frequency_hz[r] - 1).max() < 1e-9
    assert np.abs(given.frequency_hz[r] / exact.frequency_hz[r] - 1).max() > 1e-8
    np.testing.assert_array_equal(found.frequency_hz[~r], given.frequency_hz[~r])
    assert not found.refined[~elastic].any()


@pytest.mark.parametrize(("method", "resolved"), [("enriched-residual", 1e-5),
                                                  ("enriched-residual-2", 5e-5)])
def test_the_reanalysis_follows_the_shapes_not_the_rounded_frequencies(sclv_45, monkeypatch,
                                                                        method, resolved):
    """The enriched bases with residual vectors on the stiffer spacecraft from a package
    whose frequencies alone are float32: 3e-4 of the peak from the exact package's answer as
    given; refined, enriched-residual 7e-7 (one BLAS thread) to 3.8e-6 (two), and
    enriched-residual-2 (auto) 4.7e-6 to 1.6e-5, whose answer on the exact package itself
    moves by 1.3e-4 of the accelerations' peak between one BLAS thread and two (the case
    set's displacement floors at 5 + 40 are 5e-6 to 7e-6 of the peak; docs/accuracy.md)."""
    exact, changed = sclv_45
    given = exact.with_(frequency_hz=rounded(exact.frequency_hz, "float32"))
    reference = reanalyze(exact, changed, method=method).responses

    def moved() -> float:
        return max(r.max_dev for r in compare(reanalyze(given, changed, method=method).responses,
                                              reference))

    refined = moved()
    monkeypatch.setattr(methods, "with_refined_frequencies", lambda package: package)
    assert refined < resolved < 1e-4 < moved()


def test_the_modes_satisfy_their_own_components_rows_and_not_anothers(sclv_45):
    """The package's modes fit its component's modal rows to 8.5e-10 in float64 and to
    1.2e-7 in float32 (frequencies too); with the changed spacecraft (its fixed-interface
    modes 30 % stiffer) in the original's place they miss by up to 1.4, and the
    reanalysis' basis warns, naming the dataset."""
    exact, changed = sclv_45
    assert modal_row_fit(exact) < 1e-8

    assert modal_row_fit(rounded_package(exact, "float32", frequencies=True)) < 1e-6
    other = exact.with_(component=changed)
    assert modal_row_fit(other) > 0.1
    with pytest.warns(ModalRowWarning, match=r"package /modes/phi_component: its elastic modes "
                      r"miss the component's modal equations by up to \S+ \(rounded data stay "
                      r"below 1e-04\): the component may not be the one the CLA coupled"):
        with_refined_frequencies(other)
