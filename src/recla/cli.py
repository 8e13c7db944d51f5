"""The ``recla`` command: a thin layer over the library and the file contract.

Each subcommand reads its inputs, calls one library function and writes one output atomically.
A user error (:class:`recla.InputError`, or bad arguments) prints one line on stderr and exits
with status 2, leaving no output file.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from recla.checks import InputError

EXIT_USER_ERROR = 2

OPTIONS = ("modes", "fmax", "static", "method", "damping", "window")
"""Names that library errors use for what a command-line option set."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USER_ERROR, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _not_an_input(output: Path, *inputs: Path) -> None:
    """Refuse an output that is one of the inputs (also through a link or another spelling)."""
    for path in inputs:
        if output.exists() and path.exists() and os.path.samefile(output, path):
            raise InputError(str(output), f"is also an input ({path}); refusing to overwrite it")


def _locate(error: InputError, context: str, prefix: str = "") -> InputError:
    """Place a library error: an option's name as ``--option``, anything else in ``context``.

    ``prefix`` is the model name the library used for the file's contents (``"FE"`` for the
    FE component), dropped so that the rest reads as the dataset path in the file.
    """
    if error.where in OPTIONS:
        return InputError(f"--{error.where}", f"{error.problem} ({context})")
    where = error.where
    if prefix and (where == prefix or where.startswith(f"{prefix}/")):
        where = where[len(prefix) :] or "/"
    return InputError(where, error.problem).within(context)


def _add_truncation(parser: argparse.ArgumentParser, what: str) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--modes", type=int, metavar="N", help=f"keep the lowest N {what} modes")
    group.add_argument("--fmax", type=float, metavar="HZ", help=f"keep every {what} mode up to HZ")


def _reduce(args: argparse.Namespace) -> None:
    from recla.craig_bampton import craig_bampton
    from recla.io.files import read_fe_component, write_component

    _not_an_input(args.output, args.fe)
    fe = read_fe_component(args.fe)
    try:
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
    except InputError as error:
        raise _locate(error, str(args.fe), "FE") from None
    write_component(args.output, cb, {"fe": args.fe})
    print(f"{args.output}: {cb.n_modes} fixed-interface modes up to "
          f"{cb.frequency_hz.max(initial=0.0):.4g} Hz, {cb.n_b} boundary DOFs")


def _cla(args: argparse.Namespace) -> None:
    from recla.cla import run_cla
    from recla.io.files import read_component, read_main, write_package

    _not_an_input(args.output, args.main, args.component)
    main, component = read_main(args.main), read_component(args.component)
    if main.boundary.size != component.n_b:
        raise InputError(
            f"{args.main}:/boundary",
            f"has {main.boundary.size} DOFs but {args.component} has {component.n_b} "
            "boundary DOFs",
        )
    try:
        package = run_cla(main, component, n_modes=args.modes, fmax=args.fmax,
                          static=args.static, residual=args.residual_flexibility)
    except InputError as error:
        raise _locate(error, f"{args.main} + {args.component}") from None
    write_package(args.output, package, {"main": args.main, "component": args.component},
                  component_file=args.component)
    f = package.frequency_hz
    print(f"{args.output}: {f.size} system modes ({int((f == 0).sum())} rigid) up to "
          f"{f.max():.4g} Hz, {package.n_static} static, {len(package.loads)} load case(s)"
          + (", residual flexibility" if package.residual is not None else ""))


def _pair(args: argparse.Namespace, package: Any, changed: Any) -> Any:
    """``--pair mac``: the pairing, printed, with weak pairs warned about (else None).

    With ``--pair slot`` (the default) nothing is reordered, but if both components carry the
    pairing basis and MAC would move a mode whose own slot it no longer resembles, a warning
    suggests ``--pair mac``.
    """
    import numpy as np

    from recla.pairing import pair_modes

    if args.pair == "slot":
        if args.pair_basis in package.component.recovery and args.pair_basis in changed.recovery:
            pairing = pair_modes(package.component, changed, basis=args.pair_basis)
            diagonal = np.diag(pairing.full_mac)
            moved = [k for k in range(pairing.n_modes)
                     if pairing.order[k] != k and diagonal[k] < pairing.threshold]
            if moved:
                warnings.warn(
                    f"slot by slot, {len(moved)} changed mode(s) do not resemble the original "
                    f"in their slot (slot {moved[0] + 1}: MAC {diagonal[moved[0]]:.2f}) and MAC "
                    "pairs them elsewhere; consider --pair mac", stacklevel=1)
        return None
    try:
        pairing = pair_modes(package.component, changed, basis=args.pair_basis)
    except InputError as error:
        raise _locate(error, f"{args.package} + {args.changed}") from None
    moved = [k for k in range(pairing.n_modes) if pairing.order[k] != k or pairing.sign[k] < 0]
    print(f"pairing by MAC on {args.pair_basis!r}: "
          + ("every mode stays in its slot" if not moved else
             ", ".join(f"slot {k + 1} <- {'-' if pairing.sign[k] < 0 else ''}mode "
                       f"{pairing.order[k] + 1}" for k in moved)))
    for k in pairing.weak:
        warnings.warn(f"weak pair: slot {k + 1} <- mode {pairing.order[k] + 1}, MAC "
                      f"{pairing.mac[k]:.2f} < {pairing.threshold}", stacklevel=1)
    return pairing


def _reanalyze(args: argparse.Namespace) -> None:
    from recla.io.files import read_component, read_package, write_result
    from recla.pairing import paired
    from recla.reanalysis import check_changed, reanalyze
    from recla.trust import assess

    _not_an_input(args.output, args.package, args.changed)
    package, changed = read_package(args.package), read_component(args.changed)
    try:
        check_changed(package, changed, "")
    except InputError as error:
        raise InputError(error.where, f"{error.problem} (in {args.package})").within(
            str(args.changed)
        ) from None
    pairing = _pair(args, package, changed)
    if pairing is not None:
        changed = paired(changed, pairing)
    try:
        result = reanalyze(package, changed, method=args.method, damping=args.damping)
        trust = None if args.no_trust else assess(package, changed, result)
    except InputError as error:
        raise _locate(error, f"{args.package} + {args.changed}") from None
    write_result(args.output, result, {"package": args.package, "changed": args.changed},
                 trust=trust, pairing=pairing)
    print(f"{args.output}: {args.method}, damping {args.damping}, "
          f"{result.frequency_hz.size} reduced modes")
    if trust is not None:
        print(f"trust: {trust.explain()}")


def _compare(args: argparse.Namespace) -> None:
    from recla.io.files import read_responses
    from recla.metrics import compare

    window = tuple(args.window) if args.window else None
    result, reference = read_responses(args.result), read_responses(args.reference)
    try:
        rows = compare(result, reference, window)
    except InputError as error:
        raise _locate(error, f"{args.result} vs {args.reference}") from None
    if args.json:
        print(json.dumps([_finite(row.__dict__) for row in rows], indent=1))
        return
    print(f"{'case':<16} {'group':<24} {'max_dev':>11} {'peak_err':>11}  at row")
    for row in rows:
        print(f"{row.case:<16} {row.group:<24} {row.max_dev:>11.4g} {row.peak_err:>+11.4g}"
              f"  {row.at_row}")


def _finite(value: Any) -> Any:
    """JSON-safe: non-finite floats (a reference group that is all zero) become null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    return value


def _demo(args: argparse.Namespace) -> None:
    if args.name == "beam":
        from recla.demos import beam

        beam.main(args.output)
    else:
        from recla.demos import sclv

        sclv.main(args.output, size=args.size)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``recla`` command."""
    from recla.reanalysis import DAMPING_RULES, METHODS

    parser = _Parser(prog="recla", description=__doc__.splitlines()[0] if __doc__ else None)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("reduce", help="Craig-Bampton reduction of an FE component file")
    p.add_argument("fe", type=Path, metavar="FE.h5")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="COMPONENT.h5")
    _add_truncation(p, "fixed-interface")
    p.add_argument("--zeta", type=float, default=0.0, help="damping ratio of every component mode")
    p.set_defaults(run=_reduce)

    p = sub.add_parser("cla", help="coupled loads analysis; with no truncation, the full CLA")
    p.add_argument("main", type=Path, metavar="MAIN.h5")
    p.add_argument("component", type=Path, metavar="COMPONENT.h5")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="CLA.h5")
    _add_truncation(p, "system")
    p.add_argument("--static", action="store_true",
                   help="with --modes/--fmax, also keep the static modes of massless DOFs")
    p.add_argument("--residual-flexibility", action="store_true",
                   help="store the truncation's residual flexibility, for --method residual*")
    p.set_defaults(run=_cla)

    p = sub.add_parser("reanalyze", help="response of a changed component from a CLA package")
    p.add_argument("package", type=Path, metavar="CLA.h5")
    p.add_argument("changed", type=Path, metavar="CHANGED.h5")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="OUT.h5")
    p.add_argument("--method", required=True, choices=list(METHODS))
    p.add_argument("--damping", default="modal", choices=list(DAMPING_RULES))
    p.add_argument("--pair", default="slot", choices=["slot", "mac"],
                   help="slot: changed mode k replaces slot k (default); mac: pair by MAC, "
                        "with sign alignment")
    p.add_argument("--pair-basis", default="dtm", metavar="NAME",
                   help="recovery matrix whose shapes the MAC compares, or 'mass' (default dtm)")
    p.add_argument("--no-trust", action="store_true",
                   help="skip the trust indicator (two more reduced solves)")
    p.set_defaults(run=_reanalyze)

    p = sub.add_parser("compare", help="max_dev and peak_err of a result against a reference")
    p.add_argument("result", type=Path, metavar="RESULT.h5")
    p.add_argument("reference", type=Path, metavar="REFERENCE.h5")
    p.add_argument("--json", action="store_true", help="print JSON, with per-row max_dev")
    p.add_argument("--window", type=float, nargs=2, metavar=("T0", "T1"), help="time window, s")
    p.set_defaults(run=_compare)

    p = sub.add_parser("demo", help="the paper's demonstrations")
    p.add_argument("name", choices=["beam", "sclv"])
    p.add_argument("--size", default="full", choices=["full", "small"],
                   help="sclv: the paper's model size, or a coarse one for a quick look")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="DIR")
    p.set_defaults(run=_demo)
    return parser


def _show_warning(message: Warning | str, category: type[Warning], *_: Any, **__: Any) -> None:
    print(f"recla: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``recla`` command; return its exit status (also for bad arguments and --help)."""
    warnings.showwarning = _show_warning
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exit_:
        code = exit_.code
        return code if isinstance(code, int) else 0 if code is None else EXIT_USER_ERROR
    try:
        args.run(args)
    except InputError as error:
        print(f"recla {args.command}: error: {error}", file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:  # e.g. `recla compare ... | head`: the reader left, nothing to say
        sys.stderr.close()
        return 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
