"""Subcommands on the spacecraft's models: ``recla reduce``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from recla.cli.common import add_output, add_truncation, command, not_an_input


def _reduce(args: argparse.Namespace) -> None:
    from recla.cms.craig_bampton import craig_bampton
    from recla.cms.interface import IFL_NET, with_fe_interface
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
    cb = with_fe_interface(cb, fe)
    write_component(args.output, cb, {"fe": args.fe})
    print(f"{args.output}: {cb.n_modes} fixed-interface modes up to "
          f"{cb.frequency_hz.max(initial=0.0):.4g} Hz, {cb.n_b} boundary DOFs; recovery "
          + ", ".join(cb.recovery))
    if IFL_NET not in cb.recovery:
        print(f"note: {args.fe} has no /xyz: no net interface loads (ifl_net) written")


def register(sub: Any) -> None:
    """Add ``reduce`` to the subcommands."""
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
