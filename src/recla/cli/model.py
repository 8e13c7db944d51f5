"""Subcommands on the spacecraft's models: ``recla reduce``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from recla.cli.common import add_output, add_truncation, command, not_an_input


def _reduce(args: argparse.Namespace) -> None:
    from recla.checks import warnings_located
    from recla.cms.craig_bampton import craig_bampton
    from recla.cms.interface import IFL_NET, GeometryWarning, with_fe_interface
    from recla.io.models import read_fe_component, write_component

    not_an_input(args.output, args.fe)
    fe = read_fe_component(args.fe)
    cb = craig_bampton(
        fe.M,
        fe.K,
        fe.boundary,
        n_modes=args.modes,
        fmax=args.fmax,
        zeta=args.zeta,
        outputs=fe.outputs,
        output_labels=fe.output_labels,
    )
    with warnings_located(f"{args.fe}:/xyz", GeometryWarning):
        cb = with_fe_interface(cb, fe)
    write_component(args.output, cb, {"fe": args.fe})
    print(f"{args.output}: {cb.n_modes} fixed-interface modes up to "
          f"{cb.frequency_hz.max(initial=0.0):.4g} Hz, {cb.n_b} boundary DOFs; recovery "
          + ", ".join(cb.recovery))
    if IFL_NET not in cb.recovery:
        print(f"note: {args.fe} has no /xyz: no net interface loads (ifl_net) written")


def _check(args: argparse.Namespace) -> None:
    from recla.cms.checks import check_model
    from recla.io.hdf5 import open_input
    from recla.io.models import file_kind, read_component
    from recla.io.results import read_package
    from recla.reanalysis.package_check import check_package
    from recla.report.model_check import model_check_text, package_check_text

    with open_input(args.component) as f:
        kind = file_kind(f)
    if kind == "package":
        print(package_check_text(check_package(read_package(args.component)),
                                 str(args.component)))
        return
    cb = read_component(args.component)
    check = check_model(cb, reference=args.reference, n_free=args.free_modes)
    print(model_check_text(check, str(args.component)))


def register(sub: Any) -> None:
    """Add ``reduce`` and ``check`` to the subcommands."""
    p = command(
        sub, "check",
        help="the model-check report of a component file, as read before a CLA, or of a "
        "CLA package, as read before a reanalysis",
        description="Print the checks an analyst reads before a CLA (as pyyeti's "
        "cb.cbcheck): the data's precision; the 6x6 rigid-body mass about a reference point "
        "with the mass, CG and inertia (from /boundary_xyz and /boundary_frames, basic "
        "frame); the fixed-interface frequencies with modal effective mass per direction, in "
        "per cent; the free-free frequencies; the K_bb grounding and rigid-body check. Any "
        "subset of a grid's six components may be on the boundary. Given a CLA package "
        "instead, what it supports: the precision of its arrays, its rigid-body modes at the "
        "component, its residual flexibility's rounding level, and per load case the share "
        "of the loads' rate spectrum above the highest retained mode.",
        examples="  recla check outboard.h5 --reference 600 150 150\n  recla check cla.h5",
        run=_check,
        files={"component": "component"},
    )
    p.add_argument("component", type=Path, metavar="COMPONENT.h5",
                   help="the component (Craig-Bampton) file, or the CLA package, to check")
    p.add_argument("--reference", type=float, nargs=3, metavar=("X", "Y", "Z"),
                   default=(0.0, 0.0, 0.0),
                   help="the reference point of the rigid-body mass, basic frame (default "
                        "the origin)")
    p.add_argument("--free-modes", type=int, default=25, metavar="N",
                   help="how many free-free modes to list (default 25)")

    p = command(
        sub, "reduce",
        help="Craig-Bampton reduction of an FE component file",
        description="Reduce the spacecraft's physical model (an FE component file: M, K and "
        "the boundary DOFs) to a Craig-Bampton component file: fixed-interface modes first, "
        "ascending and mass-normalised, then the boundary coordinates, with displacement "
        "(dtm) and acceleration (atm) recovery matrices for the file's /outputs, the "
        "boundary forces (ifl = [M_bq M_bb] a + [0 K_bb] d) and, where the file has /xyz, "
        "the net interface loads about the boundary's centroid (ifl_net: Fx Fy Fz Mx My Mz). "
        "Massless DOFs are condensed exactly. With neither --modes nor --fmax every mode is "
        "kept.",
        examples="  recla reduce sc.fe.h5 -o sc.h5\n  recla reduce sc.fe.h5 -o sc.h5 --fmax 150",
        run=_reduce,
        files={"fe": "fe"},
    )
    p.add_argument("fe", type=Path, metavar="FE.h5",
                   help="the FE component file (FORMATS.md: /M, /K, /boundary, /outputs)")
    add_output(p, "COMPONENT.h5", "the Craig-Bampton component file to write")
    add_truncation(p, "fixed-interface")
    p.add_argument("--zeta", type=float, default=0.0, metavar="RATIO",
                   help="critical damping ratio of every component mode (default 0: the "
                        "component adds no damping of its own)")
