"""Every tolerance and size limit of recla, in one place.

Tolerances are relative: each is a fraction of a scale named in its description (the largest
entry or eigenvalue of the matrix concerned, or of the model it belongs to). They are loose
enough for matrices punched by Nastran at 8 significant digits and tight enough to catch a
transposed block or a sign error. A module that needs one imports it from here; none defines
its own.
"""

from __future__ import annotations

# --------------------------------------------------------------------------- matrix checks

SYMMETRY_RTOL = 1e-6
"""Largest ``max|A - A^T| / max|A|`` accepted as symmetric."""

SEMIDEFINITE_RTOL = 1e-8
"""Largest ``-min(eig A) / scale`` accepted as positive semidefinite, ``scale`` being the
largest ``|eig A|`` (or that of the enclosing matrix, for a block). The same rule marks the
negative directions of a reduced mass or damping."""

DENSE_LIMIT = 3000
"""Above this order, sparse factorisations take over from dense eigen-decompositions: in the
definiteness check (an LDL^T inertia count) and in truncated eigen-solutions (shift-invert
Lanczos)."""

# --------------------------------------------------------------------------- modes

RIGID_HZ = 1e-3
"""Modes below this frequency (Hz) are rigid-body modes and get exactly zero frequency."""

FLOOR_FACTOR = 100.0
"""A mode whose eigenvalue is below this multiple of its rounding floor
``eps |phi|^T |K| |phi|`` is rigid."""

MASSLESS_RTOL = 1e-10
"""Eigenvalues of ``M`` below this fraction of the largest one count as massless."""

DEGENERATE_RTOL = 1e-6
"""Modes this close in frequency (relative) form a degenerate cluster for truncation."""

CLUSTER_RTOL = 1e-8
"""Eigenvalues this close (relative) form one degenerate cluster of a CB mode basis."""

ALIGN_RTOL = 1e-6
"""Rows of a mode block smaller than this fraction of its largest entry do not fix its
canonical basis."""

# --------------------------------------------------------------------------- Craig-Bampton

MASS_NORMAL_RTOL = 1e-6
"""Largest ``max|M_qq - I|`` accepted as mass-normalised."""

CB_RTOL = 1e-8
"""Largest size of the CB stiffness terms that must vanish (``K_qb``, off-diagonal ``K_qq``),
relative to ``max|K|``."""

RIGID_RTOL = 1e-8
"""Eigenvalues of ``K_bb`` below this fraction of ``max|K|`` are rigid-body modes."""

STRAIN_RTOL = 1e-6
"""Largest ``max|K u_rb| / (max|K| max|u_rb|)`` of a rigid-body motion of the FE model."""

# --------------------------------------------------------------------------- time series

UNIFORM_RTOL = 1e-6
"""Largest relative spread of the time step accepted as uniform sampling."""

# --------------------------------------------------------------------------- reanalysis

RESIDUAL_RTOL = 1e-12
"""Residual-flexibility eigenvalues below this fraction of the largest are dropped from a
reanalysis basis."""

NOISE_RTOL = 1e-9
"""Residual-flexibility eigenvalues below this fraction of the largest eigenvalue of the
inertia-relief flexibility ``G_e`` are rounding noise and are set to zero (vendor side)."""

DEPENDENT_RTOL = 1e-10
"""Basis directions whose Jacobi-scaled ``M + K`` eigenvalue is below this fraction of the
largest are linearly dependent."""

ENRICH_RTOL = 1e-12
"""An enrichment direction whose energy norm, after orthogonalisation against the basis before
it (Jacobi-scaled), is below this is already in that basis and is dropped
(:mod:`recla.reanalysis.orthogonal`). Such a direction's main-structure part is a difference
of numbers of order 1 (``I - phi_c^T M_c phi_c``), known to about ``eps``; at ``1e-12`` it is
still known to about ``2e-4`` of itself. On the real model, directions down to ``1e-13``
carry real information (measured against an exact projection of the whole system)."""

NOISE_FACTOR = 100.0
"""An enrichment direction must also exceed this multiple of the rounding level seen in the
data (the most negative eigenvalue of a Gram matrix that must be semidefinite)."""

QUASI_STATIC_FACTOR = 10.0
"""Modes of a reduced changed system above this multiple of the highest frequency the data
describe (the changed component's highest fixed-interface mode, the package's highest mode)
are solved quasi-statically (:func:`recla.reanalysis.solve.reduce_changed_system`)."""

DAMPING_ON_STATIC_RTOL = 1e-12
"""Projected damping on massless coordinates above this fraction of ``max|C|`` is refused."""

# --------------------------------------------------------------------------- pairing

ZERO_RTOL = 1e-12
"""A shape whose norm is below this fraction of the largest in its matrix counts as zero."""

MAC_THRESHOLD = 0.8
"""MAC below which a chosen pair of modes is reported as weak."""
