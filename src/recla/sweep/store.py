"""A sweep's side folder of finished variants, and the sweep file assembled from it.

While a sweep runs, every finished variant is written as a complete HDF5 file of its own,
atomically, in the side folder ``SWEEP.h5.parts/`` beside the output::

    SWEEP.h5.parts/
        sweep.json        the manifest: hashes of the inputs and the arguments
        <name>.h5         one per finished variant, ok or failed (the layout of
                          /variants/<name> in the sweep file)

A file there is complete or absent (:mod:`recla.io.atomic`), so an interrupted sweep keeps
exactly the variants it finished. A re-run with the same arguments reads the manifest, refuses
if any hash differs, and computes only the missing variants. When every variant is recorded,
:func:`assemble` copies the parts into the sweep file in name order, adds the envelopes across
the variants, writes it atomically and removes the side folder. The sweep file holds nothing
that depends on scheduling or timing, so a resumed sweep's file equals an uninterrupted one's.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from recla.errors import InputError
from recla.io.atomic import atomic_folder, write_json
from recla.io.hdf5 import Provenance, atomic_output, sha256, stamp, write_labels
from recla.sweep.spec import Variant
from recla.sweep.variant import Outcome
from recla.version import __version__

MANIFEST = "sweep.json"
"""The manifest's name in the side folder."""

FORMAT = 1
"""The side folder's format version, in the manifest."""


def parts_folder(output: str | Path) -> Path:
    """The side folder of the sweep file ``output``: ``SWEEP.h5.parts`` beside it."""
    output = Path(output)
    return output.with_name(output.name + ".parts")


def part_file(folder: Path, name: str) -> Path:
    """The file of variant ``name`` in the side folder."""
    return folder / f"{name}.h5"


def open_parts(output: str | Path, manifest: Mapping[str, Any]) -> set[str]:
    """Create the side folder with its manifest, or check an existing one; the names of the
    variants it already holds.

    Raises
    ------
    InputError
        If an existing side folder was started with other inputs or arguments (naming what
        differs), or is not a sweep's side folder.
    """
    folder = parts_folder(output)
    manifest = {"format": FORMAT, **manifest}
    if not folder.exists():
        with atomic_folder(folder) as temporary:
            write_json(temporary / MANIFEST, manifest)
        return set()
    path = folder / MANIFEST
    try:
        found = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise InputError(f"is not a sweep's side folder (no readable {MANIFEST}); remove it "
                         "or choose another output", file=str(folder)) from None
    differ = sorted(key for key in set(manifest) | set(found)
                    if manifest.get(key) != found.get(key))
    if differ:
        raise InputError(
            f"holds a sweep started with other inputs or arguments ({', '.join(differ)} "
            "differ); re-run with the same ones to resume, or remove the folder to start "
            "again", file=str(folder))
    return {p.stem for p in folder.glob("*.h5") if not p.name.startswith(".")}


COMPACT_BYTES = 32_768
"""Datasets up to this size are stored in their object header (HDF5's compact layout): a
sweep file holds a few hundred thousand small peak vectors, and this halves the cost of
creating and copying each."""


def small_dataset(group: h5py.Group, name: str, data: np.ndarray) -> None:
    """A float64 dataset, in the compact layout when it is small."""
    data = np.ascontiguousarray(data, dtype=np.float64)
    if data.nbytes > COMPACT_BYTES or data.size == 0:
        group.create_dataset(name, data=data)
        return
    space = h5py.h5s.create_simple(data.shape)
    dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
    dcpl.set_layout(h5py.h5d.COMPACT)
    dataset = h5py.h5d.create(group.id, name.encode(), h5py.h5t.IEEE_F64LE, space, dcpl=dcpl)
    dataset.write(h5py.h5s.ALL, h5py.h5s.ALL, data)


def _write_peaks(group: h5py.Group, outcome: Outcome) -> None:
    for p in outcome.peaks:
        sub = group.create_group(f"peaks/{p.case}/{p.group}")
        for name in ("max", "min", "t_max", "t_min"):
            small_dataset(sub, name, getattr(p, name))


def _write_responses(group: h5py.Group, outcome: Outcome) -> None:
    for case, response in (outcome.responses or {}).items():
        sub = group.create_group(f"responses/{case}")
        sub.create_dataset("time", data=response.time)
        for part in ("component", "outputs"):
            for q in ("d", "v", "a"):
                sub.create_dataset(f"{part}/{q}", data=getattr(getattr(response, part), q))
        for name, y in response.recovered.items():
            sub.create_dataset(f"recovery/{name}", data=y)


def write_part(folder: Path, variant: Variant, outcome: Outcome) -> None:
    """Record one finished variant, atomically, as ``<name>.h5`` in the side folder.

    Attributes ``status`` ("ok" or "failed"), ``error`` (failed), ``trust``,
    ``trust_estimate``, ``trust_explanation`` and ``warnings`` (ok); datasets
    ``peaks/<case>/<group>/{max,min,t_max,t_min}``, ``modes/frequency_hz``, the spec
    variant's ``factors/{stiffness,mass}`` or the folder variant's ``component_file`` and
    ``component_sha256`` attributes, and ``responses`` when asked for.
    """
    with atomic_output(part_file(folder, variant.name)) as f:
        f.attrs["status"] = outcome.status
        if variant.stiffness is not None and variant.mass is not None:
            factors = f.create_group("factors")
            small_dataset(factors, "stiffness", variant.stiffness)
            small_dataset(factors, "mass", variant.mass)
        elif variant.file is not None:
            f.attrs["component_file"] = variant.file.name
            f.attrs["component_sha256"] = sha256(variant.file)
        if outcome.status == "failed":
            f.attrs["error"] = outcome.error
            return
        f.attrs["trust"] = outcome.trust
        f.attrs["trust_estimate"] = outcome.trust_estimate
        f.attrs["trust_explanation"] = outcome.trust_explanation
        write_labels(f, "warnings", outcome.warnings)
        small_dataset(f.create_group("modes"), "frequency_hz", outcome.frequency_hz)
        _write_peaks(f, outcome)
        _write_responses(f, outcome)


def _peak_groups(f: h5py.File) -> Iterable[tuple[str, str, h5py.Group]]:
    """``(case, group, node)`` of every peak group in a part file, in file order."""
    if "peaks" not in f:
        return
    for case, node in f["peaks"].items():
        found: list[tuple[str, h5py.Group]] = []
        node.visititems(lambda name, obj, found=found: found.append((name, obj))
                        if isinstance(obj, h5py.Group) and "max" in obj else None)
        for name, obj in found:
            yield case, name, obj


def assemble(
    output: str | Path,
    variants: tuple[Variant, ...],
    attributes: Mapping[str, Any],
    inputs: Provenance,
    labels: Mapping[str, tuple[str, ...]],
) -> tuple[dict[str, str], dict[str, int]]:
    """Write the sweep file from the side folder, then remove the folder.

    Parameters
    ----------
    output : path
        The sweep file.
    variants : tuple of Variant
        Every variant, each recorded in the side folder.
    attributes : mapping
        Root attributes (the options, the variants' source).
    inputs : Provenance
        Files to stamp (name and SHA-256), as every recla output.
    labels : mapping of group name to row labels
        Written beside the envelope of each group that has labels.

    Returns
    -------
    failed : dict of str to str
        The failed variants' errors, by name.
    verdicts : dict of str to int
        How many variants got each trust verdict.

    Notes
    -----
    ``/envelope/<case>/<group>/{max,min}`` is the largest maximum and the smallest minimum of
    each row over the variants whose status is "ok", and ``variant_max``, ``variant_min``
    name the variant that set each (the first one on a tie, in name order). A group whose row
    count differs between variants (folder variants with other recovery matrices) gets no
    envelope.
    """
    folder = parts_folder(output)
    failed: dict[str, str] = {}
    verdicts: dict[str, int] = {}
    tops: dict[tuple[str, str], list[tuple[str, np.ndarray, np.ndarray]]] = {}
    ordered = sorted(variants, key=lambda v: v.name)
    with atomic_output(output) as out:
        root = out.create_group("variants")
        for variant in ordered:
            with h5py.File(part_file(folder, variant.name), "r") as part:
                group = root.create_group(variant.name)
                for key in part:
                    part.copy(part[key], group)
                for key, value in part.attrs.items():
                    group.attrs[key] = value
                if part.attrs["status"] != "ok":
                    failed[variant.name] = str(part.attrs["error"])
                    continue
                verdict = str(part.attrs["trust"])
                verdicts[verdict] = verdicts.get(verdict, 0) + 1
                for case, name, node in _peak_groups(part):
                    tops.setdefault((case, name), []).append(
                        (variant.name, node["max"][()], node["min"][()]))
        for (case, name), rows in tops.items():
            sizes = {r[1].size for r in rows}
            if len(sizes) != 1 or len(rows) != len(ordered) - len(failed):
                continue
            top, bottom = np.vstack([r[1] for r in rows]), np.vstack([r[2] for r in rows])
            i_max, i_min = np.argmax(top, axis=0), np.argmin(bottom, axis=0)
            k = np.arange(top.shape[1])
            env = out.create_group(f"envelope/{case}/{name}")
            env.create_dataset("max", data=top[i_max, k])
            env.create_dataset("min", data=bottom[i_min, k])
            write_labels(env, "variant_max", tuple(rows[i][0] for i in i_max))
            write_labels(env, "variant_min", tuple(rows[i][0] for i in i_min))
            write_labels(env, "labels", tuple(labels.get(name, ())))
        for key, value in attributes.items():
            out.attrs[key] = value
        out.attrs["n_variants"] = len(ordered)
        out.attrs["n_failed"] = len(failed)
        out.attrs["recla_version"] = __version__
        stamp(out, inputs)
    shutil.rmtree(folder, ignore_errors=True)
    return failed, verdicts
