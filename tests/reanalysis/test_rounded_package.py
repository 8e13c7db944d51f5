"""A package as Nastran files hold it, rounded to eight significant digits.

A vendor's package arrives at about eight significant digits. Its residual flexibility is then
slightly indefinite, and its smallest positive eigenvalues are rounding: a residual vector
built on one is noise scaled up by ``1 / sqrt(g)``. On the SC-LV model's 45-mode package with
the stiffness change that made ``residual-vectors`` fail outright (the reduced mass came out
at -4.6e294: "M: has no mass"). docs/accuracy.md, "A package at eight significant digits".
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from recla.cla.package import run_cla, truncated
from recla.demos.accuracy_cases import beam_cases, sclv_cases
from recla.dynamics.rigid import unit_roundoff
from recla.errors import NumericalError
from recla.reanalysis.methods import package_basis
from recla.reanalysis.solve import reanalyze, reduce_changed_system
from recla.results.compare import compare
from recla.studies.precision import rounded, rounded_package


def test_rounding_keeps_the_digits_a_punch_file_holds():
    values = np.array([[1.23456789012, -9.87654321987e-20], [0.0, 2.0 / 3.0]])
    assert rounded(values, 8).tolist() == [[1.2345679, -9.8765432e-20], [0.0, 0.66666667]]
    assert rounded(values, 3).tolist() == [[1.23, -9.88e-20], [0.0, 0.667]]


def test_rounding_to_float32_is_what_a_single_precision_op4_holds():
    """Each entry is the nearest float32 (relative error at most 2^-24), and recla's precision
    inference reads such data back as float32."""
    values = np.random.default_rng(0).normal(size=(40, 40))
    single = rounded(values, "float32")
    np.testing.assert_array_equal(single, values.astype(np.float32).astype(np.float64))
    assert np.abs(single / values - 1).max() <= 2.0**-24
    assert unit_roundoff(single) == 2.0**-24


@pytest.fixture(scope="module")
def sclv_45():
    cases = sclv_cases(n_modes=(45,))
    full = run_cla(cases.main, cases.original, residual=True)
    changed = cases.changes["stiffness"]
    return truncated(full, 45, residual=True), changed, run_cla(cases.main, changed)


def test_residual_vectors_on_a_rounded_package_move_by_a_sliver_of_their_error(sclv_45):
    exact, changed, rerun = sclv_45
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reference = reanalyze(exact, changed, method="residual-vectors")
        rounded = reanalyze(rounded_package(exact), changed, method="residual-vectors")
    moved = {r.group: r.max_dev for r in compare(rounded.responses, reference.responses)}
    error = {r.group: r.max_dev for r in compare(reference.responses, rerun.responses)}
    for group in ("recovery/dtm", "recovery/atm"):
        assert moved[group] < 0.01 * error[group], group


def test_a_basis_with_no_positive_mass_is_refused_naming_the_method(sclv_45):
    """What the rounded package used to build: a reduced mass of -4.6e294. It is the basis
    that is at fault, not an input, and the error says so instead of "M: has no mass"."""
    exact, changed, _ = sclv_45
    basis = package_basis(exact, "residual-vectors")
    component = basis.B.T @ changed.M @ basis.B
    broken = basis.with_(main_M=-component - np.eye(component.shape[0]))  # M_r = -I
    with pytest.raises(NumericalError) as caught:
        reduce_changed_system(exact, changed, "residual-vectors", basis=broken)
    assert str(caught.value).startswith("method: 'residual-vectors' gives a reduced changed "
                                        "system with no positive mass")


def test_the_second_block_keeps_only_what_stands_above_its_datas_rounding():
    """The paper's beam at 5 + 4 modes, its package at eight digits: the first block of
    residual vectors keeps none of its 17 vectors, and the second's Gram matrix holds two
    directions at 1100 times the data's unit roundoff, with no negative eigenvalue below
    -2.2e-8 to show it. Cut at its
    data's unit roundoff (``ROUNDOFF_NOISE_FACTOR``), the second-order basis errs less than the
    first-order one in the recovered displacements and accelerations; keeping them, it erred
    0.87 and 1.01 of their peaks against 0.034 and 0.74 (docs/accuracy.md, "The second
    block's own rounding")."""
    cases = beam_cases(n_modes=(9,))
    full = run_cla(cases.main, cases.original, residual=True)
    changed = cases.changes["paper"]
    rerun = run_cla(cases.main, changed)
    package = rounded_package(truncated(full, 9, residual=True), 8)
    error = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for method in ("enriched-residual", "enriched-residual-2"):
            result = reanalyze(package, changed, method=method)
            error[method] = {r.group: r.max_dev
                             for r in compare(result.responses, rerun.responses)}
    for group in ("recovery/dtm", "recovery/atm"):
        assert error["enriched-residual-2"][group] < error["enriched-residual"][group], group


def test_the_first_block_deferred_keeps_what_the_second_would_inherit_as_noise():
    """The SC-LV model at 5 + 8 modes, its package at eight digits: the first block of
    residual vectors, cut as a block that the second follows, kept none of its directions, and
    the second stood in for it alone (the ignition accelerations after the interface-mass
    change erred 0.31 of their peak, against 0.079 on the exact package). Deferred to the end
    of the basis, the directions only that cut dropped stay, and the answer is within 1.5
    times the exact package's (docs/accuracy.md, "The first block deferred")."""
    cases = sclv_cases(n_modes=(13,))
    full = run_cla(cases.main, cases.original, residual=True)
    changed = cases.changes["interface mass"]
    rerun = run_cla(cases.main, changed)
    exact = truncated(full, 13, residual=True)
    error = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for label, package in (("exact", exact), ("8 digits", rounded_package(exact, 8))):
            result = reanalyze(package, changed, method="enriched-residual-2")
            error[label] = {(r.case, r.group): r.max_dev
                            for r in compare(result.responses, rerun.responses)}
    key = ("ignition", "recovery/atm")
    assert error["8 digits"][key] < 1.5 * error["exact"][key]
