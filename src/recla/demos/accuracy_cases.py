"""The accuracy case set of the demonstrations and the real model (docs/accuracy.md).

Each model gets the same kinds of change, made on its CB component
(:mod:`recla.studies.changes`), at its paper's truncations and one more:

==================  =========================  =========================  ====================
change              beam                       SC-LV                      real
==================  =========================  =========================  ====================
``paper``           beam A's stiffness x 2     the paper's part-by-part   -
                                               change
``stiffness``       (the paper's change)       every stiffness x 1.3      every stiffness x 1.3
``mass``            every mass x 1.2           every mass x 1.2           every mass x 1.2
``interface mass``  10 % of beam A's mass      10 % of the spacecraft's   10 % of the outboard's
                    at point 5                 mass                       on its 4 grids
``local mode``      mode 1 (x bending) k x     the dominant mode's k x    the dominant mode's
                    1.3                        1.3                        k x 1.3 (mode 3)
==================  =========================  =========================  ====================

Truncations: 5 + 2, 5 + 4 and 5 + 8 modes on the beam, 5 + 8, 5 + 20 and 5 + 40 on the SC-LV,
6 + 15, 6 + 19 and 6 + 51 on the real model: pyyeti's outboard on its inboard under the seven
TOES liftoff cases, imported by :mod:`recla.nastran` as ``recla demo nastran`` imports it
(:func:`recla.demos.nastran.imported_models`; needs pyyeti).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from recla.cla.coupling import MainStructure
from recla.cms.component import CraigBampton
from recla.demos import beam, nastran, sclv
from recla.demos import sclv_model as model
from recla.studies import changes
from recla.studies.accuracy import ModelCases
from recla.studies.study import STUDY_METHODS

BEAM_MODES = (7, 9, 13)
SCLV_MODES = (13, 25, 45)
REAL_MODES = (21, 25, 57)
"""The real model's truncations (rigid modes included): to 29, 48 and 148 Hz."""
TOES_CASES = tuple(range(7))
"""The seven TOES liftoff cases of pyyeti's ``toes_ffns.mat`` (rows, 0-based)."""
INTERFACE_TRANSLATIONS = np.array([[0, 1, 2]])
"""The single interface node's ``ux, uy, uz`` (both demonstrations)."""


def beam_cases(dt: float = beam.DT, n_modes: tuple[int, ...] = BEAM_MODES) -> ModelCases:
    """The beam's cases."""
    original, doubled = beam.components()
    return ModelCases(
        name="beam",
        main=beam.main_structure(dt),
        original=original,
        changes={
            "paper": doubled,
            "mass": changes.heavier(original, 1.2),
            "interface mass": changes.interface_mass(
                original, INTERFACE_TRANSLATIONS, 0.1 * beam.TOTAL_MASS
            ),
            "local mode": changes.local_mode(original, 1.3, mode=0),
        },
        n_modes=n_modes,
        methods=STUDY_METHODS,
    )


def sclv_cases(
    size: model.Size = "full", n_modes: tuple[int, ...] = SCLV_MODES
) -> ModelCases:
    """The SC-LV model's cases (``size="small"`` for tests)."""
    parts = sclv.components(size)
    original = parts.original
    return ModelCases(
        name=f"sclv ({size})" if size != "full" else "sclv",
        main=model.main_structure(size=size),
        original=original,
        changes={
            "paper": parts.paired,
            "stiffness": changes.stiffer(original, 1.3),
            "mass": changes.heavier(original, 1.2),
            "interface mass": changes.interface_mass(
                original, INTERFACE_TRANSLATIONS, 0.1 * model.spacecraft_mass()
            ),
            "local mode": changes.local_mode(original, 1.3),
        },
        n_modes=n_modes,
        methods=STUDY_METHODS,
    )


def real_changes(original: CraigBampton) -> dict[str, CraigBampton]:
    """The real model's changes of the outboard: every stiffness x 1.3, every mass x 1.2, 10 %
    of its mass on the interface grids' translations, and its dominant mode's stiffness
    x 1.3 (mode 3, 84 % of the Rx mass)."""
    return {
        "stiffness": nastran.stiffer(original),
        "mass": changes.heavier(original, 1.2),
        "interface mass": changes.interface_mass(
            original, changes.grid_translations(original),
            0.1 * changes.rigid_mass(original),
        ),
        "local mode": changes.local_mode(original, 1.3),
    }


def real_cases(
    n_modes: tuple[int, ...] = REAL_MODES,
    load_cases: tuple[int, ...] = TOES_CASES,
    data: Path | None = None,
) -> ModelCases:
    """The real model's cases: pyyeti's outboard on its inboard under the TOES ``load_cases``
    (rows of ``toes_ffns.mat``), imported from pyyeti's data (``data``, by default the
    installed package's) by :mod:`recla.nastran`."""
    main, original = nastran.imported_models(load_cases, data)
    return real_model_cases(main, original, n_modes)


def real_model_cases(
    main: MainStructure, original: CraigBampton, n_modes: tuple[int, ...] = REAL_MODES
) -> ModelCases:
    """The real model's cases on models already imported (``recla demo nastran``'s)."""
    return ModelCases(
        name="real",
        main=main,
        original=original,
        changes=real_changes(original),
        n_modes=n_modes,
        methods=STUDY_METHODS,
    )
