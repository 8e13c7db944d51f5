"""The registry of fuzz cases: each command with valid inputs, its options, and its checks.

To cover a new command, add a :class:`Case` to :data:`CASES`: the command line with
``{role}`` placeholders for its input files and ``{out}`` for its output, the workspace file
of each role (add new valid files to :func:`workspace.build`), the options to fuzz with a
strategy of values that run in seconds, and ``verify``, which checks an answer given with
fuzzed options by invariants (an answer to a corrupted input is checked against the
uncorrupted run by the oracle itself). Inputs that are not HDF5 files are corrupted by the
file-level corruptions only (``hdf5=False``).
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
from hypothesis import strategies as st
from workspace import Outcome

from recla.reanalysis.methods import METHODS

Options = Mapping[str, str | None]
"""Fuzzed option values by option (None: a flag given without a value)."""

Verify = Callable[[Outcome, Options, Mapping[str, Path], Mapping[str, Path], Path | None], None]
"""Checks an answer by invariants of its own: the outcome, the fuzzed options, the inputs it
read by role, the workspace's valid files by name, and the output."""

KINDS: Mapping[str, str] = {
    "fe.h5": "fe", "fe_stiff.h5": "fe", "fe_sparse.h5": "fe",
    "sc.h5": "component", "sc_stiff.h5": "component", "ob.h5": "component",
    "lv.h5": "main", "lv_sparse.h5": "main", "ib.h5": "main",
    "cla.h5": "package", "cla_full.h5": "package", "reference.h5": "package",
    "result.h5": "result",
    "outboard.op4": "op4", "outboard.asm": "asm", "outboard.pch": "pch",
    "nas2cam.op2": "op2", "nas2cam.op4": "nas2cam op4", "toes.toml": "spec",
    "toes_ffns.mat": "mat",
}
"""The kind of each workspace file: a swap puts a file of another kind in a role."""


@dataclass(frozen=True)
class Case:
    """One command over valid inputs."""

    name: str
    argv: tuple[str, ...]
    inputs: Mapping[str, str]  # role -> workspace file name
    output: str | None = "out.h5"  # None: the answer is stdout
    options: Mapping[str, st.SearchStrategy[str | None]] = field(default_factory=dict)
    verify: Verify | None = None
    hdf5: bool = True
    blame_any_input: bool = False  # a mismatch between two inputs may name either
    verify_always: bool = False  # every answer is checked by verify, not by the baseline

    def command_line(self, files: Mapping[str, Path], out: Path | None,
                     options: Options | None = None) -> list[str]:
        """The argv with the roles' files, the output and ``options`` (replacing any value
        the case gives the same option)."""
        words = [a.format(**{r: str(p) for r, p in files.items()}, out=str(out))
                 for a in self.argv]
        for option, value in (options or {}).items():
            values = [] if value is None else value.split(" ")
            if option in words:
                at = words.index(option)
                size = 1 + _arity(self.argv, option)
                words[at:at + size] = [option, *values]
            else:
                words += [option, *values]
        return words


def _arity(argv: tuple[str, ...], option: str) -> int:
    """How many values follow ``option`` in ``argv``."""
    at = argv.index(option)
    count = 0
    for word in argv[at + 1:]:
        if word.startswith("-") and not _is_number(word):
            break
        count += 1
    return count


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


# --------------------------------------------------------------------------- option values


def _numbers(low: float, high: float) -> st.SearchStrategy[str | None]:
    specials = st.sampled_from(["nan", "inf", "-inf", "0", "-0", "1e-300", "1e300", "abc", ""])
    return st.one_of(st.floats(low, high, allow_nan=False).map(repr), specials)


def _integers(low: int, high: int) -> st.SearchStrategy[str | None]:
    return st.one_of(st.integers(low, high).map(str), st.sampled_from(["1.5", "x", "", "1e3"]))


FLAG: st.SearchStrategy[str | None] = st.just(None)

MODES_REDUCE = _integers(-2, 14)
MODES_SYSTEM = _integers(-2, 30)
FMAX = _numbers(-10.0, 3000.0)
ZETA = _numbers(-1.0, 2.0)
WINDOW = st.tuples(_numbers(-0.5, 1.5), _numbers(-0.5, 1.5)).map(lambda pair: " ".join(
    v if v else "0" for v in pair))


# --------------------------------------------------------------------------- answers to options


def _verify_reduce(outcome: Outcome, options: Options, inputs: Mapping[str, Path],
                   files: Mapping[str, Path], output: Path | None) -> None:
    """A truncated reduction is the full one cut: the lowest modes, the same boundary part."""
    from recla.io.models import read_component

    assert output is not None
    full, cb = read_component(files["sc.h5"]), read_component(output)
    hz, full_hz = cb.frequency_hz, full.frequency_hz
    expected = full.n_modes
    if "--modes" in options:
        expected = int(options["--modes"] or 0)
    elif "--fmax" in options:
        expected = int(np.count_nonzero(full_hz <= float(options["--fmax"] or 0)))
    assert cb.n_modes == expected, (cb.n_modes, expected)
    np.testing.assert_allclose(hz, full_hz[: cb.n_modes], rtol=1e-9)
    n_i, m = cb.n_modes, full.n_modes
    np.testing.assert_allclose(cb.K[n_i:, n_i:], full.K[m:, m:], rtol=1e-9,
                               atol=1e-12 * np.abs(full.K).max())
    np.testing.assert_allclose(cb.M[n_i:, n_i:], full.M[m:, m:], rtol=1e-9, atol=1e-12)
    zeta = float(options.get("--zeta") or 0.0)
    np.testing.assert_array_equal(cb.zeta, np.full(n_i, zeta))


def _verify_cla(outcome: Outcome, options: Options, inputs: Mapping[str, Path],
                files: Mapping[str, Path], output: Path | None) -> None:
    """A truncated CLA keeps the lowest system modes of the full one, every rigid one."""
    from recla.io.results import read_package

    assert output is not None
    full, package = read_package(files["cla_full.h5"]), read_package(output)
    n = package.n_modes
    if "--modes" in options:
        assert n == int(options["--modes"] or 0)
    elif "--fmax" in options:
        assert n == int(np.count_nonzero(full.frequency_hz <= float(options["--fmax"] or 0)))
    assert package.n_rigid == full.n_rigid == 5
    np.testing.assert_allclose(package.frequency_hz, full.frequency_hz[:n], rtol=1e-8,
                               atol=1e-9)
    assert package.n_static == (full.n_static if "--static" in options else 0)
    assert package.residual is not None


def _verify_reanalyze(outcome: Outcome, options: Options, inputs: Mapping[str, Path],
                      files: Mapping[str, Path], output: Path | None) -> None:
    """The file holds what the library predicts with those options, and says which."""
    from recla.io.models import read_component
    from recla.io.results import read_package, read_responses
    from recla.reanalysis.predict import predict

    assert output is not None
    method = options.get("--method") or "conversion"
    damping = options.get("--damping") or "modal"
    pair = options.get("--pair") or "slot"
    basis = options.get("--pair-basis") or "dtm"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the run under test printed them
        expected = predict(
            read_package(files["cla.h5"]), read_component(files["sc_stiff.h5"]),
            method=method, damping=damping, pair=pair, pair_basis=basis,  # type: ignore[arg-type]
            trust="--no-trust" not in options,
        )
    got = read_responses(output)
    with h5py.File(output, "r") as f:
        assert f.attrs["method"] == method and f.attrs["damping"] == damping
        assert ("trust" in f) == ("--no-trust" not in options)
        assert ("pairing" in f) == (pair == "mac")
        np.testing.assert_allclose(f["modes/frequency_hz"][()],
                                   expected.result.frequency_hz, rtol=1e-10)
        if expected.trust is not None:
            assert f["trust"].attrs["verdict"] == expected.trust.verdict
    for case, response in expected.result.responses.items():
        for name, y in response.recovered.items():
            np.testing.assert_allclose(got[case].recovered[name], y, rtol=1e-10,
                                       atol=1e-12 * np.abs(y).max())


def _verify_compare(outcome: Outcome, options: Options, inputs: Mapping[str, Path],
                    files: Mapping[str, Path], output: Path | None) -> None:
    """Each row's max_dev and peak_err, recomputed from the raw datasets over the window."""
    rows = json.loads(outcome.stdout)
    t0, t1 = (float(v) for v in (options.get("--window") or "-inf inf").split(" "))
    assert rows
    with h5py.File(inputs["result"], "r") as r, h5py.File(inputs["reference"], "r") as ref:
        for row in rows:
            where = f"responses/{row['case']}"
            time = ref[f"{where}/time"][()]
            keep = (time >= t0) & (time <= t1)
            y = r[f"{where}/{row['group']}"][()][:, keep]
            y_ref = ref[f"{where}/{row['group']}"][()][:, keep]
            peak = np.abs(y_ref).max()
            if peak > 0:
                assert np.isclose(row["max_dev"], np.abs(y - y_ref).max() / peak, rtol=1e-12)
                assert np.isclose(row["peak_err"], (np.abs(y).max() - peak) / peak, rtol=1e-9,
                                  atol=1e-15)


# --------------------------------------------------------------------------- the registry

CASES: tuple[Case, ...] = (
    Case(
        name="reduce",
        argv=("reduce", "{fe}", "-o", "{out}"),
        inputs={"fe": "fe.h5"},
        options={"--modes": MODES_REDUCE, "--fmax": FMAX, "--zeta": ZETA},
        verify=_verify_reduce,
    ),
    Case(
        name="reduce a sparse FE file",
        argv=("reduce", "{fe}", "-o", "{out}"),
        inputs={"fe": "fe_sparse.h5"},
        options={"--modes": MODES_REDUCE, "--zeta": ZETA},
        verify=_verify_reduce,
    ),
    Case(
        name="cla",
        argv=("cla", "{main}", "{component}", "-o", "{out}", "--modes", "13",
              "--residual-flexibility"),
        inputs={"main": "lv.h5", "component": "sc.h5"},
        options={"--modes": MODES_SYSTEM, "--fmax": FMAX, "--static": FLAG},
        verify=_verify_cla,
    ),
    Case(
        name="cla on a sparse main structure",
        argv=("cla", "{main}", "{component}", "-o", "{out}", "--modes", "13",
              "--residual-flexibility"),
        inputs={"main": "lv_sparse.h5", "component": "sc.h5"},
    ),
    Case(
        name="reanalyze",
        argv=("reanalyze", "{package}", "{changed}", "-o", "{out}", "--method", "conversion"),
        inputs={"package": "cla.h5", "changed": "sc_stiff.h5"},
        options={
            "--method": st.sampled_from([*METHODS, "guess", "", "Projection"]),
            "--damping": st.sampled_from(["modal", "projected", "viscous"]),
            "--pair": st.sampled_from(["slot", "mac", "MAC"]),
            "--pair-basis": st.sampled_from(["dtm", "atm", "mass", "ltm", ""]),
            "--no-trust": FLAG,
        },
        verify=_verify_reanalyze,
    ),
    Case(
        name="reanalyze with residual vectors",
        argv=("reanalyze", "{package}", "{changed}", "-o", "{out}", "--method",
              "residual-vectors", "--no-trust"),
        inputs={"package": "cla.h5", "changed": "sc_stiff.h5"},
    ),
    Case(
        name="compare",
        argv=("compare", "{result}", "{reference}", "--json"),
        inputs={"result": "result.h5", "reference": "reference.h5"},
        output=None,
        options={"--window": WINDOW},
        verify=_verify_compare,
        blame_any_input=True,
    ),
    Case(
        name="demo",
        argv=("demo", "beam", "-o", "{out}"),
        inputs={},
        output="demo-out",
        # Only values that are refused at once: a valid demo runs for many seconds.
        options={"--size": st.sampled_from(["huge", "", "Small"])},
    ),
)
"""Every fuzzed command of issue 10. The lead extends it with the commands of the other
branches."""

OUTPUT_PROBLEMS = ("missing directory", "a directory", "an input", "an existing file")
"""Output paths the fuzzer tries: all refused but the last (replaced on success)."""


# --------------------------------------------------------------------------- the newer commands


def _raw_groups(path: Path) -> dict[tuple[str, str], tuple[np.ndarray, np.ndarray]]:
    """``(case, group) -> (time, rows)`` straight from a response file's datasets, as the
    readers must give them (float64 of the stored values)."""
    out = {}
    with h5py.File(path, "r") as f:
        for case, node in f["responses"].items():
            time = (node["time"] if "time" in node else f[f"loads/{case}/time"])[()]
            for part in ("component", "outputs", "recovery"):
                for name, data in (node[part].items() if part in node else ()):
                    if data.shape[0]:
                        out[(case, f"{part}/{name}")] = (time.astype(float),
                                                          data[()].astype(float))
    return out


def _peaks_of(path: Path) -> dict[tuple[str, str, int], tuple[float, float, float, float]]:
    """``(case, group, row) -> (max, t_max, min, t_min)`` recomputed from the raw datasets."""
    out = {}
    for (case, group), (time, y) in _raw_groups(path).items():
        for row in range(y.shape[0]):
            k, j = int(np.argmax(y[row])), int(np.argmin(y[row]))
            out[(case, group, row)] = (y[row, k], time[k], y[row, j], time[j])
    return out


def _check_peaks_csv(table: Path, result: Path) -> None:
    from recla.report.loads import read_csv

    rows = read_csv(table)
    expected = _peaks_of(result)
    got = {(r["case"], r["group"], int(r["row"])):
           tuple(float(r[k]) for k in ("max", "t_max", "min", "t_min")) for r in rows}
    assert got == expected, sorted(set(got) ^ set(expected))[:5]


def _verify_peaks(outcome: Outcome, options: Options, inputs: Mapping[str, Path],
                  files: Mapping[str, Path], output: Path | None) -> None:
    """Every row's extremes and their times, recomputed from the raw datasets, and the
    envelope over the cases of those."""
    from recla.report.loads import read_csv

    assert output is not None
    _check_peaks_csv(output, inputs["result"])
    peaks = _peaks_of(inputs["result"])
    for row in read_csv(output.with_name("envelope.csv")):
        over = [v for (case, group, r), v in peaks.items()
                if group == row["group"] and r == int(row["row"])]
        assert float(row["max"]) == max(v[0] for v in over)
        assert float(row["min"]) == min(v[2] for v in over)


def _verify_export_csv(outcome: Outcome, options: Options, inputs: Mapping[str, Path],
                       files: Mapping[str, Path], output: Path | None) -> None:
    """Each CSV is its raw dataset, bit for bit, with the times in the first column."""
    import csv

    assert output is not None
    expected = _raw_groups(inputs["result"])
    found = set()
    for table in sorted(output.rglob("*.csv")):
        case, name = table.parent.name, table.stem.replace("_", "/", 1)
        with open(table, newline="", encoding="utf-8") as stream:
            rows = list(csv.reader(stream))
        values = np.array([[float(v) for v in row] for row in rows[1:]])
        time, y = expected[(case, name)]
        np.testing.assert_array_equal(values[:, 0], time)
        np.testing.assert_array_equal(values[:, 1:].T, y)
        found.add((case, name))
    assert found == set(expected)


def _verify_report(outcome: Outcome, options: Options, inputs: Mapping[str, Path],
                   files: Mapping[str, Path], output: Path | None) -> None:
    """The report's peaks are the raw data's; compare.csv's peaks are each row's largest
    magnitude in the result and in the reference, and pct_diff their rptpct difference."""
    from recla.report.loads import read_csv

    assert output is not None and (output / "index.html").is_file()
    _check_peaks_csv(output / "peaks.csv", inputs["result"])
    ours, theirs = _raw_groups(inputs["result"]), _raw_groups(inputs["reference"])
    for row in read_csv(output / "compare.csv"):
        key, r = (row["case"], row["group"]), int(row["row"])
        assert float(row["peak"]) == np.abs(ours[key][1][r]).max()
        reference = np.abs(theirs[key][1][r]).max()
        assert float(row["reference_peak"]) == reference
        if row["pct_diff"]:
            pct = 100 * (float(row["peak"]) - reference) / reference
            assert np.isclose(float(row["pct_diff"]), pct, rtol=1e-12, atol=1e-12)


def _table(text: str, section: str, column: int) -> list[float]:
    """A column of the numbered rows of a section's table in ``recla check``'s report."""
    lines = text.split(section)[1].split("\n## ")[0].splitlines()
    return [float(line.split("|")[column]) for line in lines
            if line.startswith("|") and line.split("|")[1].strip().isdigit()]


def _verify_check(outcome: Outcome, options: Options, inputs: Mapping[str, Path],
                  files: Mapping[str, Path], output: Path | None) -> None:
    """The report is of the file given, and its frequencies are those of the uncorrupted
    file: the fixed-interface ones, and the lowest ``--free-modes N`` free-free ones. (What
    an optional dataset adds, the rigid-body mass of the geometry, is checked by the targeted
    tests, test_result_inputs.py.)"""
    from recla.cms.checks import check_model
    from recla.io.models import read_component

    assert outcome.stdout.startswith(f"# Model check: {inputs['component']}\n")
    n_free = int(options.get("--free-modes") or 25)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        component = read_component(files["ob.h5"])
        expected = check_model(component, n_free=n_free).free_free_hz
    np.testing.assert_allclose(_table(outcome.stdout, "## Free-free modes", 2), expected,
                               rtol=1e-5, atol=1e-9)
    fixed = "## Fixed-interface modes"
    if fixed in outcome.stdout:
        np.testing.assert_allclose(_table(outcome.stdout, fixed, 2), component.frequency_hz,
                                   rtol=1e-3)


def _verify_import_main(outcome: Outcome, options: Options, inputs: Mapping[str, Path],
                        files: Mapping[str, Path], output: Path | None) -> None:
    """With another ``--zeta`` the main structure is the workspace's, with that damping."""
    assert output is not None
    with h5py.File(output, "r") as ours, h5py.File(files["ib.h5"], "r") as theirs:
        assert ours.attrs["zeta"] == float(options.get("--zeta") or 0.0)
        for name in ("M", "K", "boundary", "dof_ids", "loads/toes_1/force"):
            np.testing.assert_array_equal(ours[name][()], theirs[name][()])


NEWER_CASES: tuple[Case, ...] = (
    Case(
        name="check",
        argv=("check", "{component}"),
        inputs={"component": "ob.h5"},
        output=None,
        options={"--free-modes": _integers(-2, 60)},
        verify=_verify_check,
        verify_always=True,
    ),
    Case(
        name="peaks",
        argv=("peaks", "{result}", "-o", "{out}"),
        inputs={"result": "result.h5"},
        output="peaks.csv",
        verify=_verify_peaks,
        verify_always=True,
    ),
    Case(
        name="export",
        argv=("export", "{result}", "--csv", "{out}"),
        inputs={"result": "result.h5"},
        output="csv",
        verify=_verify_export_csv,
        verify_always=True,
    ),
    Case(
        name="report",
        argv=("report", "{result}", "--reference", "{reference}", "-o", "{out}", "--no-srs",
              "--worst", "0"),
        inputs={"result": "result.h5", "reference": "reference.h5"},
        output="report",
        verify=_verify_report,
        verify_always=True,
    ),
    Case(
        name="import cb",
        argv=("import", "cb", "{op4}", "--asm", "{asm}", "--pch", "{pch}", "-o", "{out}"),
        inputs={"op4": "outboard.op4", "asm": "outboard.asm", "pch": "outboard.pch"},
        hdf5=False,
    ),
    Case(
        name="import main",
        argv=("import", "main", "{op2}", "--se", "101", "--units", "kg-mm-s", "--loads",
              "{spec}", "-o", "{out}"),
        inputs={"op2": "nas2cam.op2", "op4": "nas2cam.op4", "spec": "toes.toml",
                "mat": "toes_ffns.mat"},
        options={"--zeta": ZETA},
        verify=_verify_import_main,
        hdf5=False,
    ),
)
"""The commands added since issue 10, fuzzed by ``test_fuzz_newer_commands``. Nastran's files
are not HDF5: they get the file-level corruptions and, the text ones, a line removed."""

ALL_CASES = CASES + NEWER_CASES
