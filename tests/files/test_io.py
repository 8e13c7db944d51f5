"""The file layer: round trips of every file of FORMATS.md, checked reads, atomic writes."""

from __future__ import annotations

import hashlib
import os
import re
from dataclasses import replace
from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.sparse as sp

import recla
from recla.cla.package import ClaPackage, run_cla
from recla.cms.component import CraigBampton, Recovery
from recla.cms.interface import with_interface_recovery
from recla.cms.recovery import CaseResponse
from recla.demos import beam
from recla.errors import InputError
from recla.io.hdf5 import atomic_output, read_array, read_matrix, sha256
from recla.io.models import (
    read_component,
    read_fe_component,
    read_main,
    write_component,
    write_fe_component,
    write_main,
)
from recla.io.results import read_package, read_responses, write_package, write_result
from recla.reanalysis.solve import reanalyze

DT = 1e-2
"""A coarse time step: 101 samples, enough for the file layer."""


@pytest.fixture(scope="session")
def main_structure():
    return replace(beam.main_structure(dt=DT), zeta=0.02)


@pytest.fixture(scope="session")
def packages(main_structure, beam_components):
    """CLA packages of the original beam: every mode (with static modes), 7 modes, 7 + static."""
    original = beam_components[0]
    return {
        "full": run_cla(main_structure, original),
        "truncated": run_cla(main_structure, original, n_modes=7),
        "truncated+static": run_cla(main_structure, original, n_modes=7, static=True),
        "truncated+residual": run_cla(main_structure, original, n_modes=9, residual=True),
    }


def _same_cb(a: CraigBampton, b: CraigBampton) -> None:
    np.testing.assert_array_equal(a.M, b.M)
    np.testing.assert_array_equal(a.K, b.K)
    assert a.n_modes == b.n_modes
    np.testing.assert_array_equal(a.zeta, b.zeta)
    assert sorted(a.recovery) == sorted(b.recovery)
    for name, rec in a.recovery.items():
        assert sorted(rec.terms) == sorted(b.recovery[name].terms)
        for q, R in rec.terms.items():
            np.testing.assert_array_equal(R, b.recovery[name].terms[q])
        assert rec.on == b.recovery[name].on
        assert rec.labels == b.recovery[name].labels


def _same_responses(a: dict[str, CaseResponse], b: dict[str, CaseResponse]) -> None:
    assert sorted(a) == sorted(b)
    for case, r in a.items():
        s = b[case]
        np.testing.assert_array_equal(r.time, s.time)
        for part in ("component", "outputs"):
            for q in ("d", "v", "a"):
                np.testing.assert_array_equal(
                    getattr(getattr(r, part), q), getattr(getattr(s, part), q)
                )
        assert sorted(r.recovered) == sorted(s.recovered)
        for name, y in r.recovered.items():
            np.testing.assert_array_equal(y, s.recovered[name])


# --------------------------------------------------------------------------- round trips


@pytest.mark.parametrize("storage", ["dense", "csr"])
def test_fe_component_round_trip(tmp_path, storage):
    fe = beam.component_fe()
    if storage == "csr":
        fe = replace(fe, M=sp.csr_array(fe.M), K=sp.csr_array(fe.K))
    path = tmp_path / "fe.h5"
    write_fe_component(path, fe)
    with h5py.File(path) as f:  # the layout of FORMATS.md
        if storage == "csr":
            assert isinstance(f["K"], h5py.Group)
            assert {"data", "indices", "indptr"} <= set(f["K"])
            assert tuple(f["K"].attrs["shape"]) == fe.K.shape
        else:
            assert isinstance(f["K"], h5py.Dataset) and f["K"].dtype == np.float64
        assert f["boundary"].dtype == np.int64
    back = read_fe_component(path)
    assert sp.issparse(back.K) == (storage == "csr")
    for name in ("M", "K"):
        np.testing.assert_array_equal(recla.checks.as_dense(getattr(back, name)),
                                      recla.checks.as_dense(getattr(fe, name)))
    np.testing.assert_array_equal(back.boundary, fe.boundary)
    np.testing.assert_array_equal(back.outputs, fe.outputs)
    assert back.output_labels == fe.output_labels


def test_csr_written_by_another_tool_is_read(tmp_path):
    """int32 indices, float shape attribute: what scipy or MATLAB exporters might write."""
    K = beam.component_fe().K
    A = sp.csr_array(K)
    path = tmp_path / "m.h5"
    with h5py.File(path, "w") as f:
        g = f.create_group("K")
        g.attrs["shape"] = np.asarray(A.shape, dtype=np.float64)
        g["data"], g["indices"], g["indptr"] = A.data, A.indices.astype(np.int32), A.indptr
    with h5py.File(path) as f:
        np.testing.assert_array_equal(read_matrix(f, "K").toarray(), K)


def test_component_round_trip(tmp_path, beam_components):
    cb = beam_components[0]
    rng = np.random.default_rng(1)
    vtm = Recovery(matrix=rng.standard_normal((3, cb.n_c)), on="v", labels=("v1", "v2", "v3"))
    cb = replace(cb, zeta=np.linspace(0.01, 0.05, cb.n_modes),
                 recovery={**cb.recovery, "vtm": vtm, "raw": Recovery(matrix=vtm.matrix, on="d")})
    cb = with_interface_recovery(cb)
    path = tmp_path / "sc.h5"
    write_component(path, cb)
    back = read_component(path)
    _same_cb(back, cb)
    assert back.recovery["vtm"].on == "v" and back.recovery["raw"].labels == ()
    assert back.recovery["dtm"].on == "d" and back.recovery["atm"].on == "a"
    assert back.recovery["ifl"].on == "ad" and back.recovery["ifl"].matrix is None
    with h5py.File(path, "r+") as f:  # formats.md's layout: no `matrix`, older readers refuse
        assert sorted(f["recovery/ifl"]) == ["labels", "matrix_a", "matrix_d"]
        assert f["recovery/ifl"].attrs["on"] == "ad"
        del f["recovery/ifl/matrix_d"]
    with pytest.raises(InputError, match="recovery/ifl/matrix_d: is missing"):
        read_component(path)


def test_component_without_zeta_defaults_to_zero(tmp_path, beam_components):
    path = tmp_path / "sc.h5"
    write_component(path, replace(beam_components[0], zeta=np.full(12, 0.03)))
    with h5py.File(path, "r+") as f:
        del f["zeta"]
    np.testing.assert_array_equal(read_component(path).zeta, np.zeros(12))


@pytest.mark.parametrize("storage", ["dense", "csr"])
def test_main_structure_round_trip(tmp_path, main_structure, storage):
    main = main_structure
    if storage == "csr":
        main = replace(main, M=sp.csr_array(main.M), K=sp.csr_array(main.K))
    path = tmp_path / "lv.h5"
    write_main(path, main)
    back = read_main(path)
    for name in ("M", "K"):
        np.testing.assert_array_equal(recla.checks.as_dense(getattr(back, name)),
                                      recla.checks.as_dense(getattr(main, name)))
    np.testing.assert_array_equal(back.boundary, main.boundary)
    np.testing.assert_array_equal(back.outputs, main.outputs)
    assert back.zeta == 0.02
    assert sorted(back.loads) == ["lateral"]
    for field in ("time", "dofs", "force"):
        np.testing.assert_array_equal(getattr(back.loads["lateral"], field),
                                      getattr(main.loads["lateral"], field))


@pytest.mark.parametrize("which", ["full", "truncated", "truncated+static", "truncated+residual"])
def test_package_round_trip(tmp_path, packages, which):
    package: ClaPackage = packages[which]
    assert (package.n_static > 0) == (which in ("full", "truncated+static"))
    path = tmp_path / "cla.h5"
    write_package(path, package)
    back = read_package(path)
    for field in ("frequency_hz", "zeta", "phi_component", "phi_outputs", "outputs",
                  "static_component", "static_outputs"):
        np.testing.assert_array_equal(getattr(back, field), getattr(package, field))
    assert back.n_static == package.n_static
    assert sorted(back.loads) == sorted(package.loads)
    for name, load in package.loads.items():
        for field in ("time", "modal_force", "static_force"):
            np.testing.assert_array_equal(getattr(back.loads[name], field), getattr(load, field))
    _same_cb(back.component, package.component)
    _same_responses(read_responses(path), dict(package.responses))
    assert (back.residual is None) == (package.residual is None) == (which != "truncated+residual")
    if package.residual is not None:
        for field in ("flexibility", "mass", "outputs"):
            np.testing.assert_array_equal(getattr(back.residual, field),
                                          getattr(package.residual, field))
    forced = which == "truncated+residual"
    assert back.has_residual_forces == package.has_residual_forces == forced
    for name, load in package.loads.items():
        if load.residual_force is not None:
            np.testing.assert_array_equal(back.loads[name].residual_force, load.residual_force)


def test_a_package_from_before_the_residual_forces_reads_without_them(tmp_path, packages):
    path = tmp_path / "cla.h5"
    write_package(path, packages["truncated+residual"])
    with h5py.File(path, "a") as f:
        for name in f["loads"]:
            del f[f"loads/{name}/residual_force"], f[f"loads/{name}/residual_force_2"]
    back = read_package(path)
    assert back.residual is not None and not back.has_residual_forces


def test_residual_forces_without_the_residual_are_refused(tmp_path, packages):
    path = tmp_path / "cla.h5"
    write_package(path, packages["truncated+residual"])
    with h5py.File(path, "a") as f:
        del f["residual"]
    with pytest.raises(InputError, match="needs /residual too") as caught:
        read_package(path)
    assert caught.value.dataset.startswith("/loads/") and caught.value.dataset.endswith(
        "/residual_force")


def test_package_copies_the_component_file_whole(tmp_path, packages, beam_components):
    """FORMATS: /component is the coupled component file, copied whole (extras included)."""
    source = tmp_path / "sc.h5"
    write_component(source, beam_components[0])
    with h5py.File(source, "r+") as f:
        f["notes/owner"] = np.arange(3)
        f.attrs["mission"] = "demo"
    path = tmp_path / "cla.h5"
    write_package(path, packages["truncated"], component_file=source)
    with h5py.File(path, "r") as f:
        np.testing.assert_array_equal(f["component/notes/owner"][()], np.arange(3))
        assert f["component"].attrs["mission"] == "demo"
        np.testing.assert_array_equal(f["component/M"][()], beam_components[0].M)
    _same_cb(read_package(path).component, beam_components[0])


def test_result_round_trip(tmp_path, packages, beam_components):
    package_path, changed_path = tmp_path / "cla.h5", tmp_path / "changed.h5"
    write_package(package_path, packages["truncated"])
    write_component(changed_path, beam_components[1])
    result = reanalyze(packages["truncated"], beam_components[1], method="conversion",
                       damping="projected")
    out = tmp_path / "out.h5"
    write_result(out, result, {"package": package_path, "changed": changed_path})
    _same_responses(read_responses(out), dict(result.responses))
    with h5py.File(out) as f:
        np.testing.assert_array_equal(f["modes/frequency_hz"][()], result.frequency_hz)
        attrs = dict(f.attrs)
    assert attrs["method"] == "conversion" and attrs["damping"] == "projected"
    for role, path in (("package", package_path), ("changed", changed_path)):
        assert attrs[f"{role}_file"] == path.name
        assert attrs[f"{role}_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert attrs["recla_version"] == recla.__version__


def test_responses_use_load_times_when_response_time_is_absent(tmp_path, packages):
    """Files written by other tools may omit the extension /responses/<case>/time."""
    path = tmp_path / "cla.h5"
    write_package(path, packages["truncated"])
    with h5py.File(path, "r+") as f:
        del f["responses/lateral/time"]
    _same_responses(read_responses(path), dict(packages["truncated"].responses))


# --------------------------------------------------------------------------- checked reads


def _h5(path: Path, **datasets) -> Path:
    with h5py.File(path, "w") as f:
        for name, value in datasets.items():
            f[name] = value
    return path


def _error(call, *args) -> InputError:
    with pytest.raises(InputError) as info:
        call(*args)
    return info.value


@pytest.mark.parametrize(
    ("value", "problem"),
    [
        (np.array([["a", "b"], ["c", "d"]], dtype=object), "expected floating-point numbers"),
        (np.ones((2, 2), dtype=complex), "expected floating-point numbers"),
        (np.ones((2, 2), dtype=bool), "expected floating-point numbers"),
        (np.ones(4), "expected a 2-D array"),
        (np.array([[1.0, np.inf], [0.0, 1.0]]), "NaN or infinite"),
    ],
)
def test_read_array_rejects_what_is_not_a_numeric_matrix(tmp_path, value, problem):
    with h5py.File(tmp_path / "x.h5", "w") as f:
        if value.dtype == object:
            f.create_dataset("A", data=value, dtype=h5py.string_dtype())
        else:
            f["A"] = value
        error = _error(read_array, f, "A", 2)
        assert error.where == "/A" and problem in error.problem
        assert _error(read_matrix, f, "A").where == "/A"


def test_object_datasets_are_rejected_where_numbers_are_expected(tmp_path, beam_components):
    """Object (variable-length) datasets never reach numpy as objects."""
    path = tmp_path / "sc.h5"
    write_component(path, beam_components[0])
    with h5py.File(path, "r+") as f:
        n_c = f["M"].shape[0]
        del f["K"]
        ragged = f.create_dataset("K", (n_c, n_c), dtype=h5py.vlen_dtype(np.float64))
        for k in range(n_c):
            ragged[k, k] = np.ones(k + 1)
        del f["zeta"]
        f.create_dataset("zeta", data=["0.1"] * 12, dtype=h5py.string_dtype())
    error = _error(read_component, path)
    expected = "has type object, expected floating-point numbers"
    assert error.where == f"{path}:/K" and error.problem == expected
    with h5py.File(path, "r+") as f:
        del f["K"]
        f["K"] = np.eye(n_c)
    error = _error(read_component, path)
    assert error.where == f"{path}:/zeta" and error.problem == expected


def test_indices_must_be_integers(tmp_path):
    fe = beam.component_fe()
    path = _h5(tmp_path / "fe.h5", M=fe.M, K=fe.K, boundary=fe.boundary.astype(float))
    error = _error(read_fe_component, path)
    assert error.where == f"{path}:/boundary" and "expected integers" in error.problem


def test_fe_indices_are_checked_against_the_model(tmp_path):
    fe = beam.component_fe()
    path = _h5(tmp_path / "fe.h5", M=fe.M, K=fe.K, boundary=fe.boundary, outputs=[0, 25])
    error = _error(read_fe_component, path)
    assert error.where == f"{path}:/outputs" and "25 is out of range [0, 25)" in error.problem


@pytest.mark.parametrize(
    ("shape", "indptr"),
    [([25], None), ([25.5, 25], None), ([-1, 25], None), ([25, 25], np.zeros(3, np.int64))],
)
def test_bad_csr_groups_are_named(tmp_path, shape, indptr):
    A = sp.csr_array(beam.component_fe().K)
    with h5py.File(tmp_path / "m.h5", "w") as f:
        g = f.create_group("K")
        g.attrs["shape"] = np.asarray(shape)
        g["data"], g["indices"] = A.data, A.indices
        g["indptr"] = A.indptr if indptr is None else indptr
        error = _error(read_matrix, f, "K")
    assert error.where.startswith("/K/")


def test_structure_errors_name_the_node(tmp_path, main_structure):
    """A dataset where a group belongs, or a text attribute, is an InputError, not a crash."""
    path = tmp_path / "lv.h5"
    write_main(path, main_structure)
    with h5py.File(path, "r+") as f:
        f.attrs["zeta"] = "two percent"
    error = _error(read_main, path)
    assert error.where == f"{path}:/@zeta" and "expected a number" in error.problem
    with h5py.File(path, "r+") as f:
        f.attrs["zeta"] = 0.0
        del f["loads"]
        f["loads"] = np.zeros(3)
    error = _error(read_main, path)
    assert error.where == f"{path}:/loads" and "expected a group" in error.problem


def test_labels_must_be_text(tmp_path, beam_components):
    path = tmp_path / "sc.h5"
    write_component(path, beam_components[0])
    with h5py.File(path, "r+") as f:
        del f["recovery/dtm/labels"]
        f["recovery/dtm/labels"] = np.arange(5)
    error = _error(read_component, path)
    assert error.where == f"{path}:/recovery/dtm/labels"


def test_response_histories_must_match_the_sampling(tmp_path, packages):
    path = tmp_path / "cla.h5"
    write_package(path, packages["truncated"])
    with h5py.File(path, "r+") as f:
        y = f["responses/lateral/recovery/dtm"][()]
        del f["responses/lateral/recovery/dtm"]
        f["responses/lateral/recovery/dtm"] = y[:, :-1]
    error = _error(read_responses, path)
    assert error.where == f"{path}:/responses/lateral/recovery/dtm" and "shape" in error.problem


def test_missing_and_unreadable_files(tmp_path):
    assert _error(read_main, tmp_path / "none.h5").problem == "no such file"
    assert _error(read_main, tmp_path).problem == "is not a file"
    (tmp_path / "text.h5").write_text("M = [1 0; 0 1]\n")
    assert "not a readable HDF5 file" in _error(read_main, tmp_path / "text.h5").problem


# --------------------------------------------------------------------------- atomic output


def test_atomic_output_leaves_nothing_on_error(tmp_path):
    target = tmp_path / "out.h5"
    with pytest.raises(RuntimeError, match="boom"), atomic_output(target) as f:
        f["x"] = np.zeros(3)
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_atomic_output_does_not_clobber_an_existing_file(tmp_path):
    target = _h5(tmp_path / "out.h5", x=np.arange(3.0))
    before = sha256(target)
    with pytest.raises(KeyboardInterrupt), atomic_output(target) as f:
        f["x"] = np.zeros(3)
        raise KeyboardInterrupt
    assert sha256(target) == before
    assert [p.name for p in tmp_path.iterdir()] == ["out.h5"]


def test_atomic_output_replaces_on_success_with_ordinary_permissions(tmp_path):
    target = _h5(tmp_path / "out.h5", x=np.arange(3.0))
    with atomic_output(target) as f:
        f["y"] = np.ones(2)
    with h5py.File(target) as f:
        assert list(f) == ["y"]
    assert [p.name for p in tmp_path.iterdir()] == ["out.h5"]
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask


@pytest.mark.parametrize("where", ["missing/out.h5", "."])
def test_atomic_output_refuses_bad_destinations(tmp_path, where):
    target = tmp_path / where
    with pytest.raises(InputError) as info, atomic_output(target):
        pytest.fail("must not open")
    assert info.value.where == str(target)
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- never unpickle

UNPICKLING = re.compile(
    r"\bimport\s+(c?pickle|dill|joblib|shelve|marshal)\b"
    r"|\bfrom\s+(c?pickle|dill|joblib|shelve|marshal)\b"
    r"|\bpickle\.|allow_pickle|\b(np|numpy)\.load\b|from\s+numpy\s+import[^\n]*\bload\b"
)


def test_nothing_in_src_unpickles():
    src = Path(recla.__file__).parent
    files = sorted(src.rglob("*.py"))
    assert len(files) > 10
    hits = [f"{p}:{m.group(0)}" for p in files for m in UNPICKLING.finditer(p.read_text())]
    assert hits == []
    assert UNPICKLING.search("x = np.load(path, allow_pickle=True)")  # the pattern works
    assert UNPICKLING.search("import pickle")
