"""Modal superposition: physical responses from modal coordinates.

With mass-normalised modes ``Phi`` (n, n_j) and static modes ``Psi`` (n, n_s) of
:mod:`recla.dynamics.modal`, a physical response is::

    x = Phi Q + Psi Q_s,    x' = Phi Q' + Psi Q_s',    x'' = Phi Q'' + Psi Q_s''

where ``Q`` solves the uncoupled modal equations (:func:`recla.dynamics.integrate.solve_modal`)
and ``Q_s`` follows the force on the static modes
(:func:`recla.dynamics.integrate.static_response`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from recla.dynamics.integrate import Response


def superpose(
    Q: Response, Q_s: Response, Phi: NDArray[np.float64], Psi: NDArray[np.float64]
) -> Response:
    """Physical response ``x = Phi Q + Psi Q_s`` (and its rates) from modal coordinates.

    Parameters
    ----------
    Q : Response
        Modal coordinates, each (n_j, n_t).
    Q_s : Response
        Static-mode coordinates, each (n_s, n_t).
    Phi : ndarray, shape (n, n_j)
        Mode shapes at the rows wanted.
    Psi : ndarray, shape (n, n_s)
        Static modes at the same rows.

    Returns
    -------
    Response
        Each (n, n_t).

    Notes
    -----
    Without static modes (``n_s = 0``, a package without residual vectors) the static terms
    are skipped rather than formed as zeros: an empty product still writes a full (n, n_t)
    array and the sum reads it again, which was half this function's time in a sweep.
    """
    if Psi.shape[1] == 0:
        return Response(d=Phi @ Q.d, v=Phi @ Q.v, a=Phi @ Q.a)
    return Response(
        d=Phi @ Q.d + Psi @ Q_s.d, v=Phi @ Q.v + Psi @ Q_s.v, a=Phi @ Q.a + Psi @ Q_s.a
    )
