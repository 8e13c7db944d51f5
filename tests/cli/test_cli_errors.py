"""Every user error of the ``recla`` command: one clear line naming the file, dataset or
option and the property at fault, exit status 2, and nothing written or changed."""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
import pytest
from cli_files import (
    INPUTS,
    Edit,
    deleted,
    edited,
    reduce_and_cla7,
    run,
    run_ok,
    set_to,
    write_demo_inputs,
)

from recla.io.hdf5 import sha256


def _nonsymmetric(K):
    K = K.copy()
    K[0, 1] += 1e-3 * np.abs(K).max()
    return K


def _indefinite(K):
    return K - 1e-3 * np.linalg.eigvalsh(K).max() * np.eye(len(K))


def _nan_at(A):
    A = A.copy()
    A[3, 3] = np.nan
    return A


def _coupled_qb(K, definite_bb: bool = True):
    K, n_i, scale = K.copy(), 12, np.abs(K).max()
    if definite_bb:
        K[n_i:, n_i:] += 1e-2 * scale * np.eye(len(K) - n_i)
    K[0, n_i] = K[n_i, 0] = 1e-3 * scale
    return K


def _coupled_qq(K):
    K = K.copy()
    K[0, 1] = K[1, 0] = 1e-3 * np.abs(K).max()
    return K


def _object_matrix(f: h5py.File) -> None:
    n = f["K"].shape[0]
    del f["K"]
    f.create_dataset("K", data=np.full((n, n), "0", dtype=object), dtype=h5py.string_dtype())


def _changed(d: Path, edit: Edit) -> list[str | Path]:
    bad = edited(d / "beam_a_stiff.h5", d / "bad.h5", edit)
    return ["reanalyze", d / "cla7.h5", bad, "-o", d / "out.h5", "--method", "projection"]


def _main(d: Path, edit: Edit) -> list[str | Path]:
    bad = edited(d / "beam_b.h5", d / "bad_lv.h5", edit)
    return ["cla", bad, d / "beam_a.h5", "-o", d / "out.h5", "--modes", "7"]


def _package(d: Path, edit: Edit) -> list[str | Path]:
    bad = edited(d / "cla7.h5", d / "bad_cla.h5", edit)
    return ["reanalyze", bad, d / "beam_a_stiff.h5", "-o", d / "out.h5", "--method", "conversion"]


def _add_residual(change: Callable[[np.ndarray], np.ndarray]) -> Edit:
    def edit(f: h5py.File) -> None:
        n_c, n_o = f["modes/phi_component"].shape[0], f["modes/phi_outputs"].shape[0]
        f["residual/flexibility"] = change(np.eye(n_c))
        f["residual/mass"] = np.eye(n_c)
        f["residual/outputs"] = np.zeros((n_o, n_c))
    return edit


def _fe(d: Path, edit: Edit) -> list[str | Path]:
    bad = edited(d / "beam_a.fe.h5", d / "bad.fe.h5", edit)
    return ["reduce", bad, "-o", d / "out.h5"]


def _fewer_modes(d: Path) -> list[str | Path]:
    run_ok(["reduce", d / "beam_a_stiff.fe.h5", "--modes", "10", "-o", d / "m10.h5"])
    return ["reanalyze", d / "cla7.h5", d / "m10.h5", "-o", d / "out.h5", "--method", "projection"]


def _truncated(d: Path) -> list[str | Path]:
    shutil.copy(d / "beam_a.h5", d / "half.h5")
    os.truncate(d / "half.h5", (d / "beam_a.h5").stat().st_size // 2)
    return ["cla", d / "beam_b.h5", d / "half.h5", "-o", d / "out.h5"]


def _text(d: Path) -> list[str | Path]:
    (d / "notes.h5").write_text("K = [1 0; 0 1]\n")
    return ["reanalyze", d / "cla7.h5", d / "notes.h5", "-o", d / "out.h5",
            "--method", "projection"]


def _hard_link(d: Path) -> list[str | Path]:
    os.link(d / "beam_a_stiff.h5", d / "link.h5")
    return ["reanalyze", d / "cla7.h5", d / "beam_a_stiff.h5", "-o", d / "link.h5",
            "--method", "projection"]


def _output_is_directory(d: Path) -> list[str | Path]:
    (d / "results").mkdir()
    return ["reduce", d / "beam_a.fe.h5", "-o", d / "results"]


def _reanalyze(d: Path, *options: str) -> list[str | Path]:
    return ["reanalyze", d / "cla7.h5", d / "beam_a_stiff.h5", "-o", d / "out.h5", *options]


def _main_boundary(change: Callable[[np.ndarray], np.ndarray]) -> Callable[[Path], list]:
    return lambda d: _main(d, set_to("boundary", change))


def _out_of_range(b: np.ndarray) -> np.ndarray:
    return np.r_[b[:-1], 99]


ERRORS: dict[str, tuple[Callable[[Path], list[str | Path]], tuple[str, ...]]] = {
    # Each case: what builds the bad input and the command line, and what stderr must hold
    # ("{d}" is the case's directory).
    "non-symmetric K in a component": (
        lambda d: _changed(d, set_to("K", _nonsymmetric)),
        ("error: {d}/bad.h5:/K: is not symmetric",)),
    "indefinite K in the main structure": (
        lambda d: _main(d, set_to("K", _indefinite)),
        ("error: {d}/bad_lv.h5:/K: is indefinite", "eigenvalue")),
    "NaN in M": (
        lambda d: _changed(d, set_to("M", _nan_at)),
        ("error: {d}/bad.h5:/M: contains 1 NaN or infinite",)),
    "boundary out of range, main": (
        _main_boundary(_out_of_range),
        ("error: {d}/bad_lv.h5:/boundary: index 99 is out of range [0, 25)",)),
    "boundary out of range, FE": (
        lambda d: _fe(d, set_to("boundary", _out_of_range)),
        ("error: {d}/bad.fe.h5:/boundary: index 99 is out of range [0, 25)",)),
    "boundary size differs from the component's": (
        _main_boundary(lambda b: b[:-1]),
        ("error: {d}/bad_lv.h5:/boundary: has 4 DOFs but the component has 5 boundary DOFs",)),
    "phi_component rows": (
        lambda d: _package(d, set_to("modes/phi_component", lambda p: p[:-1])),
        ("error: {d}/bad_cla.h5:/modes/phi_component: has shape (16, 7), expected (17, 7)",)),
    "force columns": (
        lambda d: _main(d, set_to("loads/lateral/force", lambda F: F[:, :-1])),
        ("error: {d}/bad_lv.h5:/loads/lateral/force: has shape (1, 100), expected (1, 101)",)),
    "changed component with other modes": (
        _fewer_modes,
        ("error: {d}/m10.h5:/@n_modes: is 10 but the package's component has 12 modes",)),
    "missing K": (
        lambda d: _changed(d, deleted("K")), ("error: {d}/bad.h5:/K: is missing",)),
    "missing zeta in a package": (
        lambda d: _package(d, deleted("modes/zeta")),
        ("error: {d}/bad_cla.h5:/modes/zeta: is missing",)),
    "truncated file": (_truncated, ("error: {d}/half.h5: is not a readable HDF5 file",)),
    "text file": (_text, ("error: {d}/notes.h5: is not a readable HDF5 file",)),
    "unknown method": (
        lambda d: _reanalyze(d, "--method", "guess"),
        ("recla reanalyze: error: argument --method: invalid choice: 'guess'",)),
    "no command": (lambda d: [], ("recla: error: ", "required")),
    "missing input": (
        lambda d: ["cla", d / "beam_b.h5", d / "nothere.h5", "-o", d / "out.h5"],
        ("error: {d}/nothere.h5: no such file",)),
    "modes not mass-normalised": (
        lambda d: _changed(d, set_to("M", lambda M: 1.01 * M)),
        ("error: {d}/bad.h5:/M: modes are not mass-normalised: max|M_qq - I| = 0.01",)),
    "K_qb nonzero, K_bb definite": (
        lambda d: _changed(d, set_to("K", _coupled_qb)),
        ("error: {d}/bad.h5:/K: K_qb is not zero",)),
    "K_qq not diagonal": (
        lambda d: _changed(d, set_to("K", _coupled_qq)),
        ("error: {d}/bad.h5:/K: K_qq is not diagonal",)),
    "object dataset": (
        lambda d: _changed(d, _object_matrix),
        ("error: {d}/bad.h5:/K: has type object, expected floating-point numbers",)),
    "boundary that does not restrain the FE model": (
        lambda d: _fe(d, set_to("boundary", lambda b: b[:1])),
        ("error: {d}/bad.fe.h5:/K: K_oo is singular",)),
    "too many modes": (
        lambda d: ["cla", d / "beam_b.h5", d / "beam_a.h5", "-o", d / "out.h5", "--modes", "100"],
        ("error: --modes: asked for 100 modes but the model has 27 finite modes "
         "({d}/beam_b.h5 + {d}/beam_a.h5)",)),
    "output is an input": (
        lambda d: ["reanalyze", d / "cla7.h5", d / "beam_a_stiff.h5", "-o",
                   d / "beam_a_stiff.h5", "--method", "projection"],
        ("error: {d}/beam_a_stiff.h5: is also an input", "refusing to overwrite")),
    "output is an input under another name": (
        _hard_link, ("error: {d}/link.h5: is also an input ({d}/beam_a_stiff.h5)",)),
    "output into a missing directory": (
        lambda d: ["reduce", d / "beam_a.fe.h5", "-o", d / "nodir" / "out.h5"],
        ("error: {d}/nodir/out.h5: output directory {d}/nodir does not exist",)),
    "output is a directory": (
        _output_is_directory, ("error: {d}/results: is a directory",)),
    "residual method without residual flexibility": (
        lambda d: _reanalyze(d, "--method", "residual"),
        ("error: {d}/cla7.h5:/residual: is missing", "`recla cla --residual-flexibility`")),
    "non-symmetric residual flexibility": (
        lambda d: _package(d, _add_residual(lambda G: G + np.triu(np.ones_like(G), 1))),
        ("error: {d}/bad_cla.h5:/residual/flexibility: is not symmetric",)),
    "residual flexibility of the wrong size": (
        lambda d: _package(d, _add_residual(lambda G: G[:-1])),
        ("error: {d}/bad_cla.h5:/residual/flexibility: has shape (16, 17), expected (17, 17)",)),
    "pairing on a recovery matrix the component lacks": (
        lambda d: _reanalyze(d, "--method", "projection", "--pair", "mac", "--pair-basis", "ltm"),
        ("error: --pair-basis: is 'ltm', but neither component has a recovery matrix",
         "(they have: atm, dtm, ifl, ifl_net)")),
    "compare a file without responses": (
        lambda d: ["compare", d / "beam_a.h5", d / "cla7.h5"],
        ("error: {d}/beam_a.h5:/responses: is missing",)),
}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """The demonstration's inputs and the 7-mode package of the command tests' flow."""
    d = write_demo_inputs(tmp_path_factory.mktemp("inputs"))
    reduce_and_cla7(d)
    return d


@pytest.fixture
def case_dir(inputs, tmp_path) -> Path:
    for name in (*INPUTS, "cla7.h5"):
        shutil.copy(inputs / name, tmp_path / name)
    return tmp_path


def _snapshot(d: Path) -> dict[str, str]:
    return {str(p.relative_to(d)): sha256(p) if p.is_file() else "dir" for p in d.rglob("*")}


@pytest.mark.parametrize("case", list(ERRORS))
def test_user_error(case_dir, case):
    build, expected = ERRORS[case]
    argv = build(case_dir)
    before = _snapshot(case_dir)
    status, out, err = run(argv)
    assert status == 2
    assert out == ""
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert "Traceback" not in err and "Error:" not in err  # no exception class names
    assert err.startswith(f"recla {argv[0]}: error: " if argv else "recla: error: "), err
    for part in expected:
        assert part.format(d=case_dir) in err, err
    assert _snapshot(case_dir) == before  # no output, no temporary, inputs byte-identical


def test_failed_run_keeps_an_existing_output(case_dir):
    out = case_dir / "out.h5"
    shutil.copy(case_dir / "beam_a.h5", out)
    before = sha256(out)
    edited(case_dir / "beam_a_stiff.h5", case_dir / "bad.h5", deleted("K"))
    status, _, err = run(["reanalyze", case_dir / "cla7.h5", case_dir / "bad.h5", "-o", out,
                          "--method", "projection"])
    assert status == 2 and "bad.h5:/K: is missing" in err
    assert sha256(out) == before
