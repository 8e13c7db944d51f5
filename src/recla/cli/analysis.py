"""Subcommands that analyse: ``recla cla`` (the vendor's) and ``recla reanalyze`` (the SC's)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from recla.cli.common import add_output, add_truncation, command, not_an_input


def _cla(args: argparse.Namespace) -> None:
    from recla.cla.package import run_cla
    from recla.io.models import read_component, read_main
    from recla.io.results import write_package
    from recla.results.labels import dof_labels

    not_an_input(args.output, args.main, args.component)
    main, component = read_main(args.main), read_component(args.component)
    package = run_cla(main, component, n_modes=args.modes, fmax=args.fmax,
                      static=args.static, residual=args.residual_flexibility,
                      initial=args.initial)
    write_package(args.output, package, {"main": args.main, "component": args.component},
                  component_file=args.component, storage=args.store,
                  output_labels=dof_labels(main.dof_ids, main.outputs)
                  if main.dof_ids is not None else ())
    f = package.frequency_hz
    static = sum(load.initial == "static" for load in package.loads.values())
    print(f"{args.output}: {f.size} system modes ({package.n_rigid} rigid) up to "
          f"{f.max():.4g} Hz, {package.n_static} static, {len(package.loads)} load case(s)"
          + (f" ({static} from static equilibrium)" if static else "")
          + (", residual flexibility" if package.residual is not None else ""))


def _reanalyze(args: argparse.Namespace) -> None:
    from recla.cla.frequencies import refined_frequencies
    from recla.cla.rigid_shapes import rigid_shapes
    from recla.dynamics.rigid import precision_text
    from recla.io.models import read_component
    from recla.io.results import read_package, read_response_labels, write_result
    from recla.reanalysis.methods import RESIDUAL_ENRICHED
    from recla.reanalysis.predict import predict
    from recla.results.labels import dof_labels

    not_an_input(args.output, args.package, args.changed)
    package, changed = read_package(args.package), read_component(args.changed)
    prediction = predict(package, changed, method=args.method, damping=args.damping,
                         pair=args.pair, pair_basis=args.pair_basis, trust=not args.no_trust)
    pairing = prediction.pairing
    result = prediction.result
    labels = read_response_labels(args.package).of("outputs/d", package.outputs.size)
    if labels == dof_labels(None, package.outputs):  # only what the package knows
        labels = ()
    shapes = rigid_shapes(package)  # what the methods held rigid, for the record
    held = shapes.deviation if shapes.held else 0.0
    write_result(args.output, result, {"package": args.package, "changed": args.changed},
                 trust=prediction.trust, pairing=pairing, component=changed,
                 outputs=package.outputs, storage=args.store, output_labels=labels,
                 rigid_shapes_held=held)
    if pairing is not None:
        moved = [k for k in range(pairing.n_modes)
                 if pairing.order[k] != k or pairing.sign[k] < 0]
        print(f"pairing by MAC on {args.pair_basis!r}: "
              + ("every mode stays in its slot" if not moved else
                 ", ".join(f"slot {k + 1} <- {'-' if pairing.sign[k] < 0 else ''}mode "
                           f"{pairing.order[k] + 1}" for k in moved)))
    method = args.method + (f" ({result.chosen_method})" if result.chosen_method else "")
    forcing = ""  # none kept: the warning says so
    if result.basis in RESIDUAL_ENRICHED and result.residual_forced:
        forcing = ", residual vectors forced by the loads"
    elif result.basis in RESIDUAL_ENRICHED and not package.has_residual_forces:
        forcing = (", residual vectors unforced (the package has no /loads/<case>/"
                   "residual_force: `recla cla --residual-flexibility` writes them)")
    print(f"{args.output}: {method}, damping {args.damping}, "
          f"{result.frequency_hz.size} reduced modes{forcing}")
    if held:
        print(f"package: {precision_text(package.unit_roundoff)}; its rigid-body "
              f"modes were {held:.2g} from rigid at the component and are held rigid")
    frequencies = refined_frequencies(package)  # what the methods used, for the record
    if frequencies.n_refined:
        print(f"package: its frequencies are {precision_text(frequencies.unit_roundoff)}; "
              f"{frequencies.n_refined} of {frequencies.n_elastic} "
              "elastic ones were taken from the mode shapes, which know them better")
    if prediction.trust is not None:
        print(f"trust: {prediction.trust.explain()}")


def add_storage(parser: argparse.ArgumentParser) -> None:
    """``--store full|lean``: which response groups the file keeps."""
    parser.add_argument("--store", default="full", choices=["full", "lean"],
                        help="full (default): every response group; lean: leave out the "
                             "velocities (outputs/v) and the CB-coordinate histories "
                             "(component/d, v, a), keeping outputs/d, outputs/a and every "
                             "recovered output")


def register(sub: Any) -> None:
    """Add ``cla`` and ``reanalyze`` to the subcommands."""
    from recla.dynamics.response import INITIAL
    from recla.reanalysis.methods import DESCRIPTIONS, METHODS, NEEDS_RESIDUAL
    from recla.reanalysis.solve import DAMPING_RULES

    p = command(
        sub, "cla",
        help="coupled loads analysis (the vendor's side); with no truncation, the full CLA",
        description="Couple the component to the main structure, solve the system modes, "
        "keep the lowest ones (--modes or --fmax) and integrate every load case exactly. The "
        "package holds the modes at the component's coordinates and the main structure's "
        "outputs, the modal forces, the component and the CLA's own responses. With neither "
        "--modes nor --fmax every mode (and the static modes of massless DOFs) is kept: the "
        "full CLA, the reference for judging a reanalysis. A truncation keeps every "
        "rigid-body mode, and MAIN.h5 needs at least one load case: a package without loads "
        "could not be reanalyzed. Each case starts from rest or, with --initial static or "
        "its /loads/<case>/@initial, in static equilibrium with its first force sample; the "
        "package records which, and reanalyze follows it.",
        examples="  recla cla lv.h5 sc.h5 -o cla.h5 --modes 13 --residual-flexibility\n"
                 "  recla cla lv.h5 sc_changed.h5 -o rerun.h5\n"
                 "  recla cla lv.h5 sc.h5 -o cutoff.h5 --initial static",
        run=_cla,
        files={"main": "main", "component": "component"},
    )
    p.add_argument("main", type=Path, metavar="MAIN.h5",
                   help="the main structure (the launch vehicle) with its load cases")
    p.add_argument("component", type=Path, metavar="COMPONENT.h5",
                   help="the component (Craig-Bampton) file to couple to it")
    add_output(p, "CLA.h5", "the CLA package to write")
    add_truncation(p, "system")
    p.add_argument("--static", action="store_true",
                   help="with --modes or --fmax, also keep the static modes of massless DOFs")
    add_storage(p)
    p.add_argument("--initial", choices=list(INITIAL),
                   help="how every load case starts, overriding the cases' own "
                        "/loads/<case>/@initial: rest, or static (the elastic modes in static "
                        "equilibrium with the first force sample, as for an engine cutoff); "
                        "by default each case as it says (rest if it says nothing)")
    p.add_argument("--residual-flexibility", action="store_true",
                   help="store the truncation's residual flexibility at the component, which "
                        f"the methods {', '.join(NEEDS_RESIDUAL)} need")

    methods = "\n".join(f"  {name:<17} {DESCRIPTIONS[name]}"
                        + (" (needs cla --residual-flexibility)" if name in NEEDS_RESIDUAL
                           else "") for name in METHODS)
    p = command(
        sub, "reanalyze",
        help="response of a changed component from a CLA package (the spacecraft's side)",
        description="Predict the coupled response of the system with the CHANGED component, "
        "from the package and the component files alone, and judge the answer (the trust "
        "verdict). Mode k of the changed component replaces slot k unless --pair mac (modes "
        "and slots are numbered from 1). The package must hold at least one load case.\n\n"
        f"methods:\n{methods}",
        examples="  recla reanalyze cla.h5 sc_changed.h5 -o conv.h5 --method conversion\n"
                 "  recla reanalyze cla.h5 sc_changed.h5 -o enr.h5 --method enriched --pair mac",
        run=_reanalyze,
        files={"package": "package", "changed": "changed"},
    )
    p.add_argument("package", type=Path, metavar="CLA.h5",
                   help="the CLA package that recla cla wrote")
    p.add_argument("changed", type=Path, metavar="CHANGED.h5",
                   help="the changed component (Craig-Bampton) file, with as many modes and "
                        "boundary DOFs as the package's component")
    add_output(p, "OUT.h5", "the reanalysis result to write")
    p.add_argument("--method", required=True, choices=list(METHODS), metavar="METHOD",
                   help="the reanalysis method: one of the methods listed above")
    p.add_argument("--damping", default="modal", choices=list(DAMPING_RULES),
                   help="modal (default): each reduced mode gets the damping ratio of the "
                        "original system mode nearest in frequency, as a re-run CLA does; "
                        "projected: the paper's c_j + phi^T dC phi from the components' zeta")
    p.add_argument("--pair", default="slot", choices=["slot", "mac"],
                   help="slot: changed mode k replaces slot k (default); mac: pair by MAC, "
                        "with sign alignment")
    p.add_argument("--pair-basis", default="dtm", metavar="NAME",
                   help="recovery matrix whose shapes the MAC compares, or 'mass' (default "
                        "dtm)")
    add_storage(p)
    p.add_argument("--no-trust", action="store_true",
                   help="skip the trust indicator (two more reduced solves)")
