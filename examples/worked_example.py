"""The README's worked example in Python: the paper's beam, stiffened, reanalysed and judged.

Run it with ``python examples/worked_example.py``. The vendor runs the original CLA keeping
5 rigid + 8 elastic modes with residual flexibility; the spacecraft team doubles beam A's
stiffness and predicts the new response from the package alone with every method; a full
re-run CLA of the changed system (which the spacecraft side normally does not have) judges
each prediction at the spacecraft tip.
"""

from __future__ import annotations

import recla
from recla.demos import beam


def main() -> None:
    main_structure = beam.main_structure()
    fe = beam.component_fe()
    reduce = dict(outputs=fe.outputs, output_labels=fe.output_labels)
    original = recla.craig_bampton(fe.M, fe.K, fe.boundary, **reduce)
    changed = recla.craig_bampton(fe.M, 2 * fe.K, fe.boundary, **reduce)

    package = recla.run_cla(main_structure, original, n_modes=13, residual=True)  # the vendor
    rerun = recla.run_cla(main_structure, changed)  # the reference: every mode, changed system
    print(f"package: {package.n_modes} system modes ({package.n_rigid} rigid) up to "
          f"{package.frequency_hz.max():.4g} Hz")

    print(f"{'method':<20} {'tip x max_dev':>14}  trust")
    for method in recla.METHODS:
        prediction = recla.predict(package, changed, method=method)  # the spacecraft side
        rows = recla.compare(prediction.result.responses, rerun.responses)
        (dtm,) = [row for row in rows if row.group == "recovery/dtm"]
        verdict = prediction.trust.verdict if prediction.trust else "-"
        print(f"{method:<20} {dtm.row_max_dev[0]:>14.3g}  {verdict}")


if __name__ == "__main__":
    main()
