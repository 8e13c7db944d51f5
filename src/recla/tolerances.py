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

PART_INDEFINITE_RTOL = 1e-4
"""A part of a model (the main structure) may be indefinite on its own by up to this fraction
of its largest eigenvalue, with a warning: a Nastran residual less a superelement is, on the
interface (-1.0e-5 in pyyeti's CLA test data). Beyond it the part is refused."""

DENSE_LIMIT = 3000
"""Above this order, sparse factorisations take over from dense eigen-decompositions: in the
definiteness check (an LDL^T inertia count) and in truncated eigen-solutions (shift-invert
Lanczos), whose dense path would need several n x n matrices. At or below it, a truncated
eigen-solution takes the path of lower estimated cost (:mod:`recla.dynamics.eigencost`)."""

# --------------------------------------------------------------------------- eigen-solver cost

DENSE_FLOPS = 10.0
"""Flops of the dense eigen-path per ``n^3``: condensation, ``eigh`` with vectors, and the
sharpening of the low end (:mod:`recla.dynamics.eigencost`)."""

DENSE_FLOP_RATE = 5e9
"""Flops per second of the dense path (LAPACK, one core of the project's machine)."""

SPARSE_FLOP_RATE = 1e9
"""Flops per second of the sparse path (SuperLU solves and ARPACK, memory-bound)."""

SPARSE_OVERHEAD = 2e-3
"""Seconds of the sparse path's fixed set-up (SuperLU, ARPACK, the purification)."""

# --------------------------------------------------------------------------- modes

RIGID_HZ = 1e-3
"""Modes below this frequency (Hz) are rigid-body modes and get exactly zero frequency."""

FLOOR_FACTOR = 100.0
"""A mode whose eigenvalue is below this multiple of its rounding floor
``eps |phi|^T |K| |phi|`` is rigid."""

NOISE_FACTOR = 1.0
"""A mode whose eigenvalue is below this multiple of the RMS change that the rounding of the
stored data causes (``recla.dynamics.rigid.data_noise``) is rigid. Measured on the outboard +
inboard of pyyeti's CLA test data rounded to 8 digits and to float32: the 6 rigid modes sit at
0.14 of it or less, the first elastic mode (1.7 Hz) at 2e4 times it."""

BORDERLINE_FACTOR = 3.0
"""A mode within this factor of the data's noise, either way, may be rigid or elastic: it is
reported with a warning."""

PRECISION_DIGITS = (5, 12)
"""The significant decimal digits a matrix may have been rounded to (a DMIG punch has 8, a
small-field card 5 or more). Numbers exact at fewer digits are taken as exact values."""

ROUNDED_FRACTION = 0.25
"""Data are taken as rounded to a precision when at least this fraction of their non-zero
entries need every digit (or bit) of it; otherwise they are short exact numbers."""

ROUNDED_MIN_ENTRIES = 16
"""Fewer non-zero entries than this cannot show a precision: they count as float64."""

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

INTERFACE_RTOL = 1e-6
"""Largest difference between a component's boundary-force recovery ``ifl`` and the boundary
rows of its ``M`` and ``K`` it is formed from, as a fraction of ``max|M|`` or ``max|K|``: a
float32 copy of either passes, an ``ifl`` left from before a change of ``K`` does not."""

CB_RTOL = 1e-8
"""Largest size of the CB stiffness terms that must vanish (``K_qb``, off-diagonal ``K_qq``),
relative to ``max|K|``."""

RIGID_RTOL = 1e-8
"""Eigenvalues of ``K_bb`` below this fraction of ``max|K|`` are rigid-body modes (the
absolute floor of the rigid-mode rule for a boundary stiffness, whose Guyan condensation
leaves noise of about this size; ``recla.dynamics.rigid``)."""

STRAIN_RTOL = 1e-6
"""Largest ``max|K u_rb| / (max|K| max|u_rb|)`` of a rigid-body motion of the FE model."""

RIGID_SHAPE_RTOL = 1e-6
"""A package's rigid-body modes further than this from rigid at the component (relative to
their largest entry, ``recla.cla.rigid_shapes``) and beyond what their rounding explains are
reported: the component is likely not the one the CLA coupled. Float64 packages from the
library's CLA are rigid to 1.9e-10 (pyyeti's outboard), rounded ones to their rounding."""

MODAL_ROW_RTOL = 1e-4
"""A package's elastic modes whose component's modal rows, ``(K_c phi)_q = omega^2
(M_c phi)_q``, they miss by more than this (relative to ``|(K_c phi)_q|``,
``recla.cla.frequencies``) are reported: the component is likely not the one the CLA coupled.
Judged on the modes that keep at least :data:`MODAL_ROW_SHARE` of their unit modal mass in
the component. On the case set's packages the worst such fit is 4.9e-12 (beam), 8.5e-10
(SC-LV) and 3.1e-11 (real model) in float64, and at most 3e-7 at eight digits or in float32;
with the changed component in the original's place it is 0.23 to 1.4
(``benchmarks/modal_rows.py``)."""

MODAL_ROW_SHARE = 0.01
"""The least share of a mode's unit modal mass in the component for :data:`MODAL_ROW_RTOL` to
judge it: a mode that barely moves the component fits its rows only relatively badly (0.73
on SC-LV launch-vehicle modes), whatever the data."""

# --------------------------------------------------------------------------- damping

MAX_DAMPING_RATIO = 1.0
"""Damping ratios are refused from this value up (critical damping): a ratio of 2 is almost
always 2 % typed as a ratio, and the modal damping rule is meant for lightly damped modes."""
FRAME_RTOL = 1e-6
"""Largest ``max|T^T T - I|`` of a boundary grid's output frame ``T``: a frame written at 8
significant digits or in float32 passes; a scaled or sheared one, which would scale the
rigid-body mass and the net interface loads without a word, does not."""

RIGID_GEOMETRY_RTOL = 1e-6
"""Largest ``max|K_bb R| / (max|K_c| max(1, max|R|))`` of the rigid-body motions ``R`` that a
boundary geometry describes, before the net interface loads warn (:mod:`recla.cms.interface`).
"""

# --------------------------------------------------------------------------- time integration

RIGID_DAMPING_RTOL = 1e-9
"""A rigid-body mode of a coupled system whose row and column of the modal damping
``Phi^T C Phi`` are below this fraction of its largest entry is undamped: it is integrated
exactly as a double integral, apart from the elastic modes, and that roundoff is dropped (as
pyyeti drops it). A projected damping carries about 1e-12 there (1.4e-9 against 1028 on the
SC-LV model); a real dashpot on a rigid-body motion is far above it."""

DEFECTIVE_RCOND = 1e-11
"""Smallest reciprocal condition number of the complex eigenvectors of a coupled system's
elastic modes accepted without a warning: below it the modes are nearly defective (coupled
critical damping) and the exact modal recurrences lose accuracy."""

DAMPING_SYMMETRY_RTOL = 1e-13
"""A modal damping symmetric to this fraction of its largest entry lets the left eigenvectors
of the complex modes follow from the right ones (a J-symmetry), without a factorisation."""

LEFT_EIGENVECTOR_RTOL = 1e-10
"""The left eigenvectors from the J-symmetry are used when they invert the right ones to this
fraction on a random probe (``U (U^-1 x) = x``); otherwise (repeated eigenvalues, whose
eigenvectors LAPACK returns in no particular basis) an LU factorisation gives them."""

PERTURBED_MIN_MODES = 64
"""From this many elastic modes a coupled system's complex modes are first sought by refinement
from the undamped modes (:mod:`recla.dynamics.perturbed_modes`), ``dgeev`` the fallback;
below it ``dgeev`` alone (cheap there, and no iteration's overhead)."""

# --------------------------------------------------------------------------- time series

UNIFORM_RTOL = 1e-6
"""Largest relative spread of the time step accepted as uniform sampling."""

TIME_RESOLUTION_RTOL = 1e-6
"""Sample times are trusted to this fraction of the largest ``|t|``: times written at 8
significant digits or in float32 (about 6e-8 of ``|t|``) jitter the step by that much, which on
a long record is far more than :data:`UNIFORM_RTOL` of the step. The step is taken as the mean
step, ``(t[-1] - t[0]) / (n_t - 1)``, which that jitter barely moves."""

# --------------------------------------------------------------------------- reanalysis

RESIDUAL_RTOL = 1e-12
"""Residual-flexibility eigenvalues below this fraction of the largest are dropped from a
reanalysis basis."""

NOISE_RTOL = 1e-14
"""The vendor side's rounding level of the residual flexibility ``G``
(:func:`recla.cla.residual.residual_vectors`): directions below this fraction of ``G``'s own
largest eigenvalue are set to zero, and all of ``G`` is when its largest is below this
fraction of the inertia-relief flexibility ``G_e``'s (a package that keeps every mode: ``G``
then measured at most 5e-16 of ``G_e``, on the beam).

Formed without the cancellation, ``G`` agrees with the sum over the dropped modes to the
rounding of ``G`` itself, not of ``G_e``: its eigenvalues down to 7e-15 of ``G``'s largest
(6e-18 of ``G_e``) on the real model at 25 modes agree to 0.5 %, and down to 4e-17 on the
SC-LV model at 5 + 40 to 0.6 %; below 1e-16 of ``G``'s largest they are noise.
Until 2026-12-24 this was 1e-9 of ``G_e``, a level from the cancelling formula, and it threw
real directions away: the beam's package at 5 + 4 modes lost a pair at 1.1e-9 of ``G``'s
largest, the enriched basis then left out one of the package's own 20.7 Hz modes as
spurious, and auto erred 33 times the floor; on the SC-LV model 27 trust estimates fell below
the true error. Now the vendor's packages give the case set's counts of the packages summed
from the all-mode CLA (docs/accuracy.md, "Vendor-built packages"). A reanalysis makes its own
cut, :data:`RESIDUAL_RTOL` of ``G``'s largest."""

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

ENRICH_BEFORE_RESIDUAL_RTOL = 1e-8
""":data:`ENRICH_RTOL` for the enrichment block of ``enriched-residual`` on a package whose
loads carry their residual forces (the residual vectors are orthogonalised against that
block next). The package takes its modes as exactly
orthonormal; their shapes at the component, through which the enrichment's cross terms are
formed, are so only to about ``1e-13`` (Jacobi-scaled, on the real model). An enrichment
direction of norm ``mu`` carries that inconsistency amplified by ``1 / mu``, and the residual
block's Gram matrix inherits it: on the real model at 25 modes its most negative eigenvalue was
``-4e-3`` (``-4e-6`` with the system's own Gram matrix), so its noise rule kept 17 of 37
residual vectors and not those the loads drive. From ``1e-10`` the boundary forces there come
to ``1e-3`` of their floor instead of ``0.43``, and the case set is the same up to ``1e-5``. A
vendor's own 16-mode package of the same model (the README's example) is less consistent: cut
to 11 or 13 modes for the trust indicator's companion, it lost every residual vector up to
``1e-10`` (boundary forces 35-40 % off, the estimate 185 % against a true 0.19 %) and keeps them
from ``1e-9``. ``1e-8`` sits inside that plateau (docs/accuracy.md, "The residual vectors
forced"). ``enriched`` alone, with no block after its enrichment, keeps
``ENRICH_RTOL``: at 57 modes on the real model it needs its directions down to ``1e-12``. So
does ``enriched-residual`` on a package without the residual forces, whose residual vectors
take no load: cut at ``1e-8``, its boundary forces there went from 0.33 to 0.57 of the floor
and its trust estimates to 0.65 of the true error. Where the block's own Gram matrix shows
the data's rounding (a package at eight digits or in float32), :data:`CARRIED_NOISE_FACTOR`
cuts it harder still, by the same argument."""

ENRICH_NOISE_FACTOR = 100.0
"""An enrichment direction must also exceed this multiple of the rounding level seen in the
data (the most negative eigenvalue of a Gram matrix that must be semidefinite). A residual
vector must exceed it too, on the residual flexibility's eigenvalues
(:func:`recla.reanalysis.methods._residual_vectors`)."""

CARRIED_NOISE_FACTOR = 100.0
"""A block of a Ritz basis that later blocks are orthogonalised against keeps a direction only
above this multiple of :data:`ENRICH_NOISE_FACTOR` times its rounding level
(:func:`recla.reanalysis.orthogonal.orthogonal_block`, Notes): its rounding, divided by the
direction's norm, is what the later blocks would see as theirs. On the outboard's 21-mode
package in float32, the trust indicator's 13-mode companion kept an enrichment direction at
``1.2e-5`` over a rounding level of ``8e-8``; the residual block after it then read a most
negative eigenvalue of ``-5.9e-3`` and kept 17 of its 39 vectors, and the companion's boundary
forces moved 1.2 times their peak from the exact package's. Cut at ``1e4`` times the rounding
level, the block keeps 16 of its 22 directions, the residual block reads ``-4.6e-7`` and
keeps 23, and the forces move ``8.3e-4`` of their peak. On the case set the factor
changes nothing from 10 to 1e5 on packages at eight digits and in float32 (at 1e4 two more
real-model rows come above half the floor), and nothing at all on exact packages, whose
enrichment blocks show no rounding (docs/accuracy.md, "Rounding a block hands on")."""

ROUNDOFF_NOISE_FACTOR = 100.0
"""The residual vectors' second block takes this multiple of the unit roundoff ``u`` of the
moments it is built from as its least noise
(:func:`recla.reanalysis.orthogonal.orthogonal_blocks`' ``floor``), so it keeps a direction
only above ``ENRICH_NOISE_FACTOR * ROUNDOFF_NOISE_FACTOR * u``: a kept direction of
Jacobi-scaled norm ``mu``, scaled by ``1 / sqrt(mu)``, carries the data's rounding into the
reduced matrices as ``u / mu``, here at most ``1e-4``, the bound the carried-noise rule puts on
what a block hands on (:data:`CARRIED_NOISE_FACTOR`). Its rounding need not show as a negative
eigenvalue: on the paper's beam at eight digits and 5 + 4 modes, where the first block keeps
none of its 17 vectors, the second's Gram matrix reads no lower than ``-2.2e-8``, and it kept
two directions at ``5.7e-5`` and ``5.8e-5``, about 1100 times ``u`` (``5e-8``), besides its
six at ``2.3e-3`` to ``0.99``. Cut at ``1e4 u`` (``5e-4``), the case set at eight digits has the
beam's ``auto`` above the floor in 8 of 24 rows, against 14 (``enriched-residual`` 11), and
nothing else moves at eight digits, in float32 or on exact packages, whose ``u`` is
float64's (docs/accuracy.md, "The second block's own rounding"; 2 of 24 since the first
block is deferred, "The first block deferred")."""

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

# --------------------------------------------------------------------------- loads reports

PCT_FILTER_RTOL = 1e-6
"""A row whose reference peak is below this fraction of the largest reference peak of its
group gets no percent difference (:mod:`recla.results.percent`)."""
