"""Subcommands on Nastran data: ``recla import cb``, ``recla import main``, ``recla export``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from recla.cli.common import Parser, add_output, command, inside, not_an_input
from recla.errors import InputError


def _import_cb(args: argparse.Namespace) -> None:
    from recla.io.models import write_component
    from recla.nastran.cb import read_craig_bampton

    inputs = [p for p in (args.op4, args.asm, args.pch) if p is not None]
    not_an_input(args.output, *inputs)
    cb = read_craig_bampton(args.op4, asm=args.asm, pch=args.pch, units=args.units)
    roles = {"op4": args.op4, "asm": args.asm, "pch": args.pch}
    write_component(args.output, cb, {k: v for k, v in roles.items() if v is not None})
    recovery = ", ".join(f"{name} ({rec.n_rows} rows, on {rec.on})"
                         for name, rec in cb.recovery.items()) or "none"
    print(f"{args.output}: {cb.n_modes} fixed-interface modes up to "
          f"{cb.frequency_hz.max(initial=0.0):.4g} Hz, {cb.n_b} boundary DOFs"
          + (f" on grids {sorted({int(g) for g in cb.geometry.ids[:, 0]})}"
             if cb.geometry is not None else " (no geometry)")
          + f"; recovery: {recovery}")


def _import_main(args: argparse.Namespace) -> None:
    from recla.io.models import write_main
    from recla.nastran.loads import read_loads
    from recla.nastran.system import nas2cam_basename, read_main_structure

    base = nas2cam_basename(args.nas2cam)
    op2 = base.with_name(base.name + ".op2")
    op4 = base.with_name(base.name + ".op4")
    not_an_input(args.output, op2, op4, *([args.loads] if args.loads else []))
    main = read_main_structure(base, args.se, zeta=args.zeta, units=args.units)
    if args.loads is not None:
        loads, outputs = read_loads(args.loads, main)
        main = main.with_(loads=loads, outputs=outputs)
    inputs = {"op2": op2, "op4": op4, **({"loads": args.loads} if args.loads else {})}
    write_main(args.output, main, inputs)
    print(f"{args.output}: {main.n_dofs} main DOFs (residual a-set less superelement "
          f"{args.se}), {main.boundary.size} boundary DOFs, {len(main.loads)} load case(s), "
          f"{main.outputs.size} outputs")


def _export(args: argparse.Namespace) -> None:
    from recla.io.atomic import together
    from recla.io.results import read_response_labels, read_responses
    from recla.nastran.export import export_csv, export_op4

    if args.op4 is None and args.csv is None:
        raise_missing()
    if args.op4 is not None:
        not_an_input(args.op4, args.result)
    if args.csv is not None:
        not_an_input(args.csv, args.result, folder=True)
        if args.op4 is not None and args.op4.absolute() == args.csv.absolute():
            raise InputError("is given to both --op4 and --csv", file=str(args.csv))
        if args.op4 is not None and inside(args.op4, args.csv):
            raise InputError(f"is inside the --csv folder {args.csv}, which is written "
                             "whole; put it beside the folder", file=str(args.op4))
    responses = read_responses(args.result)
    labels = read_response_labels(args.result).labels
    with together() as group:  # both outputs, or neither
        table = export_op4(responses, args.op4, group) if args.op4 is not None else {}
        written = (export_csv(responses, args.csv, labels, group)
                   if args.csv is not None else [])
    if args.op4 is not None:
        print(f"{args.op4}: {len(table)} matrices")
        for name, (case, group_name) in table.items():
            print(f"  {name:<8} {case} {group_name}")
    if args.csv is not None:
        print(f"{args.csv}: {len(written)} CSV files")


def raise_missing() -> None:
    """Refuse an export with nowhere to write."""
    raise InputError("give --op4 OUT.op4 and/or --csv DIR", parameter="export")


def register(sub: Any) -> None:
    """Add ``import`` (``cb``, ``main``) and ``export`` to the subcommands."""
    group = sub.add_parser(
        "import", help="Nastran data into recla's files, through pyyeti",
        description="Read Nastran's files (pyyeti's readers) into recla's component and "
        "main-structure files.", epilog="examples:\n  recla import cb sc.op4 --asm sc.asm "
        "--pch sc.pch -o sc.h5\n  recla import main nas2cam --se 101 -o lv.h5",
    )
    kinds = group.add_subparsers(dest="kind", required=True, parser_class=Parser,
                                 metavar="KIND")
    p = command(
        kinds, "cb",
        help="a Craig-Bampton set from EXTSEOUT's .op4 (with .asm and .pch)",
        description="Write the component file of an external superelement's CB set: mxx/kxx "
        "(or maa/kaa) from the OUTPUT4 file, permuted from Nastran's [b; q] to recla's "
        "[q; b]; mug1 as the recovery matrices dtm (on d) and atm (on a), mef1 as ltm (on d), "
        "their rows labelled from the .pch's DTI cards (\"grid 11 T1\", \"CBAR 3 item 2\"); "
        "the b-set's grids, components, basic locations and output frames from the .asm "
        "(/boundary_ids, /boundary_xyz, /boundary_frames). Without --asm the b-set is guessed "
        "from the CB structure, with a warning.",
        examples="  recla import cb outboard.op4 --asm outboard.asm --pch outboard.pch "
                 "--units kg-mm-s -o outboard.h5",
        run=_import_cb,
    )
    p.add_argument("op4", type=Path, metavar="OP4",
                   help="the OUTPUT4 file of the CB set (EXTSEOUT)")
    p.add_argument("--asm", type=Path, metavar="ASM",
                   help="the .asm with the b-set's grids (its .pch beside it holds EXTRN)")
    p.add_argument("--pch", type=Path, metavar="PCH",
                   help="the .pch whose DTI cards TUG1 and TEF1 label the recovery rows")
    p.add_argument("--units", metavar="TEXT",
                   help="the model's consistent units, stored as the file's units "
                        "(e.g. kg-mm-s)")
    add_output(p, "COMPONENT.h5", "the component file to write")

    p = command(
        kinds, "main",
        help="the main structure from a NAS2CAM system run",
        description="Write the main-structure file: the residual's a-set M and K with "
        "superelement N's own contribution subtracted and its q-set removed. Main DOFs keep "
        "the residual's order; /boundary[k] is the main DOF of SE N's b-set coordinate k, in "
        "Nastran's b-set order, so that `recla import cb` of the same superelement couples "
        "without reordering; /dof_ids holds [grid, component] (0 for scalar points). "
        "--loads adds load cases from a TOML spec (docs/nastran.md).",
        examples="  recla import main nas2cam --se 101 --units kg-mm-s --zeta 0.02 "
                 "--loads toes.toml -o inboard.h5\n"
                 "  recla import main nas2cam.op2 --se 101 -o inboard.h5",
        run=_import_main,
        warning_files={"main": "output"},  # a warning on the main's /M names its file
    )
    p.add_argument("nas2cam", type=Path, metavar="NAS2CAM",
                   help="the basename of the NAS2CAM .op2/.op4 pair, or the path of either "
                        "file")
    p.add_argument("--se", type=int, required=True, metavar="N",
                   help="the component's superelement id")
    p.add_argument("--loads", type=Path, metavar="SPEC",
                   help="a TOML spec of load cases: histories (.mat or CSV) at grid "
                        "components, with scales (docs/nastran.md)")
    p.add_argument("--zeta", type=float, default=0.0, metavar="RATIO",
                   help="damping ratio of every system mode (default 0)")
    p.add_argument("--units", metavar="TEXT",
                   help="the model's consistent units, stored as the file's units")
    add_output(p, "MAIN.h5", "the main-structure file to write")

    p = command(
        sub, "export",
        help="responses of a package or result as OUTPUT4 matrices or CSV tables",
        description="Hand results back to Nastran and pyyeti users. --op4 writes every "
        "response group of every case as an OUTPUT4 matrix (rows as in the file, one column "
        "per sample) named <GROUP><k> for case k (DTM1, ATM1, OA1, ...), with the times as "
        "T<k>; the table of names is printed. --csv writes DIR/<case>/<part>_<name>.csv for "
        "each group <part>/<name> (outputs_a.csv, recovery_atm.csv, ...) with a time column "
        "and one column per row, headed by its label. With both, both are written or "
        "neither.",
        examples="  recla export cla.h5 --op4 cla.op4\n  recla export conv.h5 --csv conv-csv",
        run=_export,
        files={"result": "result"},
    )
    p.add_argument("result", type=Path, metavar="RESULT.h5",
                   help="a CLA package or a reanalysis result")
    p.add_argument("--op4", type=Path, metavar="OUT.op4",
                   help="the OUTPUT4 file to write (binary, double precision)")
    p.add_argument("--csv", type=Path, metavar="DIR",
                   help="the folder of CSV files to write")
