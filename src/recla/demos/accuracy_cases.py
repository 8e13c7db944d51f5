"""The accuracy case set of the two demonstrations (docs/accuracy.md).

Each demonstration model gets the same kinds of change, made on its CB component
(:mod:`recla.studies.changes`), at its paper's truncations and one more:

===================  ==================================  ===============================
change               beam                                SC-LV
===================  ==================================  ===============================
``paper``            beam A's stiffness doubled          the paper's part-by-part change
``stiffness``        (the paper's change is one)         every stiffness x 1.3
``mass``             every mass x 1.2                    every mass x 1.2
``interface mass``   10 % of beam A's mass at point 5    10 % of the spacecraft's mass
``local mode``       mode 1 (x bending) k x 1.3          the dominant mode's k x 1.3
===================  ==================================  ===============================

Truncations: 5 + 2, 5 + 4 and 5 + 8 modes on the beam, 5 + 8, 5 + 20 and 5 + 40 on the SC-LV.
The real model's cases (pyyeti's outboard on its inboard) are defined beside its temporary
loader in the tests (``tests/real_model.py``) until the Nastran import lands.
"""

from __future__ import annotations

import numpy as np

from recla.demos import beam, sclv
from recla.demos import sclv_model as model
from recla.studies import changes
from recla.studies.accuracy import ModelCases
from recla.studies.study import STUDY_METHODS

BEAM_MODES = (7, 9, 13)
SCLV_MODES = (13, 25, 45)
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
