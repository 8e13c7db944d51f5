"""The variants of a sweep: a folder of changed component files, or a TOML spec.

A **folder** holds changed Craig-Bampton component files (``*.h5``); each is a variant named
by its file's stem, in sorted order. A **spec** is a TOML file of parametric changes of the
package's own component: scale factors on chosen fixed-interface modes' stiffness and mass.
Modes are numbered from 1. Three kinds of table, each optional and repeatable::

    [[variant]]                 # one variant with fixed factors, by mode number
    name = "soft-panel"
    stiffness = { 3 = 0.8, 4 = 0.8 }
    mass = { 3 = 1.1 }

    [[series]]                  # one variant per factor of a fixed list: series-1, -2, ...
    name = "tank-mounts"
    quantity = "stiffness"      # or "mass"
    modes = [5, 6]
    factors = [0.7, 0.85, 1.15, 1.3]

    [[monte_carlo]]             # count draws: mc-0000 ... mc-0999
    name = "mc"
    count = 1000
    seed = 2024
    stiffness = { modes = "all", distribution = "uniform", low = 0.8, high = 1.2 }
    mass = { modes = [1, 2], distribution = "lognormal", sigma = 0.05 }

A Monte Carlo draw ``k`` uses its own generator, seeded by ``(seed, k)``
(:func:`draw_generator`), so its factors do not depend on how the sweep is scheduled, on the
number of workers or on which draws a resumed run still has to do. Within a draw the stiffness
factors are drawn before the mass factors, mode by mode in the order given. A ``uniform``
factor lies in ``[low, high)``; a ``lognormal`` one is ``median exp(sigma z)``, ``z``
standard normal (``median`` defaults to 1).

Scaling a mode (:func:`scaled_component`): a stiffness factor ``s`` multiplies ``k_i``. A
mass factor ``f`` multiplies the mass that moves in mode ``i``: its generalized mass
``m_i``, its coupling to the boundary (its ``M_qb`` row, ``L_i``) and its share of the
boundary mass (``M_bb`` gains ``(f - 1) L_i^T L_i``, the mode's effective mass). The mode is
then re-normalised (``q_i = q~_i / sqrt(f)``) so that ``M_qq = I`` again: its ``M_qb`` row
becomes ``sqrt(f) L_i``, its stiffness ``s k_i / f`` and its recovery columns are divided by
``sqrt(f)``. Its frequency scales by ``sqrt(s / f)``, and the residual mass
``M_bb - sum L_i^T L_i`` is unchanged, so the changed mass stays positive semidefinite for
any factor (scaling ``m_i`` alone would not: with the SC-LV spacecraft, whose first modes
carry most of its mass, 4 draws in 6 of +-5 % on modes 1-2 turned ``M`` indefinite).
"""

from __future__ import annotations

import hashlib
import tomllib
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from recla.checks import fault, require_shape
from recla.cms.component import CraigBampton
from recla.cms.interface import with_interface_refreshed
from recla.errors import InputError
from recla.io.hdf5 import sha256
from recla.values import Value

Source = Literal["folder", "spec"]
"""Where a sweep's variants come from."""

Quantity = Literal["stiffness", "mass"]
QUANTITIES: tuple[Quantity, ...] = ("stiffness", "mass")

DISTRIBUTIONS = ("uniform", "lognormal")
"""The Monte Carlo distributions of a factor."""


@dataclass(frozen=True, eq=False, kw_only=True)
class Variant(Value):
    """One changed component of a sweep.

    Attributes
    ----------
    name : str
        The variant's name in the sweep file (``/variants/<name>``).
    file : Path or None
        The changed component file (a folder variant).
    sha256 : str
        That file's SHA-256 as it was read for the sweep's digest ("" for a spec variant).
    stiffness, mass : ndarray, shape (n_i,), or None
        The factors on each fixed-interface mode (a spec variant).
    """

    name: str
    file: Path | None = None
    sha256: str = ""
    stiffness: NDArray[np.float64] | None = None
    mass: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        if (self.file is None) == (self.stiffness is None):
            raise fault("variant", f"{self.name}: give a file or factors, not both or neither")
        if self.stiffness is not None:
            require_shape(self.mass, (np.size(self.stiffness),), "mass")


@dataclass(frozen=True, eq=False, kw_only=True)
class Variants(Value):
    """The variants of a sweep, in order, with a digest of where they came from.

    Attributes
    ----------
    source : {"folder", "spec"}
    path : Path
        The folder or the spec file.
    items : tuple of Variant
    digest : str
        SHA-256 of the spec file's bytes, or of the folder's sorted ``name sha256`` lines: a
        resumed sweep refuses variants whose digest changed.
    """

    source: Source
    path: Path
    items: tuple[Variant, ...]
    digest: str

    @property
    def names(self) -> tuple[str, ...]:
        """The variants' names, in order."""
        return tuple(v.name for v in self.items)


def check_name(name: Any, where: str) -> str:
    """Raise unless ``name`` can name a variant: a non-empty string without ``/`` or ``.``
    at its start."""
    if not isinstance(name, str) or not name or "/" in name or name.startswith("."):
        raise fault(where, f"is {name!r}; a variant name is non-empty text without '/' that "
                           "does not start with '.'")
    return name


def read_folder(folder: str | Path) -> Variants:
    """The component files ``*.h5`` of ``folder`` as variants named by their stems."""
    folder = Path(folder)
    files = sorted(folder.glob("*.h5"))
    if not files:
        raise InputError("holds no component files (*.h5)", file=str(folder))
    items = []
    for path in files:
        check_name(path.stem, path.name)
        items.append(Variant(name=path.stem, file=path, sha256=sha256(path)))
    lines = "".join(f"{v.name} {v.sha256}\n" for v in items)
    digest = hashlib.sha256(lines.encode()).hexdigest()
    return Variants(source="folder", path=folder, items=tuple(items), digest=digest)


def draw_generator(seed: int, index: int) -> np.random.Generator:
    """The generator of Monte Carlo draw ``index`` of a spec entry seeded ``seed``."""
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=(index,)))


def _table(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, dict):
        raise fault(where, f"is {value!r}, expected a table")
    return value


def _keys(table: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise fault(where, f"has unknown key(s) {', '.join(unknown)}; expected "
                           f"{', '.join(allowed)}")


def _factor(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not (
            np.isfinite(value) and value > 0):
        raise fault(where, f"is {value!r}, expected a finite factor > 0")
    return float(value)


def _integer(value: Any, where: str, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise fault(where, f"is {value!r}, expected an integer >= {least}")
    return int(value)


def _mode(value: Any, n_modes: int, where: str) -> int:
    """A 1-based mode number, as a 0-based index."""
    k = _integer(value, where, 1)
    if k > n_modes:
        raise fault(where, f"is mode {k}; the component has {n_modes} modes")
    return k - 1


def _modes(value: Any, n_modes: int, where: str) -> NDArray[np.int64]:
    if value == "all":
        return np.arange(n_modes)
    if not isinstance(value, list) or not value:
        raise fault(where, f"is {value!r}, expected \"all\" or a list of mode numbers")
    index = np.array([_mode(k, n_modes, f"{where}[{i}]") for i, k in enumerate(value)])
    if np.unique(index).size != index.size:
        raise fault(where, "repeats a mode")
    return index


def _fixed(entry: Mapping[str, Any], n_modes: int, where: str) -> Variant:
    _keys(entry, ("name", "stiffness", "mass"), where)
    factors = {}
    for quantity in QUANTITIES:
        f = np.ones(n_modes)
        for key, value in _table(entry.get(quantity, {}), f"{where}.{quantity}").items():
            mode = _mode(int(key) if key.isdigit() else key, n_modes, f"{where}.{quantity}.{key}")
            f[mode] = _factor(value, f"{where}.{quantity}.{key}")
        factors[quantity] = f
    name = check_name(entry.get("name"), f"{where}.name")
    return Variant(name=name, stiffness=factors["stiffness"], mass=factors["mass"])


def _series(entry: Mapping[str, Any], n_modes: int, where: str) -> list[Variant]:
    _keys(entry, ("name", "quantity", "modes", "factors"), where)
    name = check_name(entry.get("name"), f"{where}.name")
    quantity = entry.get("quantity")
    if quantity not in QUANTITIES:
        raise fault(f"{where}.quantity", f"is {quantity!r}, expected \"stiffness\" or \"mass\"")
    modes = _modes(entry.get("modes"), n_modes, f"{where}.modes")
    values = entry.get("factors")
    if not isinstance(values, list) or not values:
        raise fault(f"{where}.factors", f"is {values!r}, expected a list of factors")
    out = []
    for k, value in enumerate(values):
        f = np.ones(n_modes)
        f[modes] = _factor(value, f"{where}.factors[{k}]")
        unit = np.ones(n_modes)
        pair = (f, unit) if quantity == "stiffness" else (unit, f)
        out.append(Variant(name=f"{name}-{k + 1}", stiffness=pair[0], mass=pair[1]))
    return out


def _draw(rng: np.random.Generator, law: Mapping[str, Any], size: int) -> NDArray[np.float64]:
    if law["distribution"] == "uniform":
        return rng.uniform(law["low"], law["high"], size)
    return law["median"] * np.exp(law["sigma"] * rng.standard_normal(size))


def _law(value: Any, n_modes: int, where: str) -> dict[str, Any]:
    table = _table(value, where)
    distribution = table.get("distribution", "uniform")
    if distribution not in DISTRIBUTIONS:
        raise fault(f"{where}.distribution", f"is {distribution!r}; choose from "
                                             f"{', '.join(DISTRIBUTIONS)}")
    law: dict[str, Any] = {"distribution": distribution,
                           "modes": _modes(table.get("modes"), n_modes, f"{where}.modes")}
    if distribution == "uniform":
        _keys(table, ("modes", "distribution", "low", "high"), where)
        law["low"] = _factor(table.get("low"), f"{where}.low")
        law["high"] = _factor(table.get("high"), f"{where}.high")
        if law["high"] < law["low"]:
            raise fault(f"{where}.high", f"is {law['high']}, below low = {law['low']}")
    else:
        _keys(table, ("modes", "distribution", "median", "sigma"), where)
        law["median"] = _factor(table.get("median", 1.0), f"{where}.median")
        sigma = table.get("sigma")
        if isinstance(sigma, bool) or not isinstance(sigma, int | float) or not (
                np.isfinite(sigma) and sigma >= 0):
            raise fault(f"{where}.sigma", f"is {sigma!r}, expected a finite number >= 0")
        law["sigma"] = float(sigma)
    return law


def _monte_carlo(entry: Mapping[str, Any], n_modes: int, where: str) -> list[Variant]:
    _keys(entry, ("name", "count", "seed", "stiffness", "mass"), where)
    name = check_name(entry.get("name"), f"{where}.name")
    count = _integer(entry.get("count"), f"{where}.count", 1)
    seed = _integer(entry.get("seed"), f"{where}.seed", 0)
    laws = {q: _law(entry[q], n_modes, f"{where}.{q}") for q in QUANTITIES if q in entry}
    if not laws:
        raise fault(where, "draws nothing: give a stiffness or a mass table")
    width = len(str(count - 1))
    out = []
    for k in range(count):
        rng = draw_generator(seed, k)
        factors = {q: np.ones(n_modes) for q in QUANTITIES}
        for quantity, law in laws.items():
            factors[quantity][law["modes"]] = _draw(rng, law, law["modes"].size)
        out.append(Variant(name=f"{name}-{k:0{width}d}", stiffness=factors["stiffness"],
                           mass=factors["mass"]))
    return out


KINDS = ("variant", "series", "monte_carlo")
"""The tables of a spec."""


def read_spec(path: str | Path, n_modes: int) -> Variants:
    """The variants of the TOML spec at ``path`` for a component of ``n_modes`` modes."""
    path = Path(path)
    if not path.is_file():
        raise InputError("no such file", file=str(path))
    data = path.read_bytes()
    try:
        spec = tomllib.loads(data.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise InputError(f"is not a TOML spec ({error})", file=str(path)) from None
    try:
        _keys(spec, KINDS, "spec")
        items: list[Variant] = []
        for kind in KINDS:
            entries = spec.get(kind, [])
            if not isinstance(entries, list):
                raise fault(kind, f"is a {type(entries).__name__}; write it as [[{kind}]]")
            for k, entry in enumerate(entries):
                where = f"{kind}[{k}]"
                entry = _table(entry, where)
                if kind == "variant":
                    items.append(_fixed(entry, n_modes, where))
                elif kind == "series":
                    items += _series(entry, n_modes, where)
                else:
                    items += _monte_carlo(entry, n_modes, where)
        if not items:
            raise fault("spec", "defines no variants ([[variant]], [[series]], [[monte_carlo]])")
        counts = Counter(v.name for v in items)  # (list.count was quadratic: 2.7 s at 10,000)
        repeated = sorted(n for n, k in counts.items() if k > 1)
        if repeated:
            raise fault("spec", f"names the variant {repeated[0]!r} more than once")
    except InputError as error:
        raise InputError(f"{error.where}: {error.problem}", file=str(path)) from None
    digest = hashlib.sha256(data).hexdigest()
    return Variants(source="spec", path=path, items=tuple(items), digest=digest)


def read_variants(path: str | Path, n_modes: int) -> Variants:
    """A folder of component files or a TOML spec, by what ``path`` is."""
    path = Path(path)
    if path.is_dir():
        return read_folder(path)
    return read_spec(path, n_modes)


def scaled_component(
    component: CraigBampton, stiffness: NDArray[np.float64], mass: NDArray[np.float64]
) -> CraigBampton:
    """``component`` with each mode's stiffness and moving mass scaled, re-normalised.

    Parameters
    ----------
    component : CraigBampton
        The original component, ``M_qq = I``.
    stiffness, mass : ndarray, shape (n_i,)
        Factors ``s_i`` on ``k_i`` and ``f_i`` on the mass that moves in mode ``i``.

    Returns
    -------
    CraigBampton
        With ``L = M_qb`` and ``F = diag(f)``::

            M_qq' = M_qq (diagonal kept, off-diagonal entries scaled by sqrt(f_i f_j))
            M_qb' = F^1/2 L
            M_bb' = M_bb + L^T (F - I) L
            k_i'  = s_i k_i / f_i

        and the recovery columns of ``q`` divided by ``sqrt(f_i)``; the boundary forces
        ``ifl`` and ``ifl_net`` formed anew from ``M'`` and ``K'``.

    Notes
    -----
    Before re-normalisation the change is ``m_i -> f_i m_i``, ``L_i -> f_i L_i`` and
    ``M_bb -> M_bb + (f_i - 1) L_i^T L_i`` (the mode's effective mass scaled by ``f_i``);
    ``q = T q~`` with ``T = diag(f^-1/2)`` restores ``M_qq = I``. The Schur complement
    ``M_bb' - M_qb'^T M_qb' = M_bb - L^T L`` (the residual mass) is unchanged, so ``M'`` is
    positive semidefinite whenever ``M`` is.
    """
    n_i = component.n_modes
    require_shape(stiffness, (n_i,), "stiffness")
    require_shape(mass, (n_i,), "mass")
    root = np.sqrt(mass)
    t = np.ones(component.n_c)
    t[:n_i] = 1.0 / root
    M = component.M.copy()
    i = np.arange(n_i)
    q, b = slice(0, n_i), slice(n_i, None)
    M[q, q] = component.M[q, q] / np.outer(root, root)
    M[i, i] = component.M[i, i]
    L = component.M[q, b]
    M[q, b] = root[:, None] * L
    M[b, q] = M[q, b].T
    M[b, b] = component.M[b, b] + L.T @ ((mass - 1.0)[:, None] * L)
    K = component.K * t[:, None] * t[None, :]
    K[i, i] = component.K[i, i] * stiffness / mass
    recovery = {name: rec.mapped(lambda R: R * t[None, :])
                for name, rec in component.recovery.items()}
    # The boundary forces are [M_bq M_bb] and [0 K_bb] of the new M and K, not the old ones
    # mapped: a mass factor changes M_bq and M_bb (the model check refuses a stale ifl).
    return with_interface_refreshed(component.with_(M=M, K=K, recovery=recovery))
