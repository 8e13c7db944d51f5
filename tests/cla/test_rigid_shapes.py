"""The package's rigid-body modes held rigid at the component (recla.cla.rigid_shapes), on the
paper's beam: a float64 package is rigid already and stays as it is, and a package whose
shapes no rounding explains is reported, not changed. The beam's interface is statically
determinate, so rounding cannot strain it: tests/studies/test_real_model.py checks the
holding on pyyeti's outboard, whose four interface grids rounding does strain."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from recla.cla.package import run_cla, truncated
from recla.cla.rigid_shapes import RigidShapeWarning, rigid_shapes, with_rigid_shapes
from recla.demos.accuracy_cases import beam_cases
from recla.studies.precision import rounded_package


@pytest.fixture(scope="module")
def package():
    model = beam_cases(dt=1e-3)
    return truncated(run_cla(model.main, model.original, residual=True), 9, residual=True)


def _strain(p):
    """``max |K phi_r| / (max|K| max|phi_r|)`` of the rigid columns at the component."""
    c = p.component
    phi = p.phi_component[:, p.frequency_hz == 0]
    return np.abs(c.K @ phi).max() / (np.abs(c.K).max() * np.abs(phi).max())


def test_a_float64_package_is_rigid_to_its_eigen_solution_and_left_alone(package):
    found = rigid_shapes(package)
    assert found.n_rigid == int(np.count_nonzero(package.frequency_hz == 0)) > 0
    assert found.deviation < 1e-12
    assert _strain(package) < 1e-12
    moved = with_rigid_shapes(package).phi_component - package.phi_component
    assert np.abs(moved).max() <= 1e-12 * np.abs(package.phi_component).max()


def test_shapes_no_rounding_explains_are_reported_and_kept(package):
    """Rigid columns with a part on the fixed-interface modes of 1e-3 (another component's
    modes, say) are not rigid motions of this component: reported, and used as given."""
    rounded = rounded_package(package, 8)
    phi = rounded.phi_component.copy()
    rigid = np.flatnonzero(package.frequency_hz == 0)
    phi[0, rigid] += 1e-3 * np.abs(phi[:, rigid]).max()
    odd = rounded.with_(phi_component=phi)
    with pytest.warns(RigidShapeWarning, match=r"package /modes/phi_component: its \d+ rigid-body "
                      r"modes are 0.001 from rigid at the component"):
        kept = with_rigid_shapes(odd)
    assert kept is odd
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert with_rigid_shapes(rounded) is not rounded  # explained: held, silently
