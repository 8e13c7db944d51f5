"""A sweep's side folder of finished variants: the manifest and one part file per variant.

While a sweep runs, every finished variant is written as a complete HDF5 file of its own,
atomically, in the side folder ``SWEEP.h5.parts/`` beside the output::

    SWEEP.h5.parts/
        sweep.json        the manifest: hashes of the inputs and the arguments
        <name>.h5         one per finished variant, ok or failed: its group of the sweep
                          file at /variant, and a JSON summary in the root attribute meta

A file there is complete or absent (:mod:`recla.io.atomic`), so an interrupted sweep keeps
exactly the variants it finished. A re-run with the same arguments reads the manifest, refuses
if any hash differs, and computes only the missing variants.

Who writes what
---------------
A variant's group is some ninety HDF5 objects, and creating each costs HDF5 about 80 µs: on
two cores, the process that records the variants cannot also create them without holding the
workers back. So the worker that computed a variant also builds its part, as an HDF5 file in
memory (:func:`part_image`), and returns the file's bytes; the recording process writes them
to the side folder (:func:`write_part`), and once every variant is there, copies each
``/variant`` into the sweep file in one HDF5 call (:class:`recla.sweep.store.SweepFile`). The
workers need no access to the side folder, so this holds on a remote cluster too.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import h5py

from recla.errors import InputError
from recla.io.atomic import atomic_file, atomic_folder, write_json
from recla.sweep.layout import (
    FastWriter,
    PeakTable,
    listing,
    outcome_peaks,
    read_peaks,
    write_variant,
)
from recla.sweep.spec import Variant
from recla.sweep.variant import Outcome

MANIFEST = "sweep.json"
"""The manifest's name in the side folder."""

FORMAT = 3
"""The side folder's format version, in the manifest (3: a part file holds the variant's group
of the sweep file at ``/variant``; 2 held its peaks concatenated, 1 the group at the root)."""

PART_GROUP = "variant"
"""Where a part file holds the variant's group of the sweep file."""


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


def part_meta(outcome: Outcome, peaks: PeakTable) -> dict[str, Any]:
    """A part's JSON summary: ``status``, ``error``, ``trust`` and ``peaks``, the
    ``[case, group, n_rows]`` of each peak group in order (what the recording process needs
    of a part it reads back: the summary's counts and the envelopes)."""
    return {"status": outcome.status, "error": outcome.error, "trust": outcome.trust,
            "peaks": listing(peaks)}


def part_image(variant: Variant, outcome: Outcome, writer: FastWriter | None = None) -> bytes:
    """The bytes of the part file of a finished variant, built in memory.

    The file holds the variant's group of the sweep file at ``/variant``
    (:func:`recla.sweep.layout.write_variant`) and the root attribute ``meta``, a JSON text
    (:func:`part_meta`). HDF5's core driver without a backing store builds it in memory, and
    its file image is what a worker returns.
    """
    writer = writer or FastWriter()
    access = h5py.h5p.create(h5py.h5p.FILE_ACCESS)
    access.set_fapl_core(block_size=1 << 16, backing_store=False)
    handle = h5py.File(h5py.h5f.create(f"{variant.name}.h5".encode(), h5py.h5f.ACC_TRUNC,
                                       fapl=access))
    try:
        handle.attrs["meta"] = json.dumps(part_meta(outcome, outcome_peaks(outcome)))
        write_variant(h5py.Group(writer.group(handle.id, PART_GROUP)), variant, outcome,
                      writer)
        handle.flush()
        return bytes(handle.id.get_file_image())
    finally:
        handle.close()


def write_part(folder: Path, name: str, image: bytes) -> Path:
    """Record one finished variant's :func:`part_image`, atomically, as ``<name>.h5`` in the
    side folder; its path."""
    path = part_file(folder, name)
    with atomic_file(path) as temporary:
        Path(temporary).write_bytes(image)
    return path


def read_part(path: Path) -> tuple[dict[str, Any], PeakTable]:
    """A part file's JSON summary (:func:`part_meta`) and its variant's peaks.

    Raises
    ------
    InputError
        If it is not a readable part file (it was changed after the sweep wrote it).
    """
    try:
        with h5py.File(path, "r") as f:
            meta = json.loads(str(f.attrs["meta"]))
            if not isinstance(meta, dict) or meta.get("status") not in ("ok", "failed"):
                raise ValueError("no status")
            group = f[PART_GROUP]
            if not isinstance(group, h5py.Group) or group.attrs.get("status") != \
                    meta["status"]:
                raise ValueError(f"/{PART_GROUP} is not the variant's group")
            peaks = read_peaks(group, meta.get("peaks", ()))
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise InputError(f"is not a readable part file ({error}); remove it and re-run to "
                         "compute that variant again", file=str(path)) from None
    return meta, peaks
