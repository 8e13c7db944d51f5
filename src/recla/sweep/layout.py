"""One variant's group of a sweep file, ``/variants/<name>``: written from an outcome, and its
peaks read back.

A variant's group holds its attributes (``status``, ``error``, ``trust``, ``trust_estimate``,
``trust_explanation``, ``component_file``, ``component_sha256``), its ``warnings``, its
factors or frequencies, and one ``peaks/<case>/<group>/{max,min,t_max,t_min}`` vector per
case and response group: some ninety small HDF5 objects (docs/formats.md). It is written
once, by the worker that computed the variant, into its part file
(:func:`recla.sweep.parts.part_image`); the sweep file receives it by HDF5's object copy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import h5py
import numpy as np

from recla.io.hdf5 import write_labels
from recla.sweep.spec import Variant
from recla.sweep.variant import Outcome

COMPACT_BYTES = 32_768
"""Datasets up to this size are stored in their object header (HDF5's compact layout): a
sweep file holds a few hundred thousand small peak vectors, and this halves the cost of
creating and copying each."""

PEAK_FIELDS = ("max", "min", "t_max", "t_min")
"""The per-row peak vectors of each case and group."""

PeakTable = dict[tuple[str, str], dict[str, np.ndarray]]
"""A variant's peaks: ``{(case, group): {"max": ..., "min": ..., "t_max": ..., "t_min": ...}}``."""

PeakListing = Sequence[tuple[str, str, int]]
"""The ``(case, group, n_rows)`` of each peak group of a variant, in the order written."""


class FastWriter:
    """Small float64 datasets and groups through HDF5's low-level calls, with one set of
    property lists for all (compact layout, no fill, no time stamps).

    A variant's group is some 90 objects (10,000 variants: 900,000); through h5py's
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
        # The memory type given (the array is native float64): h5py would otherwise derive it
        # from the array's dtype at each call, 20 of a dataset's 70 µs.
        dataset.write(h5py.h5s.ALL, h5py.h5s.ALL, data, mtype=h5py.h5t.NATIVE_DOUBLE)


def variant_attributes(variant: Variant, outcome: Outcome) -> dict[str, Any]:
    """The attributes of ``/variants/<name>``, JSON-ready: ``status`` and, as they apply,
    ``error``, ``trust``, ``trust_estimate``, ``trust_explanation``, ``component_file`` and
    ``component_sha256``."""
    attributes: dict[str, Any] = {"status": outcome.status}
    if variant.file is not None:
        attributes["component_file"] = variant.file.name
        attributes["component_sha256"] = variant.sha256
    if outcome.status == "failed":
        attributes["error"] = outcome.error
    else:
        attributes.update(trust=outcome.trust, trust_estimate=outcome.trust_estimate,
                          trust_explanation=outcome.trust_explanation)
    return attributes


def outcome_peaks(outcome: Outcome) -> PeakTable:
    """An outcome's peaks by case and group (empty for a failed variant)."""
    return {(p.case, p.group): {name: getattr(p, name) for name in PEAK_FIELDS}
            for p in outcome.peaks}


def write_variant(out: h5py.Group, variant: Variant, outcome: Outcome,
                  writer: FastWriter) -> None:
    """Write a finished variant's group of the sweep file into ``out``: its attributes,
    ``warnings``, ``factors/{stiffness,mass}`` (a spec variant), ``modes/frequency_hz``, every
    ``peaks/<case>/<group>/{max,min,t_max,t_min}`` and, when the outcome has them, the full
    histories ``responses/<case>/...`` as in a reanalysis result."""
    for key, value in variant_attributes(variant, outcome).items():
        out.attrs[key] = value
    write_labels(out, "warnings", outcome.warnings)
    if variant.stiffness is not None and variant.mass is not None:
        factors = writer.group(out.id, "factors")
        writer.dataset(factors, "stiffness", variant.stiffness)
        writer.dataset(factors, "mass", variant.mass)
    if outcome.status != "ok":
        return
    writer.dataset(writer.group(out.id, "modes"), "frequency_hz", outcome.frequency_hz)
    cases: dict[str, h5py.h5g.GroupID] = {}
    for (case, group), values in outcome_peaks(outcome).items():
        if case not in cases:
            cases[case] = writer.group(out.id, f"peaks/{case}")
        node = writer.group(cases[case], group)
        for name in PEAK_FIELDS:
            writer.dataset(node, name, values[name])
    for case, response in (outcome.responses or {}).items():
        out.create_dataset(f"responses/{case}/time", data=response.time)
        for part in ("component", "outputs"):
            for q in ("d", "v", "a"):
                out.create_dataset(f"responses/{case}/{part}/{q}",
                                   data=getattr(getattr(response, part), q))
        for key, y in response.recovered.items():
            out.create_dataset(f"responses/{case}/recovery/{key}", data=y)


def read_peaks(group: h5py.Group, listing: PeakListing) -> PeakTable:
    """The peaks of a variant's group, case and group as ``listing`` gives them.

    Raises
    ------
    ValueError, KeyError, TypeError
        If a listed vector is missing, is not float64, or does not hold the listed rows.
    """
    table: PeakTable = {}
    for case, name, rows in listing:
        node = group[f"peaks/{case}/{name}"]
        values = {}
        for field in PEAK_FIELDS:
            data = node[field]
            if not isinstance(data, h5py.Dataset) or data.dtype != np.float64 or \
                    data.shape != (int(rows),):
                raise ValueError(f"peaks/{case}/{name}/{field} is not {rows} float64 rows")
            values[field] = data[()]
        table[(str(case), str(name))] = values
    return table


def listing(peaks: Mapping[tuple[str, str], Mapping[str, np.ndarray]]) -> list[list[Any]]:
    """The JSON-ready ``[case, group, n_rows]`` of each peak group, in order."""
    return [[case, group, int(values["max"].size)] for (case, group), values in peaks.items()]
