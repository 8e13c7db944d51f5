"""The ``recla`` command on the beam demonstration's files: the flow from file to file
(its user errors are in ``test_cli_errors.py``).

The files are written once per session with a coarse time step (101 samples); the whole flow
(reduce, cla, reanalyze, compare) then runs in well under a second per command.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.sparse as sp
from cli_files import copy_inputs, edited, reduce_and_cla7, run, run_ok, set_to, write_demo_inputs
from conftest import free_beam

import recla
from recla.cli.main import main
from recla.demos import beam
from recla.io.hdf5 import sha256
from recla.io.models import read_component, read_fe_component, write_fe_component
from recla.io.results import read_method
from recla.reanalysis.methods import METHODS
from recla.reanalysis.verdict import RESOLUTION
from recla.studies.precision import rounded

GROUPS = {"component/d", "component/v", "component/a", "outputs/d", "outputs/v", "outputs/a",
          "recovery/dtm", "recovery/atm", "recovery/ifl", "recovery/ifl_net"}


@pytest.fixture(scope="session")
def demo_dir(tmp_path_factory) -> Path:
    """The demonstration's input files, with a coarse load case."""
    return write_demo_inputs(tmp_path_factory.mktemp("demo"))


@pytest.fixture(scope="session")
def flow(demo_dir, tmp_path_factory) -> dict[str, object]:
    """reduce -> cla --modes 7 -> reanalyze (both methods) -> full cla of the changed beam."""
    d = tmp_path_factory.mktemp("flow")
    copy_inputs(demo_dir, d)
    stdout = {
        **reduce_and_cla7(d),
        "sc_stiff.h5": run_ok(["reduce", d / "beam_a_stiff.fe.h5", "-o", d / "sc_stiff.h5"]),
        "cla_all.h5": run_ok(["cla", d / "beam_b.h5", d / "sc.h5", "-o", d / "cla_all.h5"]),
        "reference.h5": run_ok(["cla", d / "beam_b.h5", d / "sc_stiff.h5",
                                "-o", d / "reference.h5"]),
        "cla13r.h5": run_ok(["cla", d / "beam_b.h5", d / "sc.h5", "-o", d / "cla13r.h5",
                             "--modes", "13", "--residual-flexibility"]),
    }
    for package in ("cla7", "cla_all"):
        for method in ("projection", "conversion"):
            name = f"{package}_{method}.h5"
            stdout[name] = run_ok(["reanalyze", d / f"{package}.h5", d / "sc_stiff.h5",
                                   "-o", d / name, "--method", method])
    for method in METHODS:
        name = f"cla13r_{method}.h5"
        stdout[name] = run_ok(["reanalyze", d / "cla13r.h5", d / "sc_stiff.h5", "-o", d / name,
                               "--method", method])
    return {"dir": d, "stdout": stdout}


def compare_json(result: Path, reference: Path) -> list[dict]:
    return json.loads(run_ok(["compare", result, reference, "--json"]))


# --------------------------------------------------------------------------- the flow


def test_flow_writes_every_file_and_says_so(flow):
    d: Path = flow["dir"]
    for name, out in flow["stdout"].items():
        assert (d / name).is_file()
        assert out.startswith(f"{d / name}: ")
        lines = out.splitlines()
        assert len(lines) == 1 or (len(lines) == 2 and lines[1].startswith("trust: "))
    assert "7 system modes (5 rigid)" in flow["stdout"]["cla7.h5"]
    assert "0 static" in flow["stdout"]["cla7.h5"]
    assert "conversion, damping modal, 7 reduced modes" in flow["stdout"]["cla7_conversion.h5"]
    assert not [p for p in d.iterdir() if p.name.startswith(".")]  # no temporary left over
    assert (d / "cla7.h5").stat().st_mode & 0o777 == 0o666 & ~_umask()  # not mkstemp's 0o600


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def test_reduce_reproduces_the_demo_component(flow, demo_dir):
    ours, demo = read_component(flow["dir"] / "sc.h5"), read_component(demo_dir / "beam_a.h5")
    scale = np.abs(demo.K).max()
    np.testing.assert_allclose(ours.M, demo.M, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ours.K, demo.K, rtol=0, atol=1e-12 * scale)
    assert ours.n_modes == demo.n_modes == 12
    np.testing.assert_array_equal(ours.zeta, demo.zeta)
    assert sorted(ours.recovery) == sorted(demo.recovery) == ["atm", "dtm", "ifl", "ifl_net"]
    for name, rec in demo.recovery.items():
        for q, R in rec.terms.items():
            np.testing.assert_allclose(ours.recovery[name].terms[q], R, rtol=0,
                                       atol=1e-12 * (scale if q == "d" else 1.0))
        assert ours.recovery[name].on == rec.on
        assert ours.recovery[name].labels == rec.labels
    assert demo.recovery["dtm"].labels == tuple(f"point 1 {c}" for c in beam.DOF_NAMES)
    assert demo.recovery["ifl"].on == "ad"
    assert demo.recovery["ifl"].labels == tuple(f"dof {20 + k} {c}" for k, c in
                                                 enumerate(("T1", "T2", "T3", "R1", "R2")))
    assert demo.recovery["ifl_net"].labels[0] == "Fx (net)"
    assert demo.recovery["ifl_net"].labels[3] == "Mx about (0, 0, 0.45)"


def test_reduce_reads_a_sparse_fe_file(flow, tmp_path):
    fe = beam.component_fe()
    sparse = tmp_path / "sparse.fe.h5"
    write_fe_component(sparse, fe.with_(M=sp.csr_array(fe.M), K=sp.csr_array(fe.K)))
    with h5py.File(sparse) as f:
        assert isinstance(f["K"], h5py.Group)
    run_ok(["reduce", sparse, "-o", tmp_path / "sc.h5"])
    ours, dense = read_component(tmp_path / "sc.h5"), read_component(flow["dir"] / "sc.h5")
    np.testing.assert_allclose(ours.M, dense.M, rtol=0, atol=1e-9)
    np.testing.assert_allclose(ours.K, dense.K, rtol=0, atol=1e-9 * np.abs(dense.K).max())


def test_reduce_truncates(flow, tmp_path):
    out = run_ok(["reduce", flow["dir"] / "beam_a.fe.h5", "-o", tmp_path / "sc.h5",
                  "--modes", "4", "--zeta", "0.02"])
    assert "4 fixed-interface modes" in out
    sc = read_component(tmp_path / "sc.h5")
    assert sc.n_modes == 4 and sc.n_c == 9
    np.testing.assert_array_equal(sc.zeta, np.full(4, 0.02))


def test_compare_prints_a_table(flow):
    d: Path = flow["dir"]
    lines = run_ok(["compare", d / "cla7_projection.h5", d / "reference.h5"]).splitlines()
    assert lines[0].split() == ["case", "group", "max_dev", "peak_err", "at", "row", "label"]
    rows = [line.split(maxsplit=5) for line in lines[1:]]
    assert {r[1] for r in rows} == GROUPS and {r[0] for r in rows} == {"lateral"}
    table = {r[1]: (float(r[2]), int(r[4]), r[5]) for r in rows}
    parsed = {row["group"]: row for row in
              compare_json(d / "cla7_projection.h5", d / "reference.h5")}
    for group, (value, at_row, label) in table.items():
        assert value == pytest.approx(parsed[group]["max_dev"], rel=1e-3)
        assert at_row == parsed[group]["at_row"]
        assert label == parsed[group]["label"] == parsed[group]["rows"][at_row]["label"]
    # the labels of the component's recovery items, of the LV outputs and CB coordinates
    assert table["recovery/dtm"][2] == f"point 1 {beam.DOF_NAMES[table['recovery/dtm'][1]]}"
    assert table["outputs/d"][2] in ("dof 20", "dof 0")
    assert parsed["component/d"]["rows"][0]["label"] == "q1"
    assert parsed["component/d"]["rows"][12]["label"] == "dof 20 T1"
    assert [r["label"] for r in parsed["recovery/ifl_net"]["rows"]][:3] == [
        "Fx (net)", "Fy (net)", "Fz (net)"]


def test_compare_json_conversion_beats_projection(flow):
    d: Path = flow["dir"]
    rows = {m: compare_json(d / f"cla7_{m}.h5", d / "reference.h5")
            for m in ("projection", "conversion")}
    for method_rows in rows.values():
        assert {r["group"] for r in method_rows} == GROUPS
        assert {r["case"] for r in method_rows} == {"lateral"}
        sizes = {r["group"]: len(r["row_max_dev"]) for r in method_rows}
        assert sizes["recovery/dtm"] == 5 and sizes["outputs/d"] == 2
        assert sizes["component/d"] == 17
    tip = {m: next(r["max_dev"] for r in rows[m] if r["group"] == "recovery/dtm") for m in rows}
    assert 0 < tip["conversion"] < tip["projection"]


@pytest.mark.parametrize("method", ["projection", "conversion"])
def test_every_mode_kept_reproduces_the_rerun(flow, method):
    d: Path = flow["dir"]
    rows = compare_json(d / f"cla_all_{method}.h5", d / "reference.h5")
    assert {r["group"] for r in rows} == GROUPS
    worst = max(r["max_dev"] for r in rows)
    assert worst < 1e-8


def test_residual_flexibility_flows_file_to_file(flow):
    """cla --residual-flexibility stores /residual; every method reads it back, and at 5+8
    modes enrichment and the residual vectors beat the paper's methods on the tip."""
    d: Path = flow["dir"]
    assert "residual flexibility" in flow["stdout"]["cla13r.h5"]
    with h5py.File(d / "cla13r.h5") as f:
        assert f["residual/flexibility"].shape == (17, 17)
        assert f["residual/mass"].shape == (17, 17)
        assert f["residual/outputs"].shape == (2, 17)
        assert f["loads/lateral/residual_force"].shape == (17, f["loads/lateral/time"].size)
        for name, shape in (("coupling", (17, 17)), ("mass", (17, 17)), ("outputs", (2, 17))):
            assert f[f"residual/second/{name}"].shape == shape
        assert f["loads/lateral/residual_force_2"].shape == f["loads/lateral/residual_force"].shape
    tip = {m: {r["group"]: r["max_dev"] for r in compare_json(d / f"cla13r_{m}.h5",
                                                               d / "reference.h5")}["recovery/dtm"]
           for m in METHODS}
    assert tip["enriched"] < tip["residual-vectors"] < tip["conversion"] < tip["projection"]
    assert tip["residual"] < tip["projection"]


def test_auto_records_the_method_it_ran(flow):
    """--method auto runs enriched-residual-2 on a package with both blocks of residual
    vectors, says so, stores both names, and its responses are those of
    enriched-residual-2."""
    d: Path = flow["dir"]
    assert flow["stdout"]["cla13r_auto.h5"].startswith(
        f"{d / 'cla13r_auto.h5'}: auto (enriched-residual-2), damping modal")
    assert "reduced modes, residual vectors forced by the loads" in flow["stdout"][
        "cla13r_auto.h5"]
    assert read_method(d / "cla13r_auto.h5") == ("auto", "enriched-residual-2")
    with h5py.File(d / "cla13r_auto.h5") as f:
        assert bool(f.attrs["residual_forced"])
    assert read_method(d / "cla13r_enriched.h5") == ("enriched", "enriched")
    same = compare_json(d / "cla13r_auto.h5", d / "cla13r_enriched-residual-2.h5")
    assert max(r["max_dev"] for r in same) == 0.0


@pytest.mark.parametrize(("dataset", "change", "property_"), [
    ("residual/second/mass", lambda a: -a, "indefinite"),
    ("residual/second/coupling", lambda a: a[:, :-1], "shape"),
    ("residual/second/outputs", lambda a: np.full_like(a, np.nan), "NaN"),
    ("loads/lateral/residual_force_2", lambda a: a[:-1], "shape"),
])
def test_a_bad_second_block_is_one_line_naming_file_and_dataset(flow, tmp_path, dataset,
                                                                 change, property_):
    """A package whose second block of residual vectors is broken is refused in one line
    that names the file, the dataset and the property, with no output written and the
    input untouched."""
    d: Path = flow["dir"]
    bad = edited(d / "cla13r.h5", tmp_path / "bad.h5", set_to(dataset, change))
    before = sha256(bad)
    status, out, err = run(["reanalyze", bad, d / "sc_stiff.h5", "-o", tmp_path / "out.h5",
                            "--method", "auto"])
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert f"{bad}:/{dataset}" in err and property_ in err, err
    assert not (tmp_path / "out.h5").exists() and sha256(bad) == before


def test_a_package_without_residual_forces_says_its_residual_vectors_are_unforced(
        flow, tmp_path):
    """A package written before the residual forces (or by a vendor who gives G alone)
    reanalyses as before, and the command says what that means."""
    d: Path = flow["dir"]
    old = tmp_path / "old.h5"
    shutil.copy(d / "cla13r.h5", old)
    with h5py.File(old, "a") as f:
        for name in f["loads"]:
            del f[f"loads/{name}/residual_force"], f[f"loads/{name}/residual_force_2"]
    out = run_ok(["reanalyze", old, d / "sc_stiff.h5", "-o", tmp_path / "auto.h5",
                  "--method", "auto"])
    assert "residual vectors unforced (the package has no /loads/<case>/residual_force" in out
    with h5py.File(tmp_path / "auto.h5") as f:
        assert not bool(f.attrs["residual_forced"])


def test_rigid_shapes_no_rounding_explains_are_named_in_one_line(flow, tmp_path):
    """A package whose rigid-body modes move the component's modal coordinates (1e-3 of their
    largest entry) is used as given, with one warning naming the file and the dataset."""
    d = flow["dir"]

    def off_rigid(phi: np.ndarray) -> np.ndarray:
        with h5py.File(d / "cla7.h5", "r") as f:
            rigid = f["/modes/frequency_hz"][()] == 0
        phi = phi.copy()
        phi[0, rigid] += 1e-3 * np.abs(phi[:, rigid]).max()
        return phi

    bad = edited(d / "cla7.h5", tmp_path / "off.h5", set_to("/modes/phi_component", off_rigid))
    status, out, err = run(["reanalyze", bad, d / "sc_stiff.h5", "-o", tmp_path / "r.h5",
                            "--method", "conversion"])
    assert status == 0 and (tmp_path / "r.h5").exists() and "conversion" in out
    assert err.splitlines() == [
        f"recla: warning: {bad}:/modes/phi_component: its 5 rigid-body modes are 0.001 from "
        "rigid at the component, where the data's rounding explains 1.1e-14: the component "
        "may not be the one the CLA coupled (another model or other units); the shapes are "
        "used as they are"]


def test_a_rounded_package_says_its_rigid_shapes_are_held_and_records_it(flow, tmp_path):
    """A package whose mode shapes at the component are at eight digits: the result says the
    precision and how far the rigid-body modes were from rigid, and stores the latter; a
    float64 package says nothing of it."""
    d = flow["dir"]
    rounded8 = edited(d / "cla7.h5", tmp_path / "r8.h5",
                     set_to("/modes/phi_component", lambda phi: rounded(phi, 8)))
    out = run_ok(["reanalyze", rounded8, d / "sc_stiff.h5", "-o", tmp_path / "r.h5",
                  "--method", "conversion"])
    line = next(x for x in out.splitlines() if x.startswith("package: "))
    assert re.fullmatch(r"package: 8 significant digits; its rigid-body modes were \S+ from "
                        r"rigid at the component and are held rigid", line)
    with h5py.File(tmp_path / "r.h5") as f:
        assert 0 < f.attrs["rigid_shapes_held"] <= 100 * 5e-8
    assert "package: " not in flow["stdout"]["cla7_conversion.h5"]
    with h5py.File(d / "cla7_conversion.h5") as f:
        assert "rigid_shapes_held" not in f.attrs


def test_check_reads_a_package_too(flow):
    """``recla check CLA.h5``: the package's modes, precision, rigid-body modes, residual
    flexibility and the loads' rate spectrum above its highest mode."""
    out = run_ok(["check", flow["dir"] / "cla13r.h5"])
    lines = out.splitlines()
    assert lines[0] == f"# Package check: {flow['dir'] / 'cla13r.h5'}"
    assert lines[2].startswith("13 system modes (5 rigid) up to ")
    assert lines[2].endswith("residual flexibility (both blocks of residual vectors) with the "
                             "loads' residual forces")
    assert lines[3] == ("data precision: /modes/frequency_hz float64, /modes/phi_component "
                        "float64, /modes/phi_outputs float64, /residual/flexibility float64, "
                        "/residual/mass float64, /residual/second/coupling float64, "
                        "/residual/second/mass float64")
    assert "## Rigid-body modes at the component" in lines
    assert "## Load cases" in lines and "double precision" not in out


def test_reanalyze_prints_and_stores_the_trust_indicator(flow):
    d: Path = flow["dir"]
    out = flow["stdout"]["cla13r_conversion.h5"]
    assert out.splitlines()[1].startswith("trust: poor: estimated error up to ")
    with h5py.File(d / "cla13r_conversion.h5") as f:
        trust = f["trust"]
        assert trust.attrs["verdict"] == "poor"
        assert trust.attrs["coarser_modes"] == 9
        labels = [x.decode() for x in trust["labels"][()]]
        assert "lateral/recovery/atm" in labels
        estimate = trust["estimate"][()]
        terms = sum(trust[name][()] for name in ("spread", "truncation", "extrapolation", "tail"))
        np.testing.assert_allclose(estimate, terms + RESOLUTION)
        assert trust.attrs["estimate"] == pytest.approx(
            max(e for e, name in zip(estimate, labels, strict=True)
                if "/recovery/" in name))


def test_pair_by_mac_records_the_pairing(flow, tmp_path):
    d: Path = flow["dir"]
    out = run_ok(["reanalyze", d / "cla7.h5", d / "sc_stiff.h5", "-o", tmp_path / "p.h5",
                  "--method", "conversion", "--pair", "mac", "--no-trust"])
    assert out.splitlines()[0].startswith("pairing by MAC on 'dtm': ")
    with h5py.File(tmp_path / "p.h5") as f:
        assert "trust" not in f
        order = f["pairing/order"][()]
        assert sorted(order) == list(range(12))
        assert np.all(np.abs(f["pairing/sign"][()]) == 1)


def test_result_records_its_inputs(flow):
    d: Path = flow["dir"]
    with h5py.File(d / "cla7_conversion.h5") as f:
        attrs = dict(f.attrs)
    assert attrs["method"] == "conversion" and attrs["damping"] == "modal"
    assert attrs["package_file"] == "cla7.h5" and attrs["changed_file"] == "sc_stiff.h5"
    assert attrs["package_sha256"] == sha256(d / "cla7.h5")
    assert attrs["changed_sha256"] == sha256(d / "sc_stiff.h5")


def test_projected_damping_is_recorded(flow, tmp_path):
    d: Path = flow["dir"]
    run_ok(["reanalyze", d / "cla7.h5", d / "sc_stiff.h5", "-o", tmp_path / "out.h5",
            "--method", "projection", "--damping", "projected"])
    with h5py.File(tmp_path / "out.h5") as f:
        assert f.attrs["damping"] == "projected"


def _elastic_by_hand(path: Path, case: str, group: str) -> np.ndarray:
    """A group's history less its rigid share, straight from the file's datasets."""
    with h5py.File(path) as f:
        y = f[f"responses/{case}/{group}"][()]
        part, name = group.split("/")
        modal = {q: f[f"responses/{case}/rigid/{q}"][()] for q in "dva"}
        if part == "recovery":
            terms = {q: f[f"rigid/recovery/{name}/{q}"][()] for q in f[f"rigid/recovery/{name}"]}
        else:
            terms = {name: f[f"rigid/{part}"][()]}
    return y - sum(S @ modal[q] for q, S in terms.items())


def test_compare_elastic_takes_out_the_rigid_body_motion(flow, tmp_path):
    d: Path = flow["dir"]
    result, reference = d / "cla7_conversion.h5", d / "reference.h5"
    plain = {r["group"]: r for r in compare_json(result, reference)}
    elastic = {r["group"]: r for r in json.loads(run_ok(["compare", result, reference,
                                                         "--elastic", "--json"]))}
    assert elastic.keys() == plain.keys() == GROUPS
    for group in ("outputs/d", "recovery/dtm", "recovery/ifl", "component/a"):
        y, y_ref = _elastic_by_hand(result, "lateral", group), \
            _elastic_by_hand(reference, "lateral", group)
        expected = np.abs(y - y_ref).max() / np.abs(y_ref).max()
        assert elastic[group]["max_dev"] == pytest.approx(expected, rel=1e-9), group
    # the floating beam's rigid-body share is a few per cent of its displacement peaks: taking
    # it out must move max_dev (a no-op --elastic would not)
    for group in ("outputs/d", "recovery/ifl"):
        assert abs(elastic[group]["max_dev"] - plain[group]["max_dev"]) > \
            0.01 * plain[group]["max_dev"], group
    for row in json.loads(run_ok(["compare", d / "cla_all_projection.h5", reference,
                                  "--elastic", "--json"])):
        assert row["max_dev"] < 1e-8, row
    old = tmp_path / "old.h5"
    shutil.copy(reference, old)
    with h5py.File(old, "a") as f:
        del f["rigid"]
    status, out, err = run(["compare", result, old, "--elastic"])
    assert status == 2 and out == ""
    assert err.startswith(f"recla compare: error: {old}:/rigid: is missing") and "without " \
        "--elastic" in err and err.count("\n") == 1
    run_ok(["compare", result, old])  # without --elastic the file is as good as before


def test_cla_initial_static_is_recorded_and_followed(flow, tmp_path):
    """--initial static: the package says so per case, and an all-mode reanalysis starts the
    same way as the re-run CLA of the changed beam from static equilibrium."""
    d: Path = flow["dir"]
    out = run_ok(["cla", d / "beam_b.h5", d / "sc.h5", "-o", tmp_path / "static.h5",
                  "--initial", "static"])
    assert "1 load case(s) (1 from static equilibrium)" in out
    with h5py.File(tmp_path / "static.h5") as f:
        assert f["loads/lateral"].attrs["initial"] == "static"
    with h5py.File(d / "cla_all.h5") as f:
        assert f["loads/lateral"].attrs["initial"] == "rest"
    run_ok(["cla", d / "beam_b.h5", d / "sc_stiff.h5", "-o", tmp_path / "rerun.h5",
            "--initial", "static"])
    run_ok(["reanalyze", tmp_path / "static.h5", d / "sc_stiff.h5", "-o", tmp_path / "r.h5",
            "--method", "projection", "--no-trust"])
    for row in compare_json(tmp_path / "r.h5", tmp_path / "rerun.h5"):
        assert row["max_dev"] < 1e-8, row
    # from rest, the same change gives another response
    worst = max(r["max_dev"] for r in compare_json(tmp_path / "r.h5", d / "reference.h5"))
    assert worst > 1e-2
    status, _, err = run(["cla", d / "beam_b.h5", d / "sc.h5", "-o", tmp_path / "x.h5",
                          "--initial", "moving"])
    assert status == 2 and "--initial" in err and not (tmp_path / "x.h5").exists()


def test_the_console_command_in_a_subprocess(flow, tmp_path):
    """The same flow in fresh processes gives the same comparison, and errors are one line."""
    src = Path(recla.__file__).resolve().parents[1]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(src), *filter(None, [os.environ.get("PYTHONPATH")])])}

    def recla_(*argv: str | Path) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "recla.cli.main", *map(str, argv)],
                              capture_output=True, text=True, env=env, cwd=tmp_path, timeout=60)

    demo = flow["dir"]
    steps = [
        ("reduce", demo / "beam_a.fe.h5", "-o", "sc.h5"),
        ("reduce", demo / "beam_a_stiff.fe.h5", "-o", "sc_stiff.h5"),
        ("cla", demo / "beam_b.h5", "sc.h5", "-o", "cla7.h5", "--modes", "7"),
        ("reanalyze", "cla7.h5", "sc_stiff.h5", "-o", "conversion.h5", "--method", "conversion"),
    ]
    for step in steps:
        done = recla_(*step)
        assert (done.returncode, done.stderr) == (0, ""), done.stderr
    done = recla_("compare", "conversion.h5", demo / "reference.h5", "--json")
    assert done.returncode == 0
    theirs = {r["group"]: r["max_dev"] for r in json.loads(done.stdout)}
    ours = {r["group"]: r["max_dev"]
            for r in compare_json(demo / "cla7_conversion.h5", demo / "reference.h5")}
    assert theirs.keys() == ours.keys() == GROUPS
    for group, value in ours.items():
        assert theirs[group] == pytest.approx(value, rel=1e-9)
    done = recla_("compare", "conversion.h5", "missing.h5")
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr == "recla compare: error: missing.h5: no such file\n"


def test_help_exits_zero(capsys):
    assert main(["--help"]) == 0
    assert "reanalyze" in capsys.readouterr().out


def test_compare_json_is_strict_json_for_an_all_zero_reference(flow, tmp_path):
    """A reference group that is identically zero gives max_dev null, not Infinity."""
    d: Path = flow["dir"]
    reference = tmp_path / "zero_reference.h5"
    shutil.copy(d / "reference.h5", reference)
    with h5py.File(reference, "r+") as f:
        f["responses/lateral/recovery/dtm"][...] = 0.0
    out = run_ok(["compare", "--json", d / "cla7_projection.h5", reference])

    def reject(constant: str) -> None:
        raise ValueError(f"non-standard JSON constant {constant}")

    rows = {row["group"]: row for row in json.loads(out, parse_constant=reject)}
    assert rows["recovery/dtm"]["max_dev"] is None
    assert rows["recovery/atm"]["max_dev"] > 0


def test_reduce_without_xyz_writes_ifl_only_and_says_so(tmp_path):
    fe = beam.component_fe().with_(xyz=None, components=None)
    write_fe_component(tmp_path / "bare.fe.h5", fe)
    out = run_ok(["reduce", tmp_path / "bare.fe.h5", "-o", tmp_path / "bare.h5"])
    assert "no /xyz: no net interface loads (ifl_net) written" in out
    cb = read_component(tmp_path / "bare.h5")
    assert sorted(cb.recovery) == ["atm", "dtm", "ifl"]
    assert cb.recovery["ifl"].labels == tuple(f"dof {k}" for k in range(20, 25))


def test_fe_xyz_per_node_shorthand(tmp_path):
    """6 DOFs a node: /xyz (n/6, 3) alone stands for every DOF's location and component."""
    M, K = free_beam(4)
    nodes = np.column_stack([np.zeros((2, 5)).T, np.linspace(0, 1, 5)])
    path = tmp_path / "free.fe.h5"
    with h5py.File(path, "w") as f:
        f["M"], f["K"], f["boundary"], f["xyz"] = M, K, np.arange(24, 30), nodes
    fe = read_fe_component(path)
    np.testing.assert_array_equal(fe.xyz[6 * 3 + 2], nodes[3])
    np.testing.assert_array_equal(fe.components[:7], [1, 2, 3, 4, 5, 6, 1])
    run_ok(["reduce", path, "-o", tmp_path / "free.h5"])
    net = read_component(tmp_path / "free.h5").recovery["ifl_net"]
    assert net.labels[3] == "Mx about (0, 0, 1)"
    with h5py.File(path, "r+") as f:
        del f["xyz"]  # a wrong row count: neither per node nor per DOF
        f["xyz"] = nodes[:4]
    status, _, err = run(["reduce", path, "-o", tmp_path / "bad.h5"])
    assert status == 2 and "free.fe.h5:/xyz: has 4 rows" in err


def test_float32_frequencies_are_taken_from_the_shapes_and_the_run_says_so(flow, tmp_path):
    """A package whose frequencies alone are float32 (22 elastic): the reanalysis takes
    those that its float64 shapes know better from the shapes, and says how many; a float64
    package says nothing of it."""
    d = flow["dir"]
    f32 = edited(d / "cla_all.h5", tmp_path / "f32.h5",
                set_to("/modes/frequency_hz", lambda f: rounded(f, "float32")))
    out = run_ok(["reanalyze", f32, d / "sc_stiff.h5", "-o", tmp_path / "r.h5",
                  "--method", "conversion"])
    line = next(x for x in out.splitlines() if x.startswith("package: "))
    assert re.fullmatch(r"package: its frequencies are float32; \d+ of 22 elastic ones were "
                        r"taken from the mode shapes, which know them better", line)
    assert "package: " not in flow["stdout"]["cla_all_conversion.h5"]


def test_a_package_whose_component_is_another_says_so_once(flow, tmp_path):
    """A package whose stored component is 30 % stiffer than the one its CLA coupled: the
    interface is the same, so the rigid-body modes cannot tell, but the elastic modes miss
    the component's modal equations; one warning names the file and the dataset, and the
    run goes on."""
    d = flow["dir"]
    other = edited(d / "cla7.h5", tmp_path / "other.h5", set_to("/component/K", lambda K: 1.3 * K))
    status, out, err = run(["reanalyze", other, d / "sc_stiff.h5", "-o", tmp_path / "r.h5",
                            "--method", "conversion"])
    assert status == 0 and (tmp_path / "r.h5").exists() and "conversion" in out
    assert len(err.splitlines()) == 1
    assert re.fullmatch(rf"recla: warning: {re.escape(str(other))}:/modes/phi_component: its "
                        r"elastic modes miss the component's modal equations by up to \S+ "
                        r"\(rounded data stay below 1e-04\): the component may not be the one "
                        r"the CLA coupled \(another revision, model or units\)", err.strip())
