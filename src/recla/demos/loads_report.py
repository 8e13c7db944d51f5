"""The demonstrations' loads reports: the files ``recla report`` reads, and the report itself.

A demonstration writes, beside its model files, what a loads analyst would have after the
design change (with the interface forces ``ifl`` and ``ifl_net`` of the components' files):

* ``cla.h5``: the vendor's original CLA package at the study's largest truncation, the
  previous cycle's loads;
* ``conversion.h5``: the conversion method's prediction from it, with its trust verdict;
* ``rerun.h5``: the full re-run CLA of the changed system, the reference;

and then ``report/`` with :func:`recla.report.build.write_report`, the function behind
``recla report conversion.h5 --reference rerun.h5 --reference cla.h5 -o report``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from recla.cla.package import ClaPackage
from recla.cms.component import CraigBampton, FEComponent
from recla.cms.interface import with_fe_interface
from recla.cms.recovery import CaseResponse
from recla.io.results import write_package, write_result
from recla.progress import Progress
from recla.reanalysis.methods import Method
from recla.reanalysis.predict import predict
from recla.report.build import ReportOptions, write_report
from recla.studies.study import Scenario, Study

METHOD: Method = "conversion"
"""The method whose prediction the demonstrations' reports show."""


def with_component(package: ClaPackage, component: CraigBampton) -> ClaPackage:
    """``package`` whose component is ``component`` (the same model with more recovery
    items), its responses' recovered items recomputed from their CB coordinates."""
    responses: dict[str, CaseResponse] = {
        case: response.recovered_by(component)
        for case, response in package.responses.items()
    }
    return package.with_(component=component, responses=responses)


def write_loads_report(
    out: Path,
    scenario: Scenario,
    study: Study,
    fe: Mapping[str, FEComponent],
    files: Mapping[str, str],
    progress: Progress | None = None,
) -> list[Path]:
    """Write ``cla.h5``, ``conversion.h5``, ``rerun.h5`` and ``report/`` into ``out``.

    Parameters
    ----------
    out : Path
        The demonstration's folder (its model files already written).
    scenario, study : Scenario, Study
        The study's models and results (with its re-run CLA).
    fe : mapping
        ``{"original": FEComponent, "changed": FEComponent}``: the components' FE models,
        for the interface forces' labels and geometry.
    files : mapping
        The model files in ``out`` by role: ``main``, ``component``, ``changed``.
    progress : callable, optional
    """
    say = progress or (lambda message: None)
    n_elastic = scenario.elastic_cases[-1]
    say(f"loads report: {METHOD} from {scenario.n_rigid} + {n_elastic} modes against the "
        "full re-run and the original CLA")
    original = with_fe_interface(scenario.original, fe["original"])
    changed = with_fe_interface(scenario.changed, fe["changed"])
    package = with_component(study.truncations[n_elastic].package, original)
    if study.rerun is None:
        raise ValueError("the study keeps no re-run CLA")
    rerun = with_component(study.rerun, changed)
    main, component, changed_file = (out / files[k] for k in ("main", "component", "changed"))
    write_package(out / "cla.h5", package, {"main": main, "component": component})
    write_package(out / "rerun.h5", rerun, {"main": main, "component": changed_file})
    prediction = predict(package, changed, method=METHOD)
    write_result(out / "conversion.h5", prediction.result,
                 {"package": out / "cla.h5", "changed": changed_file},
                 trust=prediction.trust, component=changed, outputs=package.outputs)
    title = (f"Loads report: {METHOD} prediction ({scenario.n_rigid} + {n_elastic} modes) "
             "against the full re-run CLA and the original CLA")
    report = write_report(out / "conversion.h5", out / "report",
                          [out / "rerun.h5", out / "cla.h5"],
                          ReportOptions(title=title), progress=progress,
                          names=["conversion.h5", "rerun.h5", "cla.h5"])
    return [out / "cla.h5", out / "conversion.h5", out / "rerun.h5", report.folder]
