"""The Nastran commands from the command line: import, check, units, loads spec, export."""

from __future__ import annotations

import contextlib
import io

import h5py
import numpy as np
import pytest
from nastran_data import D20, TOES_DOFS, TOES_SCALE
from scipy.io import loadmat

from recla.cli.main import main
from recla.io.models import read_component, read_main


def run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in argv])
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("nastran")
    toes = loadmat(str(D20 / "toes_ffns.mat"))
    time, ffns = toes["t"].ravel(), toes["ffns"]
    # The same TOES case 1 as a CSV file, to test that path of the spec.
    np.savetxt(d / "toes1.csv", np.column_stack([time, ffns[0]]), delimiter=",",
               header="t,f", comments="")
    (d / "loads.toml").write_text(
        'outputs = [[8, 1]]\n'
        f'[histories.mat]\nfile = "{(D20 / "toes_ffns.mat").as_posix()}"\n'
        'time = "t"\nvalues = "ffns"\n'
        '[histories.csv]\nfile = "toes1.csv"\ntime = "t"\nvalues = "f"\n'
        f'[cases.toes]\nhistory = "mat"\nrows = [0, 2]\ndofs = {TOES_DOFS}\n'
        f'scale = {TOES_SCALE.tolist()}\n'
        f'[cases.csv]\nhistory = "csv"\ndofs = {TOES_DOFS}\nscale = {TOES_SCALE.tolist()}\n')
    status, out, err = run(["import", "cb", D20 / "outboard.op4", "--asm", D20 / "outboard.asm",
                            "--pch", D20 / "outboard.pch", "--units", "kg-mm-s", "-o",
                            d / "ob.h5"])
    assert status == 0 and "22 fixed-interface modes" in out and "[3, 11, 19, 27]" in out, err
    status, out, err = run(["import", "main", D20 / "nas2cam.op2", "--se", 101, "--units",
                            "kg-mm-s", "--zeta", 0.02, "--loads", d / "loads.toml", "-o",
                            d / "ib.h5"])
    assert status == 0 and "156 main DOFs" in out, err
    assert "indefinite on its own" in err and err.count("warning") == 1
    return d, ffns


def test_import_main_with_loads_spec(files):
    d, ffns = files
    with pytest.warns(UserWarning, match="indefinite"):
        main = read_main(d / "ib.h5")
    assert sorted(main.loads) == ["csv", "toes_1", "toes_3"]
    np.testing.assert_array_equal(main.loads["toes_3"].force, TOES_SCALE[:, None] * ffns[2])
    np.testing.assert_array_equal(main.loads["csv"].force, main.loads["toes_1"].force)
    np.testing.assert_array_equal(main.dof_ids[main.loads["csv"].dofs], TOES_DOFS)
    np.testing.assert_array_equal(main.dof_ids[main.outputs], [[8, 1]])
    with h5py.File(d / "ib.h5") as f:
        assert f["loads/toes_1/force"].compression == "gzip"
        assert f.attrs["units"] == "kg-mm-s"


def test_check_prints_the_mass_properties(files):
    d, _ = files
    status, out, err = run(["check", d / "ob.h5", "--reference", 600, 150, 150])
    assert status == 0, err
    assert "mass (X, Y, Z): 1.59038" in out and "CG, basic: 184.64, 150, 150" in out
    assert "6 rigid-body modes" in out and "free (not grounded)" in out


def test_units_that_differ_are_refused(files, tmp_path):
    d, _ = files
    cb = read_component(d / "ob.h5")
    with h5py.File(tmp_path / "ob_m.h5", "w") as f:
        for key in ("M", "K", "zeta"):
            f[key] = getattr(cb, key)
        f.attrs["n_modes"] = cb.n_modes
        f.attrs["units"] = "kg-m-s"
    status, _, err = run(["cla", d / "ib.h5", tmp_path / "ob_m.h5", "-o", tmp_path / "c.h5",
                          "--modes", 10])
    assert status == 2 and "ob_m.h5:/@units: is 'kg-m-s'" in err and "kg-mm-s" in err
    assert not (tmp_path / "c.h5").exists()


def test_export_needs_a_destination(files):
    d, _ = files
    status, _, err = run(["export", d / "ib.h5"])
    assert status == 2 and "--op4/--csv" in err
