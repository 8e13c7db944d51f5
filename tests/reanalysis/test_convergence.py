"""The octave tail's load weighting: the applied load's spectrum, the octave weights, and that
the tail splits each moved-up mode into its quasi-static part and its weighted dynamic part."""

from __future__ import annotations

import numpy as np
import pytest

from recla.cla.package import ModalLoad, run_cla, truncated
from recla.cms.craig_bampton import craig_bampton
from recla.demos import beam
from recla.dynamics.integrate import solve_modal
from recla.reanalysis import convergence
from recla.reanalysis.convergence import applied_spectrum, octave_tail, octave_weights

DT = 1e-3


@pytest.fixture(scope="module")
def package():
    main = beam.main_structure(DT)
    fe = beam.component_fe(1.0)
    original = craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs)
    return truncated(run_cla(main, original), 13)  # 5 + 8 modes, to 63.5 Hz


def _loaded(package, g, initial="rest"):
    time = np.arange(g.size) * DT
    load = ModalLoad(time=time, modal_force=package.phi_outputs[0][:, None] * g,
                     static_force=np.zeros((0, time.size)), initial=initial)
    return package.with_(loads={"c": load})


def test_a_step_from_rest_has_the_spectrum_of_a_step_and_none_from_static():
    """A constant 3 applied from rest steps at t = 0: its increments are (3, 0, 0, ...), so
    the amplitude is 3 / (2 sin(pi f dt)) exactly; from static equilibrium it has none."""
    force = np.full((1, 1000), 3.0)
    hz, amplitude = applied_spectrum(force, DT, "rest")
    np.testing.assert_allclose(amplitude[1:], 3.0 / (2 * np.sin(np.pi * hz[1:] * DT)),
                               rtol=1e-12)
    assert amplitude[0] == 0.0
    _, still = applied_spectrum(force, DT, "static")
    assert np.abs(still).max() < 1e-12
    raw = np.abs(np.fft.rfft(force[0]))[1:]  # the plain transform sees no step at all
    assert raw.max() < 1e-9


def test_a_step_drives_every_octave_as_its_content_says(package):
    """Under a step from rest the weights are the step's content per octave over the top
    octave's (closed form from its 1 / sin spectrum, near 1 well below the Nyquist
    frequency); a tone in the top octave lowers every weight."""
    f_max = float(package.frequency_hz.max())
    g = np.ones(4000)
    weights = octave_weights(_loaded(package, g), "c", 3)
    hz = np.fft.rfftfreq(g.size, DT)
    step = 1.0 / np.sin(np.pi * hz[1:] * DT)

    def content(lo, hi):
        return step[(hz[1:] > lo) & (hz[1:] <= hi)].sum()

    closed = [content(f_max * 2.0 ** (k - 1), f_max * 2.0**k) / content(f_max / 2, f_max)
              for k in (1, 2, 3)]
    np.testing.assert_allclose(weights, closed, rtol=1e-9)
    assert abs(weights[0] - 1) < 0.1
    time = np.arange(g.size) * DT
    toned = octave_weights(_loaded(package, g + 5 * np.sin(2 * np.pi * 40 * time)), "c", 3)
    assert np.all(toned < 0.5 * weights)


def test_with_unit_weights_the_tail_is_the_moved_up_modes_whole_response(package,
                                                                          monkeypatch):
    """The quasi-static part plus the dynamic remainder is the moved-up modes' response: with
    every weight 1 the tail is the sum over octaves of its peaks (the tail before the
    weighting); with the weights it is smaller under a drive tone in the top octave."""
    time = np.arange(4000) * DT
    loaded = _loaded(package, np.ones(time.size) + 5 * np.sin(2 * np.pi * 40 * time))
    weighted = octave_tail(loaded)[("c", "outputs/a")]
    monkeypatch.setattr(convergence, "octave_weights", lambda p, c, n: np.ones(n))
    whole = octave_tail(loaded)[("c", "outputs/a")]
    load = loaded.loads["c"]
    f = loaded.frequency_hz
    top = (f > f.max() / 2) & (f > 0)
    phi = loaded.phi_outputs
    peak = np.abs(phi @ solve_modal(loaded.omega, loaded.zeta, load.modal_force, DT,
                                    rigid=loaded.omega == 0).a).max()
    direct = sum(
        np.abs(phi[:, top] @ solve_modal(loaded.omega[top] * 2.0**k, loaded.zeta[top],
                                         load.modal_force[top], DT).a).max() / peak
        for k in (1, 2, 3)
    )
    np.testing.assert_allclose(whole, direct, rtol=1e-12)
    assert weighted < 0.8 * whole
