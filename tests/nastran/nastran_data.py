"""Where pyyeti ships its Nastran test data, and the TOES load of its CLA tutorial."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyyeti

DATA = Path(pyyeti.__file__).parent / "tests"
D20 = DATA / "cla_test_data_2020"
EXT = DATA / "nas2cam_extseout"
TOES_DOFS = [[8, 1], [8, 2], [24, 1], [24, 3]]
TOES_SCALE = np.array([1.0, 0.1, 1.0, 0.1])
