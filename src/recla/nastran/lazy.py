"""pyyeti, imported on first use, without its side effects on numpy.

pyyeti is an optional dependency (the ``nastran`` extra): only the commands that read or write
Nastran files need it, so it is imported inside them. Its import sets numpy's global print
options (``legacy="1.13"``), which would change how every array prints afterwards; they are
restored.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from recla.errors import InputError


def pyyeti() -> SimpleNamespace:
    """pyyeti's modules recla uses: ``nastran``, ``op2``, ``op4``, ``n2p``, ``cb``, ``ode``.

    Raises
    ------
    InputError
        If pyyeti is not installed (``pip install recla[nastran]``).
    """
    options = np.get_printoptions()
    try:
        from pyyeti import cb, nastran, ode
        from pyyeti.nastran import n2p, op2, op4
    except ImportError:
        raise InputError(
            "pyyeti is not installed: the Nastran commands need it (pip install "
            "'recla[nastran]')", parameter="pyyeti",
        ) from None
    finally:
        np.set_printoptions(**options)
    return SimpleNamespace(nastran=nastran, op2=op2, op4=op4, n2p=n2p, cb=cb, ode=ode)
