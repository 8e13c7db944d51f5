"""What a package supports (recla.reanalysis.package_check), on the paper's beam: the data's
precision, the rigid-body modes, the residual flexibility's rounding level, and the share of
each load's rate spectrum above the highest retained mode, in closed form for a sinusoid."""

from __future__ import annotations

import numpy as np
import pytest

from recla.cla.package import run_cla, truncated, without_residual_forces
from recla.demos.accuracy_cases import beam_cases
from recla.dynamics.rigid import DOUBLE, FLOAT32
from recla.reanalysis.convergence import load_above
from recla.reanalysis.package_check import check_package, residual_noise, worst_rate_above
from recla.report.model_check import package_check_text
from recla.studies.precision import rounded, rounded_package


@pytest.fixture(scope="module")
def package():
    model = beam_cases(dt=1e-3)
    return truncated(run_cla(model.main, model.original, residual=True), 13, residual=True)


def test_a_float64_package_and_its_eight_digit_copy(package):
    exact, rounded = check_package(package), check_package(rounded_package(package, 8))
    assert set(exact.precision) == {"/modes/frequency_hz", "/modes/phi_component",
                                    "/modes/phi_outputs", "/residual/flexibility",
                                    "/residual/mass", "/residual/second/coupling",
                                    "/residual/second/mass"}
    assert all(u == DOUBLE for u in exact.precision.values())
    # rounded_package leaves the frequencies (8 elastic: too few to tell, in any case) alone
    assert rounded.precision.pop("/modes/frequency_hz") == DOUBLE
    assert all(u == pytest.approx(5e-8) for u in rounded.precision.values())
    assert exact.rigid.n_rigid == 5 and rounded.rigid.held
    assert residual_noise(exact) < 1e-14 < 1e-10 < residual_noise(rounded) < 1e-7
    # The share the verdict reads is the largest of the per-case shares.
    assert worst_rate_above(exact) == load_above(package)
    text = package_check_text(rounded, "r8.h5")
    assert text.startswith("# Package check: r8.h5\n\n13 system modes (5 rigid)")
    assert "the reanalysis holds them rigid" in text
    assert "ask for it in double precision" in text
    assert "double precision" not in package_check_text(exact)
    assert "No residual" not in package_check_text(exact)
    bare = package_check_text(check_package(package.with_(residual=None, loads={
        name: load.with_(residual_force=None, residual_force_2=None)
        for name, load in package.loads.items()})))
    assert "No residual flexibility: the residual methods cannot run and auto runs enriched" \
        in bare
    unforced = package_check_text(check_package(without_residual_forces(package)))
    assert "No residual forces (/loads/<case>/residual_force)" in unforced
    assert exact.modal_fit < 1e-10 and rounded.modal_fit < 1e-6
    assert ": consistent" in text


def test_a_package_with_another_component_is_not_consistent(package):
    """The beam's package with its spacecraft's stiffness 30 % higher in the component: the
    rigid-body modes cannot tell (the interface is the same), the modal rows can."""
    c = package.component
    other = package.with_(component=c.with_(K=1.3 * c.K))
    check = check_package(other)
    assert not check.rigid.suspect and check.modal_fit > 0.1
    assert "NOT consistent: the component may not be the one the CLA coupled" in \
        package_check_text(check)


@pytest.mark.parametrize(("ratio", "share"), [(3.0, 1.0), (0.3, 0.0)])
def test_a_sinusoid_puts_its_whole_rate_above_the_modes_or_none(package, ratio, share):
    """Resultants ``sin(2 pi f t)`` over whole periods: the rate is a cosine at ``f``, all of
    its spectrum at one frequency, above the highest mode for ``f`` three times it and below
    for three tenths (to the leakage of sampling the cosine, 1e-12)."""
    f_max = float(package.frequency_hz.max())
    load = next(iter(package.loads.values()))
    dt = 1e-3
    periods = 40
    n = round(periods / (ratio * f_max) / dt)
    f = periods / (n * dt)  # a whole number of periods over the record
    time = dt * np.arange(n + 1)
    force = np.zeros((package.n_modes, time.size))
    force[package.frequency_hz == 0] = np.sin(2 * np.pi * f * time)
    sine = load.with_(time=time, modal_force=force,
                      static_force=np.zeros((package.n_static, time.size)),
                      residual_force=None, residual_force_2=None)
    check = check_package(package.with_(loads={"sine": sine}))
    assert check.rate_above["sine"] == pytest.approx(share, abs=1e-10)
    assert check.nyquist_hz["sine"] == pytest.approx(500.0)


def test_frequencies_in_float32_make_the_package_float32():
    """The frequencies are data the enriched bases lean on like the shapes (``diag(omega^2)``
    less the component's part is the main structure's stiffness): a package whose 22 elastic
    frequencies alone are float32 reports float32, and its check says so."""
    model = beam_cases(dt=1e-3)
    full = run_cla(model.main, model.original, residual=True)
    assert full.unit_roundoff == DOUBLE
    f32 = full.with_(frequency_hz=rounded(full.frequency_hz, "float32"))
    assert f32.unit_roundoff == FLOAT32
    check = check_package(f32)
    assert check.precision["/modes/frequency_hz"] == FLOAT32
    assert check.precision["/modes/phi_component"] == DOUBLE
    assert "/modes/frequency_hz float32" in package_check_text(check)
    # the beam's exact shapes know its frequencies better than float32 does
    assert check.frequencies.n_refined > 0
    assert f"takes {check.frequencies.n_refined} of the 22 elastic ones from the mode shapes" \
        in package_check_text(check)
    assert "ask for it in double precision" in package_check_text(check)
