"""``import recla`` gives the whole workflow, and ``recla --version`` prints the version."""

from __future__ import annotations

import subprocess
import sys
from importlib.metadata import version

import recla

WORKFLOW = (
    "craig_bampton", "run_cla", "reanalyze", "assess", "compare", "pair_modes", "predict",
    "solve_modal", "solve_coupled", "normal_modes",
    "read_fe_component", "read_component", "read_main", "read_package",
    "write_component", "write_main", "InputError", "NumericalError", "__version__",
)


def test_the_workflow_is_one_import_away():
    missing = [name for name in WORKFLOW if not hasattr(recla, name)]
    assert not missing
    assert set(recla.__all__) >= set(WORKFLOW)
    assert all(hasattr(recla, name) for name in recla.__all__)


def test_the_version_is_the_package_metadata():
    assert recla.__version__ == version("recla")
    done = subprocess.run([sys.executable, "-m", "recla", "--version"], capture_output=True,
                          text=True, check=True)
    assert done.stdout.strip() == f"recla {recla.__version__}"


def test_heavy_optional_dependencies_are_not_imported_by_recla():
    code = ("import sys, recla, recla.cli.main; recla.cli.main.build_parser(); "
            "print(sorted(m for m in ('pyyeti', 'numba', 'dask', 'distributed', 'playwright', "
            "'matplotlib.pyplot') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    assert done.stdout.strip() == "[]"
