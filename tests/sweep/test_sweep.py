"""``recla sweep`` on variants of the beam demonstration.

Most sweeps run in this process (``--workers 0``); one module-scoped dask LocalCluster of two
worker processes checks that the cluster gives the same file, whatever the batching.
"""

from __future__ import annotations

import contextlib
import io
import warnings
from collections.abc import Sequence
from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.linalg as la

from recla.cla.package import run_cla
from recla.cli.main import main
from recla.cms.craig_bampton import craig_bampton
from recla.demos import beam
from recla.io.models import write_component
from recla.io.results import read_package, read_responses, write_package
from recla.results.peaks import extremes
from recla.sweep.parts import part_file, parts_folder, read_part, write_part
from recla.sweep.run import (
    BATCH_MOST,
    BATCH_SHARE,
    STOP_AFTER,
    batches,
    compute,
    finished,
    run_sweep,
)
from recla.sweep.spec import (
    Variant,
    draw_generator,
    read_spec,
    read_variants,
    scaled_component,
)
from recla.sweep.variant import Outcome, SweepOptions

DT = 1e-2
N_MODES = 13
"""5 rigid + 8 elastic system modes kept by the beam CLA."""

SPEC = """
[[variant]]
name = "soft-2"
stiffness = { 2 = 0.7 }

[[series]]
name = "heavy"
quantity = "mass"
modes = [1, 3]
factors = [1.2, 0.8]

[[monte_carlo]]
name = "mc"
count = 5
seed = 7
stiffness = { modes = "all", distribution = "uniform", low = 0.7, high = 1.4 }
mass = { modes = [1, 2], distribution = "lognormal", sigma = 0.1 }
"""


def run(argv: Sequence[str | Path]) -> tuple[int, str, str]:
    """``recla ARGV`` in this process: exit status, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in argv])
    return status, out.getvalue(), err.getvalue()


def _cb(stiffness: float, n_modes: int | None = None):
    fe = beam.component_fe(stiffness)
    return craig_bampton(fe.M, fe.K, fe.boundary, n_modes=n_modes, outputs=fe.outputs,
                         output_labels=fe.output_labels)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """The beam CLA package, a folder of changed beams (one bad) and a spec."""
    d = tmp_path_factory.mktemp("sweep")
    original = _cb(1.0)
    package = run_cla(beam.main_structure(dt=DT), original, n_modes=N_MODES)
    write_package(d / "cla.h5", package)
    (d / "beams").mkdir()
    for stem, stiffness in (("stiff-1.5", 1.5), ("stiff-2", 2.0), ("soft-0.8", 0.8)):
        write_component(d / "beams" / f"{stem}.h5", _cb(stiffness))
    (d / "spec.toml").write_text(SPEC, encoding="utf-8")
    return d


def _contents(path: Path) -> dict[str, object]:
    """Every dataset's and attribute's value in an HDF5 file, by path."""
    out: dict[str, object] = {}
    with h5py.File(path, "r") as f:
        def visit(name: str, node: object) -> None:
            if isinstance(node, h5py.Dataset):
                out[name] = node[()]
            for key, value in node.attrs.items():  # type: ignore[attr-defined]
                out[f"{name}/@{key}"] = value
        f.visititems(visit)
        for key, value in f.attrs.items():
            out[f"/@{key}"] = value
    return out


def assert_same_file(a: Path, b: Path) -> None:
    ca, cb = _contents(a), _contents(b)
    assert ca.keys() == cb.keys()
    for key, value in ca.items():
        np.testing.assert_array_equal(value, cb[key], err_msg=key)


def test_spec_names_factors_and_draws(inputs):
    variants = read_spec(inputs / "spec.toml", n_modes=12)
    assert variants.names == ("soft-2", "heavy-1", "heavy-2", "mc-0", "mc-1", "mc-2", "mc-3",
                              "mc-4")
    soft = variants.items[0]
    assert soft.stiffness[1] == 0.7 and np.all(np.delete(soft.stiffness, 1) == 1)
    assert np.all(soft.mass == 1)
    np.testing.assert_array_equal(variants.items[2].mass[[0, 2]], [0.8, 0.8])
    # Draw k comes from its own generator: stiffness for every mode, then mass for 1 and 2.
    for k, v in enumerate(variants.items[3:]):
        rng = draw_generator(7, k)
        np.testing.assert_array_equal(v.stiffness, rng.uniform(0.7, 1.4, 12))
        np.testing.assert_array_equal(v.mass[:2], np.exp(0.1 * rng.standard_normal(2)))
        assert np.all(v.mass[2:] == 1)
    # More draws leave the first ones alone: a draw depends on its index only.
    (inputs / "more.toml").write_text(SPEC.replace("count = 5", "count = 11"), encoding="utf-8")
    more = read_spec(inputs / "more.toml", n_modes=12)
    assert more.names[3:5] == ("mc-00", "mc-01")
    for a, b in zip(variants.items[3:], more.items[3:8], strict=True):
        np.testing.assert_array_equal(a.stiffness, b.stiffness)
        np.testing.assert_array_equal(a.mass, b.mass)


@pytest.mark.parametrize("text, problem", [
    ("[[variant]]\nname = 'a'\nstiffness = { 13 = 1.1 }", "mode 13; the component has 12"),
    ("[[variant]]\nname = 'a/b'", "variant name"),
    ("[[variant]]\nname = 'a'\nmass = { 1 = -1.0 }", "factor > 0"),
    ("[[monte_carlo]]\nname = 'm'\ncount = 2\nseed = 1", "draws nothing"),
    ("[[variant]]\nname = 'a'\n[[variant]]\nname = 'a'", "more than once"),
    ("[[oops]]", "unknown key(s) oops"),
    ("nonsense = [", "is not a TOML spec"),
])
def test_bad_specs_name_the_entry(inputs, tmp_path, text, problem):
    (tmp_path / "bad.toml").write_text(text, encoding="utf-8")
    status, _out, err = run(["sweep", inputs / "cla.h5", tmp_path / "bad.toml", "-o",
                            tmp_path / "s.h5", "--method", "conversion", "--workers", "0"])
    assert status == 2 and problem in err and "bad.toml" in err, err
    assert not (tmp_path / "s.h5").exists() and not parts_folder(tmp_path / "s.h5").exists()


def test_scaled_mode_keeps_the_residual_mass_and_scales_the_frequency():
    cb = _cb(1.0)
    n_i = cb.n_modes
    s, f = np.linspace(0.6, 1.5, n_i), np.linspace(1.4, 0.7, n_i)
    changed = scaled_component(cb, s, f)
    q, b = slice(0, n_i), slice(n_i, None)
    np.testing.assert_allclose(changed.M[q, q], np.eye(n_i), atol=1e-12)
    np.testing.assert_allclose(changed.omega, cb.omega * np.sqrt(s / f), rtol=1e-12)
    residual = cb.M[b, b] - cb.M[q, b].T @ cb.M[q, b]
    np.testing.assert_allclose(changed.M[b, b] - changed.M[q, b].T @ changed.M[q, b], residual,
                               atol=1e-12 * np.abs(cb.M).max())
    # Each mode's effective mass (its share of the rigid boundary mass) scales by f.
    effective = np.einsum("ib,ib->i", cb.M[q, b], cb.M[q, b])
    np.testing.assert_allclose(np.einsum("ib,ib->i", changed.M[q, b], changed.M[q, b]),
                               f * effective, rtol=1e-12)
    # The recovered shape of a mode is the mass-normalised shape: divided by sqrt(f).
    np.testing.assert_allclose(changed.recovery["dtm"].matrix[:, q],
                               cb.recovery["dtm"].matrix[:, q] / np.sqrt(f), rtol=1e-12)
    assert la.eigvalsh(changed.M).min() > -1e-12 * np.abs(changed.M).max()


def test_a_scaled_component_carries_its_own_boundary_forces():
    """A mass factor changes M_bq and M_bb: the variant's ifl is formed from them (the old
    one mapped would recover the forces of the original masses, which the model check
    refuses), and ifl_net keeps its reference point."""
    from recla.cms.component import check_craig_bampton
    from recla.cms.interface import boundary_force_recovery, with_fe_interface

    fe = beam.component_fe(1.0)
    cb = with_fe_interface(craig_bampton(fe.M, fe.K, fe.boundary, outputs=fe.outputs), fe)
    n_i = cb.n_modes
    changed = scaled_component(cb, np.linspace(0.6, 1.5, n_i), np.linspace(1.4, 0.7, n_i))
    check_craig_bampton(changed, "changed")
    expected = boundary_force_recovery(changed)
    for q in ("a", "d"):
        np.testing.assert_array_equal(changed.recovery["ifl"].terms[q], expected.terms[q])
    if "ifl_net" in cb.recovery:
        same = scaled_component(cb, np.ones(n_i), np.ones(n_i))
        np.testing.assert_allclose(same.recovery["ifl_net"].terms["a"],
                                   cb.recovery["ifl_net"].terms["a"], rtol=1e-10, atol=1e-12)


def test_peaks_equal_a_single_reanalysis_of_each_variant(inputs, tmp_path):
    status, out, err = run(["sweep", inputs / "cla.h5", inputs / "beams", "-o",
                            tmp_path / "s.h5", "--method", "conversion", "--workers", "0"])
    assert status == 0 and err == "", err
    assert "3 variants (0 resumed), 3 ok, 0 failed" in out
    assert not parts_folder(tmp_path / "s.h5").exists()
    with h5py.File(tmp_path / "s.h5", "r") as f:
        assert sorted(f["variants"]) == ["soft-0.8", "stiff-1.5", "stiff-2"]
        for name in f["variants"]:
            status, _, err = run(["reanalyze", inputs / "cla.h5", inputs / "beams" /
                                  f"{name}.h5", "-o", tmp_path / "r.h5", "--method",
                                  "conversion"])
            assert status == 0, err
            with h5py.File(tmp_path / "r.h5", "r") as r:
                assert f[f"variants/{name}"].attrs["trust"] == r["trust"].attrs["verdict"]
                assert f[f"variants/{name}"].attrs["trust_estimate"] == pytest.approx(
                    r["trust"].attrs["estimate"], rel=1e-10)
            groups = 0
            for case, response in read_responses(tmp_path / "r.h5").items():
                histories = {"recovery/atm": response.recovered["atm"],
                             "recovery/dtm": response.recovered["dtm"],
                             "outputs/a": response.outputs.a, "component/d": response.component.d}
                for group, y in histories.items():
                    node = f[f"variants/{name}/peaks/{case}/{group}"]
                    top, t_top, bottom, t_bottom = extremes(response.time, y)
                    scale = np.abs(y).max()
                    np.testing.assert_allclose(node["max"][()], top, rtol=1e-12,
                                               atol=1e-12 * scale)
                    np.testing.assert_allclose(node["min"][()], bottom, rtol=1e-12,
                                               atol=1e-12 * scale)
                    np.testing.assert_array_equal(node["t_max"][()], t_top)
                    np.testing.assert_array_equal(node["t_min"][()], t_bottom)
                    groups += 1
            assert groups == 4
        # The envelope is the largest maximum (smallest minimum) of the variants, row by row.
        env = f["envelope/lateral/recovery/atm"]
        tops = np.vstack([f[f"variants/{n}/peaks/lateral/recovery/atm/max"][()]
                          for n in sorted(f["variants"])])
        np.testing.assert_array_equal(env["max"][()], tops.max(axis=0))
        winners = [sorted(f["variants"])[k] for k in tops.argmax(axis=0)]
        assert list(env["variant_max"].asstr()[()]) == winners
        assert next(iter(env["labels"].asstr()[()])) == "point 1 ux"


def test_a_failing_variant_is_recorded_and_the_sweep_goes_on(inputs, tmp_path):
    folder = tmp_path / "beams"
    folder.mkdir()
    for name in ("stiff-1.5", "stiff-2"):
        (folder / f"{name}.h5").write_bytes((inputs / "beams" / f"{name}.h5").read_bytes())
    write_component(folder / "few-modes.h5", _cb(1.2, n_modes=4))
    (folder / "broken.h5").write_bytes(b"not HDF5")
    status, out, err = run(["sweep", inputs / "cla.h5", folder, "-o", tmp_path / "s.h5",
                            "--method", "conversion", "--workers", "0"])
    assert status == 0, err
    assert "4 variants (0 resumed), 2 ok, 2 failed" in out
    assert "failed: few-modes: changed /@n_modes: is 4 but the package's component has 12" in out
    assert "failed: broken: " in out and "not a readable HDF5 file" in out
    with h5py.File(tmp_path / "s.h5", "r") as f:
        assert f.attrs["n_failed"] == 2
        bad = f["variants/few-modes"]
        assert bad.attrs["status"] == "failed" and "n_modes" in bad.attrs["error"]
        assert "peaks" not in bad
        assert f["variants/stiff-2"].attrs["status"] == "ok"
        env = f["envelope/lateral/recovery/dtm/max"][()]
        ok = np.vstack([f[f"variants/{n}/peaks/lateral/recovery/dtm/max"][()]
                        for n in ("stiff-1.5", "stiff-2")])
        np.testing.assert_array_equal(env, ok.max(axis=0))


def test_an_interrupted_sweep_resumes_to_the_same_file(inputs, tmp_path, monkeypatch):
    args = [inputs / "cla.h5", inputs / "spec.toml", "--method", "conversion", "--workers",
            "0"]
    status, _, err = run(["sweep", *args, "-o", tmp_path / "whole.h5"])
    assert status == 0, err
    monkeypatch.setenv(STOP_AFTER, "3")
    status, _, err = run(["sweep", *args, "-o", tmp_path / "resumed.h5"])
    assert status == 130 and "interrupted" in err and "resume" in err
    folder = parts_folder(tmp_path / "resumed.h5")
    assert not (tmp_path / "resumed.h5").exists()
    assert sorted(p.name for p in folder.iterdir()) == [
        "heavy-1.h5", "heavy-2.h5", "soft-2.h5", "sweep.json"]
    # A changed argument or input is refused, and the recorded variants stay.
    status, _, err = run(["sweep", *args[:3], "projection", "--workers", "0", "-o",
                          tmp_path / "resumed.h5"])
    assert status == 2 and "method differ" in err and str(folder) in err
    (tmp_path / "other.toml").write_text(SPEC.replace("seed = 7", "seed = 8"), encoding="utf-8")
    status, _, err = run(["sweep", args[0], tmp_path / "other.toml", *args[2:], "-o",
                          tmp_path / "resumed.h5"])
    assert status == 2 and "variants_sha256 differ" in err
    assert len(list(folder.glob("*.h5"))) == 3
    monkeypatch.delenv(STOP_AFTER)
    status, out, err = run(["sweep", *args, "-o", tmp_path / "resumed.h5"])
    assert status == 0, err
    assert "8 variants (3 resumed)" in out
    assert not folder.exists()
    assert_same_file(tmp_path / "whole.h5", tmp_path / "resumed.h5")


def test_progress_tells_the_variants_computed_then_all_of_them_assembled(inputs, tmp_path,
                                                                        monkeypatch):
    heard: list[tuple[str, int, int, int]] = []

    def progress(total: int, done: int, phase: str):
        heard.append((phase, total, done, 0))

        def tell(n: int) -> None:
            phase_, total_, done_, told = heard[-1]
            heard[-1] = (phase_, total_, done_, told + n)
        return tell

    options, output = SweepOptions(method="conversion"), tmp_path / "s.h5"
    monkeypatch.setenv(STOP_AFTER, "3")
    with pytest.raises(KeyboardInterrupt):
        run_sweep(inputs / "cla.h5", inputs / "spec.toml", output, options, workers=0,
                  progress=progress)
    assert heard == [("computing", 8, 0, 3)]  # interrupted before any assembly
    monkeypatch.delenv(STOP_AFTER)
    heard.clear()
    run_sweep(inputs / "cla.h5", inputs / "spec.toml", output, options, workers=0,
              progress=progress)
    assert heard == [("computing", 8, 3, 5), ("assembling", 8, 0, 8)]


def test_a_tampered_part_file_is_refused_naming_it(inputs, tmp_path, monkeypatch):
    args = [inputs / "cla.h5", inputs / "spec.toml", "--method", "conversion", "--workers",
            "0", "-o", tmp_path / "s.h5"]
    monkeypatch.setenv(STOP_AFTER, "2")
    status, _, err = run(["sweep", *args])
    assert status == 130, err
    monkeypatch.delenv(STOP_AFTER)
    folder = parts_folder(tmp_path / "s.h5")
    part = sorted(folder.glob("*.h5"))[0]
    listed = '{"status": "ok", "peaks": [["lateral", "recovery/atm", 3]]}'
    rows = {f"variant/peaks/lateral/recovery/atm/{k}": np.zeros(3)
            for k in ("max", "min", "t_max", "t_min")}
    faults = [
        (listed, {}, "ok"),  # the variant's group missing
        (listed, {"variant/factors/mass": np.ones(3)}, "ok"),  # its peaks missing
        (listed, {**rows, "variant/peaks/lateral/recovery/atm/min": np.zeros(2)}, "ok"),
        (listed, {**rows, "variant/peaks/lateral/recovery/atm/max": np.array([b"t"] * 3)},
         "ok"),  # not float64
        (listed, rows, "failed"),  # the group is another variant's
        ('{"status": "ok", "peaks": 5}', rows, "ok"),
        ("[1]", rows, "ok"),
        ("not json", rows, "ok"),
    ]
    for meta, arrays, group_status in faults:
        with h5py.File(part, "w") as f:
            f.attrs["meta"] = meta
            for path, data in arrays.items():
                f.create_dataset(path, data=data)
            if "variant" in f:
                f["variant"].attrs["status"] = group_status
        status, out, err = run(["sweep", *args])
        assert status == 2 and out == "" and len(err.strip().splitlines()) == 1, err
        assert str(part) in err and "not a readable part file" in err, err
        assert "Traceback" not in err and not (tmp_path / "s.h5").exists()
    part.write_bytes(b"not an HDF5 file")
    status, _, err = run(["sweep", *args])
    assert status == 2 and str(part) in err and "remove it" in err
    part.unlink()
    status, out, err = run(["sweep", *args])
    assert status == 0 and "(1 resumed)" in out, err


def test_a_part_that_cannot_be_built_records_the_variant_as_failed(tmp_path, monkeypatch):
    """What a worker returns when HDF5 refuses a variant's part: the variant, failed with
    the error, in a part that reads back; the other variants are unaffected."""
    import recla.sweep.parts as parts
    import recla.sweep.run as run

    variant = Variant(name="v", stiffness=np.ones(2), mass=np.ones(2))
    built = parts.part_image

    def refuse_ok(variant: Variant, outcome: Outcome, writer: object = None) -> bytes:
        if outcome.status == "ok":
            raise OSError("no space left on device")
        return built(variant, outcome)

    monkeypatch.setattr(run, "part_image", refuse_ok)
    ok = Outcome(name="v", status="ok", trust="good", trust_estimate=0.01)
    done = finished(variant, ok)
    assert done.outcome.status == "failed" and done.peaks == {}
    assert done.outcome.error == "OSError: no space left on device"
    meta, peaks = read_part(write_part(tmp_path, "v", done.part))
    assert meta["status"] == "failed" and meta["error"] == done.outcome.error and peaks == {}
    with h5py.File(part_file(tmp_path, "v")) as f:
        assert dict(f["variant"].attrs) == {"status": "failed", "error": done.outcome.error}
        np.testing.assert_array_equal(f["variant/factors/stiffness"], np.ones(2))


@pytest.fixture(scope="module")
def cluster_client():
    """One LocalCluster of two single-threaded worker processes for the module."""
    distributed = pytest.importorskip("distributed")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           host="127.0.0.1", dashboard_address=None,
                                           silence_logs=40)
    with cluster, distributed.Client(cluster) as client:
        yield client


def test_a_cluster_gives_the_in_process_file_whatever_the_batches(inputs, tmp_path,
                                                                   cluster_client):
    options = SweepOptions(method="conversion")
    reference = run_sweep(inputs / "cla.h5", inputs / "spec.toml", tmp_path / "here.h5",
                          options, workers=0)
    assert reference.workers == 0 and not reference.failed
    for size in (1, 3, None):
        summary = run_sweep(inputs / "cla.h5", inputs / "spec.toml", tmp_path / f"{size}.h5",
                            options, client=cluster_client, batch_size=size)
        assert summary.workers == 2 and summary.n_variants == 8
        assert_same_file(tmp_path / "here.h5", tmp_path / f"{size}.h5")


@pytest.mark.parametrize("count", [0, 1, 7, 200, 10_000])
@pytest.mark.parametrize("workers", [1, 2, 8])
def test_guided_batches_cover_the_tasks_in_order_and_shrink_to_single_variants(count, workers):
    tasks = list(range(count))
    parts = batches(tasks, workers)  # type: ignore[arg-type]
    assert [t for part in parts for t in part] == tasks
    sizes = [len(part) for part in parts]
    assert all(1 <= s <= BATCH_MOST for s in sizes)
    assert sizes == sorted(sizes, reverse=True)
    # Each batch is at most its share of what was left when it went out: the last
    # BATCH_SHARE * workers variants or so go one by one, so the workers end together.
    left = count
    for s in sizes:
        assert s <= max(1, -(-left // (BATCH_SHARE * workers)))
        left -= s
    singles = BATCH_SHARE * workers - 1
    if count >= singles:
        assert sizes[len(sizes) - singles:] == [1] * singles
    if count >= 2 * BATCH_MOST * BATCH_SHARE * workers:
        assert sizes[0] == BATCH_MOST
    assert [len(p) for p in batches(tasks, workers, size=3)] == \
        [3] * (count // 3) + ([count % 3] if count % 3 else [])  # type: ignore[arg-type]


def test_every_worker_warms_up_before_the_clock_starts(inputs, cluster_client):
    """Each worker computes one variant and drops it before the first batch: its imports and
    numba's kernels are start-up, not a variant's time; and only the tasks are recorded."""
    distributed = pytest.importorskip("distributed")
    package = read_package(inputs / "cla.h5")
    variants = read_variants(inputs / "spec.toml", package.component.n_modes)
    tasks = [(v, None) for v in variants.items]
    recorded: list[str] = []
    with distributed.get_task_stream(client=cluster_client) as stream:
        used, _, _ = compute(package, tasks, SweepOptions(method="conversion"),
                             lambda done: recorded.append(done.outcome.name),
                             client=cluster_client, workers=0, batch_size=2)
    assert used == 2 and sorted(recorded) == sorted(variants.names)
    def name(key):
        return key if isinstance(key, str) else key[0]

    workers = {name(e["key"]): e["worker"] for e in stream.data}
    assert len({w for k, w in workers.items() if k.startswith("warm_up")}) == 2
    # The order on the scheduler's own clock: the task stream's start times are each
    # worker's clock shifted by its latest estimate of the scheduler's, which moves by tens
    # of milliseconds between heartbeats on a loaded machine.
    log = cluster_client.run_on_scheduler(lambda dask_scheduler: [
        (t.key, t.finish, t.timestamp) for t in dask_scheduler.transition_log])
    ours = [(name(key), finish, at) for key, finish, at in log if name(key) in workers]
    warmed = max(at for key, finish, at in ours
                 if key.startswith("warm_up") and finish == "memory")
    batches = [at for key, _, at in ours if key.startswith("batch_parts")]
    assert batches and min(batches) > warmed


def test_histories_only_on_request(inputs, tmp_path):
    options = SweepOptions(method="projection", histories=True)
    run_sweep(inputs / "cla.h5", inputs / "beams", tmp_path / "h.h5", options, workers=0)
    run_sweep(inputs / "cla.h5", inputs / "beams", tmp_path / "p.h5",
              options.with_(histories=False), workers=0)
    status, _, err = run(["reanalyze", inputs / "cla.h5", inputs / "beams" / "stiff-2.h5",
                          "-o", tmp_path / "r.h5", "--method", "projection"])
    assert status == 0, err
    reference = read_responses(tmp_path / "r.h5")["lateral"].recovered["atm"]
    with h5py.File(tmp_path / "h.h5", "r") as f, h5py.File(tmp_path / "p.h5", "r") as g:
        y = f["variants/stiff-2/responses/lateral/recovery/atm"][()]
        np.testing.assert_allclose(y, reference, rtol=1e-12, atol=1e-12 * np.abs(reference).max())
        assert bool(f.attrs["histories"]) and "responses" not in g["variants/stiff-2"]


def test_local_workers_run_with_one_blas_thread_and_recla_s_allocator_settings(monkeypatch):
    """The environment the sweep's own LocalCluster gives its workers: one BLAS thread, and
    glibc thresholds that keep a variant's temporaries on the heap instead of dask's
    MALLOC_TRIM_THRESHOLD_ (which made a variant 2.2 times slower), even after an earlier
    cluster's nanny copied it into this process's environment, which is given back; and
    without dask's statistical profiler (10 % of a variant's time in a worker), its periodic
    monitors made rare (cluster.CLUSTER_CONFIG)."""
    import os

    from recla.sweep.cluster import BLAS_ENVIRONMENT, MALLOC_ENVIRONMENT, dask_client

    def environment() -> dict[str, str | None]:
        return {name: os.environ.get(name) for name in (*BLAS_ENVIRONMENT, *MALLOC_ENVIRONMENT)}

    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "65536")  # as an earlier nanny leaves it
    monkeypatch.delenv("MALLOC_MMAP_THRESHOLD_", raising=False)
    with dask_client(1, None, None) as (client, n_workers):
        (seen,) = client.run(environment).values()
        (worker,) = client.run(lambda dask_worker: {
            name: c.callback_time for name, c in dask_worker.periodic_callbacks.items()}).values()
        scheduler = client.run_on_scheduler(lambda dask_scheduler: {
            name: c.callback_time for name, c in dask_scheduler.periodic_callbacks.items()})
    assert "profile" not in worker  # dask's stack sampler, for a dashboard not served
    assert worker["tick"] == scheduler["tick"] == 1000  # ms; dask's default is 20
    assert worker["monitor"] == scheduler["monitor"] == 10_000  # 500
    assert worker["memory_monitor"] == 1000  # 100
    assert os.environ["MALLOC_TRIM_THRESHOLD_"] == "65536"  # this process's is given back
    assert "MALLOC_MMAP_THRESHOLD_" not in os.environ
    assert n_workers == 1
    assert seen == {**BLAS_ENVIRONMENT, **MALLOC_ENVIRONMENT}
    assert int(seen["MALLOC_TRIM_THRESHOLD_"] or 0) > int(seen["MALLOC_MMAP_THRESHOLD_"] or 0)


def test_a_batch_runs_on_one_blas_thread_and_gives_the_pools_back(inputs, monkeypatch):
    """Wherever a batch runs (a joined cluster's worker has no recla environment), its
    variants see one thread in every BLAS pool, and the pools are as they were after it;
    the process's thread-pool controller is built once, not at every task."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from recla.sweep import variant as module

    package = read_package(inputs / "cla.h5")
    variants = read_variants(inputs / "spec.toml", package.component.n_modes)
    seen: list[set[int]] = []
    monkeypatch.setattr(module, "run_variant", lambda *args: seen.append(
        {pool["num_threads"] for pool in threadpoolctl.threadpool_info()
         if pool["user_api"] == "blas"}))
    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        before = {pool["num_threads"] for pool in threadpoolctl.threadpool_info()
                  if pool["user_api"] == "blas"}
        for _ in range(2):
            module.run_batch(package, tuple((v, None) for v in variants.items[:2]),
                             SweepOptions(method="conversion"))
        after = {pool["num_threads"] for pool in threadpoolctl.threadpool_info()
                 if pool["user_api"] == "blas"}
    assert before == after == {2}
    assert seen == [{1}] * 4
    assert module.thread_pools() is module.thread_pools()
