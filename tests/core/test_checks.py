"""The shared input checks, including the sparse inertia path for large matrices."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from conftest import free_beam

from recla import checks
from recla.checks import negative_eigenvalue, require_semidefinite
from recla.errors import InputError


@pytest.fixture
def sparse_path(monkeypatch):
    monkeypatch.setattr(checks, "DENSE_LIMIT", 5)


def test_sparse_inertia_agrees_with_eigvalsh(sparse_path):
    M, K = free_beam(30)  # K: free-free, six zero eigenvalues; M: positive definite
    for A in (K, M, K + M):
        assert negative_eigenvalue(A) is None
        assert negative_eigenvalue(sp.csr_array(A)) is None
    bad = K.copy()
    bad[7, 7] -= 1e-3 * np.abs(K).max()  # one clearly negative direction
    assert np.linalg.eigvalsh(bad)[0] < 0
    assert negative_eigenvalue(sp.csr_array(bad)) is not None
    with pytest.raises(InputError, match="indefinite"):
        require_semidefinite(sp.csr_array(bad), "/K")


def test_dense_and_sparse_symmetry_and_finiteness():
    A = np.array([[2.0, 1.0], [1.0 + 1e-3, 2.0]])
    for form in (A, sp.csr_array(A)):
        with pytest.raises(InputError, match="not symmetric"):
            checks.require_symmetric(form, "/M")
    B = np.eye(3)
    B[1, 1] = np.nan
    for form in (B, sp.csr_array(B)):
        with pytest.raises(InputError, match="1 NaN"):
            checks.require_finite(form, "/M")
