"""recla: coupled loads reanalysis for modified structures.

A launch-vehicle (LV) vendor runs a coupled loads analysis (CLA) of a spacecraft (SC) on the
LV and hands back a few system modes. When the SC changes, recla predicts the coupled response
of the changed structure from those truncated modes and the changed component's Craig-Bampton
(CB) model, without the LV model, and says how far to trust the answer::

    import recla

    main = recla.read_main("lv.h5")
    fe = recla.read_fe_component("sc.fe.h5")
    original = recla.craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs)
    changed = recla.craig_bampton(fe.M, 2 * fe.K, fe.boundary, outputs=fe.outputs)
    package = recla.run_cla(main, original, n_modes=13, residual=True)   # the vendor
    prediction = recla.predict(package, changed, method="conversion")    # the spacecraft
    prediction.trust.verdict

Many variants at once, on dask.distributed (``recla sweep``; the ``sweep`` extra)::

    summary = recla.run_sweep("cla.h5", "variants.toml", "sweep.h5",
                              recla.SweepOptions(method="conversion"), workers=2)

The package is a stack of subpackages along the pipeline; each imports only from those
before it (docs/architecture.md)::

    errors, tolerances, checks, values -> fe -> dynamics -> cms -> cla -> results
        -> reanalysis -> studies -> io -> nastran -> report -> sweep -> demos -> cli

Sets and coordinates
--------------------
These letters are used in every docstring and local variable name of the package.

====== =====================================================================================
letter meaning
====== =====================================================================================
``i``  fixed-interface normal-mode coordinates of the component, ``q`` (n_i)
``b``  boundary DOFs shared by the component and the main structure, ``u_b`` (n_b)
``e``  main-structure DOFs other than b, ``u_e`` (n_e); external forces act here
``c``  the component's CB coordinates ``p = [q; u_b]`` (n_c = n_i + n_b), modal first
``j``  retained system modes, rigid and elastic, ``Q`` (n_j)
``s``  static (massless, infinite-frequency) system modes, kept only when every mode is
       kept (n_s); see :mod:`recla.dynamics.modal`
====== =====================================================================================

System coordinates are ``x = [q; u_b; u_e]``. The maths is unit-free: any consistent set of
units works, and files may say which they hold.
"""

from recla.cla.coupling import LoadCase, MainStructure
from recla.cla.package import ClaPackage, run_cla, truncated
from recla.cms.checks import ModelCheck, check_model
from recla.cms.component import BoundaryGeometry, CraigBampton, FEComponent, Recovery
from recla.cms.craig_bampton import craig_bampton
from recla.cms.interface import (
    boundary_force_recovery,
    net_load_recovery,
    with_interface_recovery,
    with_interface_refreshed,
)
from recla.demos.lv_model import launch_vehicle
from recla.dynamics.eigencost import EigenCost
from recla.dynamics.integrate import Response, solve_coupled, solve_modal
from recla.dynamics.modal import Modes, normal_modes
from recla.errors import InputError, NumericalError, ReclaError
from recla.io.models import (
    read_component,
    read_fe_component,
    read_main,
    write_component,
    write_fe_component,
    write_main,
)
from recla.io.results import (
    read_package,
    read_response_labels,
    read_responses,
    read_summary,
    write_package,
    write_result,
)
from recla.nastran.cb import read_craig_bampton
from recla.nastran.export import export_csv, export_op4
from recla.nastran.loads import read_loads
from recla.nastran.system import read_main_structure
from recla.reanalysis.methods import METHODS, Method
from recla.reanalysis.pairing import Pairing, pair_modes, paired
from recla.reanalysis.predict import Prediction, predict
from recla.reanalysis.solve import DampingRule, Reanalysis, reanalyze
from recla.reanalysis.trust import assess
from recla.reanalysis.verdict import Trust, Verdict
from recla.results.compare import Deviation, compare
from recla.results.labels import ResponseLabels, response_labels
from recla.results.peaks import Envelope, Peaks, case_peaks, envelope
from recla.results.percent import PercentDiff, compare_peaks, pct_diff
from recla.results.srs import default_frequencies, shock_response_spectra
from recla.sweep.run import SweepSummary, run_sweep
from recla.sweep.spec import Variants, read_variants, scaled_component
from recla.sweep.variant import SweepOptions
from recla.version import __version__

__all__ = [
    "METHODS",
    "BoundaryGeometry",
    "ClaPackage",
    "CraigBampton",
    "DampingRule",
    "Deviation",
    "EigenCost",
    "Envelope",
    "FEComponent",
    "InputError",
    "LoadCase",
    "MainStructure",
    "Method",
    "ModelCheck",
    "Modes",
    "NumericalError",
    "Pairing",
    "Peaks",
    "PercentDiff",
    "Prediction",
    "Reanalysis",
    "ReclaError",
    "Recovery",
    "Response",
    "ResponseLabels",
    "SweepOptions",
    "SweepSummary",
    "Trust",
    "Variants",
    "Verdict",
    "__version__",
    "assess",
    "boundary_force_recovery",
    "case_peaks",
    "check_model",
    "compare",
    "compare_peaks",
    "craig_bampton",
    "default_frequencies",
    "envelope",
    "export_csv",
    "export_op4",
    "launch_vehicle",
    "net_load_recovery",
    "normal_modes",
    "pair_modes",
    "paired",
    "pct_diff",
    "predict",
    "read_component",
    "read_craig_bampton",
    "read_fe_component",
    "read_loads",
    "read_main",
    "read_main_structure",
    "read_package",
    "read_response_labels",
    "read_responses",
    "read_summary",
    "read_variants",
    "reanalyze",
    "response_labels",
    "run_cla",
    "run_sweep",
    "scaled_component",
    "shock_response_spectra",
    "solve_coupled",
    "solve_modal",
    "truncated",
    "with_interface_recovery",
    "with_interface_refreshed",
    "write_component",
    "write_fe_component",
    "write_main",
    "write_package",
    "write_report",
    "write_result",
]


def __getattr__(name: str) -> object:
    """``recla.write_report`` (:func:`recla.report.build.write_report`), imported on first use
    so that ``import recla`` does not load matplotlib."""
    if name == "write_report":
        from recla.report.build import write_report

        return write_report
    raise AttributeError(f"module 'recla' has no attribute {name!r}")
