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
from recla.cms.component import CraigBampton, FEComponent, Recovery
from recla.cms.craig_bampton import craig_bampton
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
from recla.io.results import read_package, read_responses, write_package, write_result
from recla.reanalysis.methods import METHODS, Method
from recla.reanalysis.pairing import Pairing, pair_modes, paired
from recla.reanalysis.predict import Prediction, predict
from recla.reanalysis.solve import DampingRule, Reanalysis, reanalyze
from recla.reanalysis.trust import Trust, Verdict, assess
from recla.results.compare import Deviation, compare
from recla.sweep.run import SweepSummary, run_sweep
from recla.sweep.spec import Variants, read_variants, scaled_component
from recla.sweep.variant import SweepOptions
from recla.version import __version__

__all__ = [
    "METHODS",
    "ClaPackage",
    "CraigBampton",
    "DampingRule",
    "Deviation",
    "EigenCost",
    "FEComponent",
    "InputError",
    "LoadCase",
    "MainStructure",
    "Method",
    "Modes",
    "NumericalError",
    "Pairing",
    "Prediction",
    "Reanalysis",
    "ReclaError",
    "Recovery",
    "Response",
    "SweepOptions",
    "SweepSummary",
    "Trust",
    "Variants",
    "Verdict",
    "__version__",
    "assess",
    "compare",
    "craig_bampton",
    "launch_vehicle",
    "normal_modes",
    "pair_modes",
    "paired",
    "predict",
    "read_component",
    "read_fe_component",
    "read_main",
    "read_package",
    "read_responses",
    "read_variants",
    "reanalyze",
    "run_cla",
    "run_sweep",
    "scaled_component",
    "solve_coupled",
    "solve_modal",
    "truncated",
    "write_component",
    "write_fe_component",
    "write_main",
    "write_package",
    "write_result",
]
