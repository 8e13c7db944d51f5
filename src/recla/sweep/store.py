"""The sweep file, assembled from the side folder's part files once every variant is there.

The sweep file is written beside its destination, atomically (:func:`sweep_file`): every
variant goes in from its part file (those of an earlier run and this run's alike), the
envelopes are added, the file is renamed into place and the side folder
(:mod:`recla.sweep.parts`) removed. The sweep file holds nothing that depends
on scheduling or timing, so a resumed sweep's file equals an uninterrupted one's.
"""

from __future__ import annotations

import shutil
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from recla.io.hdf5 import Provenance, atomic_output, stamp, write_labels
from recla.sweep.layout import PeakTable
from recla.sweep.parts import PART_GROUP, parts_folder
from recla.version import __version__


class SweepFile:
    """The sweep file while it is written (:func:`sweep_file`): each recorded variant goes in
    by :meth:`add`, and :meth:`finish` adds the envelopes and the root attributes.

    Variants may come in any order: HDF5 keeps a group's members
    in name order, and the envelopes are formed in name order at the end, so the file does
    not depend on the order.
    """

    def __init__(self, out: h5py.File) -> None:
        self._out = out
        self._root = out.create_group("variants").id
        self._copy = h5py.h5p.create(h5py.h5p.OBJECT_COPY)
        self._link = h5py.h5p.create(h5py.h5p.LINK_CREATE)
        self._tops: dict[tuple[str, str], list[tuple[str, np.ndarray, np.ndarray]]] = {}
        self.failed: dict[str, str] = {}
        self.verdicts: dict[str, int] = {}
        self.names: set[str] = set()

    def add(self, name: str, part: Path, meta: Mapping[str, Any], peaks: PeakTable) -> None:
        """Copy variant ``name``'s group from its part file into ``/variants/<name>``.

        Parameters
        ----------
        name : str
        part : Path
            The variant's part file (:func:`recla.sweep.parts.write_part`).
        meta : mapping
            Its JSON summary (:func:`recla.sweep.parts.part_meta`).
        peaks : PeakTable
            Its peaks, for the envelopes.

        Notes
        -----
        HDF5's object copy (``H5Ocopy``) copies the group with everything in it, attributes
        and compact datasets as they are, in one call: for an SC-LV variant's ninety objects
        about 2.3 ms on 2026-12-15's machine, against about 9 ms to create them again here,
        and 0.6 ms on 2026-12-24's.
        """
        source = h5py.h5f.open(str(part).encode(), h5py.h5f.ACC_RDONLY)
        try:
            h5py.h5o.copy(source, PART_GROUP.encode(), self._root, name.encode(),
                          copypl=self._copy, lcpl=self._link)
        finally:
            source.close()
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
            # One concatenation of the 1-D vectors (vstack makes each 2-D first: 2 s of the
            # 10,000-variant sweep's end).
            top = np.concatenate([r[1] for r in rows]).reshape(len(rows), -1)
            bottom = np.concatenate([r[2] for r in rows]).reshape(len(rows), -1)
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
