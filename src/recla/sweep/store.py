"""A sweep's side folder of finished variants, and the sweep file assembled from it.

While a sweep runs, every finished variant is written as a complete HDF5 file of its own,
atomically, in the side folder ``SWEEP.h5.parts/`` beside the output::

    SWEEP.h5.parts/
        sweep.json        the manifest: hashes of the inputs and the arguments
        <name>.h5         one per finished variant, ok or failed: what the sweep file's
                          /variants/<name> holds, its peaks concatenated (:func:`part_content`)

A file there is complete or absent (:mod:`recla.io.atomic`), so an interrupted sweep keeps
exactly the variants it finished. A re-run with the same arguments reads the manifest, refuses
if any hash differs, and computes only the missing variants. When every variant is recorded,
The sweep file is written beside, atomically (:func:`sweep_file`): the variants recorded by an
earlier run are read back from their parts, each new one goes in as it is recorded, and when
all are in, the envelopes are added, the file is renamed into place and the side folder
removed. The sweep file holds nothing
that depends on scheduling or timing, so a resumed sweep's file equals an uninterrupted one's.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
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

FORMAT = 2
"""The side folder's format version, in the manifest (2: a part file's attributes in one JSON
text, its peaks concatenated)."""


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

PEAK_FIELDS = ("max", "min", "t_max", "t_min")
"""The per-row peak vectors of each case and group."""


class FastWriter:
    """Small float64 datasets and groups through HDF5's low-level calls, with one set of
    property lists for all (compact layout, no fill, no time stamps).

    A sweep file holds some 90 objects per variant (10,000 variants: 900,000); through h5py's
    high-level calls each costs about twice as much, and the time stamps HDF5 adds by default
    would make two runs' files differ byte for byte.
    """

    def __init__(self) -> None:
        self.compact = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
        self.compact.set_layout(h5py.h5d.COMPACT)
        self.compact.set_fill_time(h5py.h5d.FILL_TIME_NEVER)
        self.compact.set_obj_track_times(False)
        self.group_plist = h5py.h5p.create(h5py.h5p.GROUP_CREATE)
        self.group_plist.set_obj_track_times(False)
        self.link_plist = h5py.h5p.create(h5py.h5p.LINK_CREATE)
        self.link_plist.set_create_intermediate_group(True)
        self.spaces: dict[int, h5py.h5s.SpaceID] = {}

    def group(self, parent: h5py.h5g.GroupID, path: str) -> h5py.h5g.GroupID:
        """A new group at ``path`` under ``parent``, with any missing intermediate groups."""
        return h5py.h5g.create(parent, path.encode(), lcpl=self.link_plist,
                               gcpl=self.group_plist)

    def dataset(self, parent: h5py.h5g.GroupID, name: str, data: np.ndarray) -> None:
        """A 1-D float64 dataset: compact when small, h5py's default layout otherwise."""
        data = np.ascontiguousarray(data, dtype=np.float64)
        if data.ndim != 1 or data.nbytes > COMPACT_BYTES or data.size == 0:
            h5py.Group(parent).create_dataset(name, data=data)
            return
        space = self.spaces.get(data.size)
        if space is None:
            space = self.spaces[data.size] = h5py.h5s.create_simple(data.shape)
        dataset = h5py.h5d.create(parent, name.encode(), h5py.h5t.IEEE_F64LE, space,
                                  dcpl=self.compact)
        dataset.write(h5py.h5s.ALL, h5py.h5s.ALL, data)


PartContent = tuple[dict[str, Any], dict[str, np.ndarray]]
"""A part's attributes (JSON-ready) and its arrays by path."""

PeakTable = dict[tuple[str, str], dict[str, np.ndarray]]
"""A variant's peaks: ``{(case, group): {"max": ..., "min": ..., "t_max": ..., "t_min": ...}}``."""


def part_content(variant: Variant, outcome: Outcome) -> PartContent:
    """What the part file of a finished variant holds, and its sweep file group: ``meta``
    and ``arrays`` (:func:`write_part`).

    ``meta`` is a JSON-ready dict of the variant's attributes as in the sweep file's
    ``/variants/<name>`` (``status``, ``error``, ``trust``, ``trust_estimate``,
    ``trust_explanation``, ``component_file``, ``component_sha256``), its ``warnings`` and the
    ``case``, ``group`` and row count of each peak group; the arrays ``factors/stiffness``,
    ``factors/mass``, ``modes/frequency_hz``, ``peaks/{max,min,t_max,t_min}`` (every group's
    rows, concatenated in that order) and, when asked for, ``responses/<case>/...`` as in the
    sweep file. A part is then a dozen HDF5 objects, about 4 ms to write, against some ninety
    for the variant's group of the sweep file.
    """
    meta: dict[str, Any] = {"status": outcome.status}
    arrays: dict[str, np.ndarray] = {}
    if variant.stiffness is not None and variant.mass is not None:
        arrays["factors/stiffness"] = np.asarray(variant.stiffness, dtype=np.float64)
        arrays["factors/mass"] = np.asarray(variant.mass, dtype=np.float64)
    elif variant.file is not None:
        meta["component_file"] = variant.file.name
        meta["component_sha256"] = sha256(variant.file)
    if outcome.status == "failed":
        meta["error"] = outcome.error
    else:
        meta.update(trust=outcome.trust, trust_estimate=outcome.trust_estimate,
                    trust_explanation=outcome.trust_explanation,
                    warnings=list(outcome.warnings),
                    peaks=[[p.case, p.group, p.n_rows] for p in outcome.peaks])
        arrays["modes/frequency_hz"] = np.asarray(outcome.frequency_hz, dtype=np.float64)
        for name in PEAK_FIELDS:
            arrays[f"peaks/{name}"] = np.concatenate(
                [getattr(p, name) for p in outcome.peaks] or [np.zeros(0)])
        for case, response in (outcome.responses or {}).items():
            arrays[f"responses/{case}/time"] = response.time
            for part in ("component", "outputs"):
                for q in ("d", "v", "a"):
                    arrays[f"responses/{case}/{part}/{q}"] = getattr(getattr(response, part), q)
            for key, y in response.recovered.items():
                arrays[f"responses/{case}/recovery/{key}"] = y
    return meta, arrays


def write_part(folder: Path, name: str, content: PartContent) -> None:
    """Record one finished variant's :func:`part_content`, atomically, as ``<name>.h5`` in the
    side folder: the ``meta`` as a JSON text in the root attribute ``meta``, each array as a
    float64 dataset at its path."""
    meta, arrays = content
    writer = FastWriter()
    with atomic_output(part_file(folder, name)) as f:
        f.attrs["meta"] = json.dumps(meta)
        for path, data in arrays.items():
            head, _, leaf = path.rpartition("/")
            writer.dataset(f.require_group(head).id if head else f.id, leaf, data)


def read_part(path: Path) -> PartContent:
    """A part file's attributes (the JSON ``meta``) and arrays.

    Raises
    ------
    InputError
        If it is not a readable part file (it was changed after the sweep wrote it).
    """
    arrays: dict[str, np.ndarray] = {}

    def take(name: str, node: object) -> None:
        if isinstance(node, h5py.Dataset):
            if node.dtype != np.float64:
                raise ValueError(f"{name} is not float64")
            arrays[name] = node[()]

    try:
        with h5py.File(path, "r") as f:
            meta = json.loads(str(f.attrs["meta"]))
            f.visititems(take)
        if not isinstance(meta, dict) or meta.get("status") not in ("ok", "failed"):
            raise ValueError("no status")
        peak_table(meta, arrays)
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise InputError(f"is not a readable part file ({error}); remove it and re-run to "
                         "compute that variant again", file=str(path)) from None
    return meta, arrays


def peak_table(meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> PeakTable:
    """A part's peaks, case and group by case and group, in the order written.

    Raises
    ------
    ValueError
        If the arrays do not hold the rows ``meta`` lists.
    """
    table: PeakTable = {}
    edges = np.cumsum([0] + [int(rows) for _, _, rows in meta.get("peaks", ())])
    fields = {name: arrays.get(f"peaks/{name}", np.zeros(0)) for name in PEAK_FIELDS}
    if any(v.dtype != np.float64 or v.shape != (edges[-1],) for v in fields.values()):
        raise ValueError(f"the peaks are not {edges[-1]} float64 rows")
    for k, (case, group, _) in enumerate(meta.get("peaks", ())):
        table[(str(case), str(group))] = {
            name: values[edges[k]:edges[k + 1]] for name, values in fields.items()}
    return table


ATTRIBUTES = ("status", "error", "trust", "trust_estimate", "trust_explanation",
              "component_file", "component_sha256")
"""A part's ``meta`` entries that become attributes of ``/variants/<name>``."""


def write_variant(out: h5py.Group, meta: Mapping[str, Any],
                  arrays: Mapping[str, np.ndarray], writer: FastWriter) -> PeakTable:
    """Write a part's variant into the sweep file's group ``out`` (``/variants/<name>``);
    its peaks, for the envelopes."""
    for key in ATTRIBUTES:
        if key in meta:
            out.attrs[key] = meta[key]
    write_labels(out, "warnings", tuple(meta.get("warnings", ())))
    heads: dict[str, h5py.h5g.GroupID] = {}
    for path in ("factors/stiffness", "factors/mass", "modes/frequency_hz"):
        if path in arrays:
            head, name = path.split("/")
            if head not in heads:
                heads[head] = writer.group(out.id, head)
            writer.dataset(heads[head], name, arrays[path])
    peaks = peak_table(meta, arrays)
    cases: dict[str, h5py.h5g.GroupID] = {}
    for (case, group), values in peaks.items():
        if case not in cases:
            cases[case] = writer.group(out.id, f"peaks/{case}")
        node = writer.group(cases[case], group)
        for name in PEAK_FIELDS:
            writer.dataset(node, name, values[name])
    for path, data in arrays.items():
        if path.startswith("responses/"):
            out.create_dataset(path, data=data)
    return peaks


class SweepFile:
    """The sweep file while it is written (:func:`sweep_file`): each recorded variant goes in
    as it comes, and :meth:`finish` adds the envelopes and the root attributes.

    Variants may come in any order (as the workers finish them): HDF5 keeps a group's members
    in name order, and the envelopes are formed in name order at the end, so the file does
    not depend on the order.
    """

    def __init__(self, out: h5py.File) -> None:
        self._out = out
        self._root = out.create_group("variants").id
        self._writer = FastWriter()
        self._tops: dict[tuple[str, str], list[tuple[str, np.ndarray, np.ndarray]]] = {}
        self.failed: dict[str, str] = {}
        self.verdicts: dict[str, int] = {}
        self.names: set[str] = set()

    def add(self, name: str, meta: Mapping[str, Any], arrays: Mapping[str, np.ndarray]) -> None:
        """Write variant ``name`` (a part's content: :func:`part_content`, :func:`read_part`)."""
        group = h5py.Group(self._writer.group(self._root, name))
        peaks = write_variant(group, meta, arrays, self._writer)
        self.names.add(name)
        if meta["status"] != "ok":
            self.failed[name] = str(meta.get("error", ""))
            return
        verdict = str(meta.get("trust", ""))
        self.verdicts[verdict] = self.verdicts.get(verdict, 0) + 1
        for key, values in peaks.items():
            self._tops.setdefault(key, []).append((name, values["max"], values["min"]))

    def finish(self, attributes: Mapping[str, Any], inputs: Provenance,
               labels: Mapping[str, tuple[str, ...]]) -> None:
        """The envelopes across the variants, and the root attributes.

        Parameters
        ----------
        attributes : mapping
            Root attributes (the options, the variants' source).
        inputs : Provenance
            Files to stamp (name and SHA-256), as every recla output.
        labels : mapping of group name to row labels
            Written beside the envelope of each group that has labels.

        Notes
        -----
        ``/envelope/<case>/<group>/{max,min}`` is the largest maximum and the smallest minimum
        of each row over the variants whose status is "ok", and ``variant_max``,
        ``variant_min`` name the variant that set each (the first one on a tie, in name
        order). A group whose row count differs between variants (folder variants with other
        recovery matrices) gets no envelope.
        """
        out = self._out
        n_ok = len(self.names) - len(self.failed)
        for (case, name), rows in self._tops.items():
            rows = sorted(rows, key=lambda row: row[0])
            if len({r[1].size for r in rows}) != 1 or len(rows) != n_ok:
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
        out.attrs["n_variants"] = len(self.names)
        out.attrs["n_failed"] = len(self.failed)
        out.attrs["recla_version"] = __version__
        stamp(out, inputs)


@contextmanager
def sweep_file(output: str | Path) -> Iterator[SweepFile]:
    """Write the sweep file ``output`` atomically: it appears when the block ends normally
    (after :meth:`SweepFile.finish`), and a failure or an interrupt leaves nothing (the side
    folder keeps what was recorded)."""
    with atomic_output(output) as out:
        yield SweepFile(out)


def remove_parts(output: str | Path) -> None:
    """Remove the side folder of the written sweep file ``output``."""
    shutil.rmtree(parts_folder(output), ignore_errors=True)
