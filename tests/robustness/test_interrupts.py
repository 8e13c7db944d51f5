"""SIGINT and SIGTERM in the middle of a write leave no partial file, temporaries included.

Real signals on real ``recla`` processes, at known moments: the writer's test hook
(``RECLA_TEST_HOOK``, :mod:`recla.io.atomic`) makes the process signal itself at a named point
of the write, or pause there until the test sends the signal from outside.
"""

from __future__ import annotations

import itertools
import os
import shutil
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from workspace import command_name, run, shared, snapshot

import recla
from recla.io.atomic import HOOK_POINTS
from recla.io.hdf5 import sha256

SOURCE = Path(recla.__file__).resolve().parents[1]

FILE_POINTS = [p for p in HOOK_POINTS if not p.startswith(("folder-", "together-"))]
"""The points every file write passes (``together-complete`` only a group of outputs)."""


def _default_signals() -> None:
    """In the child: SIGINT's default action (a shell's background job inherits it ignored,
    and Python then never raises KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture(autouse=True)
def _sigint_raises():
    """In this process, for the commands run in it: SIGINT raises KeyboardInterrupt even when
    the suite was started as a shell's background job (which inherits SIGINT ignored)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    return shared(tmp_path_factory)


@pytest.fixture
def d(files, tmp_path) -> Path:
    for name in ("cla.h5", "sc_stiff.h5"):
        shutil.copy(files[name], tmp_path / name)
    return tmp_path


def _env(hook: str | None) -> dict[str, str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(SOURCE), *filter(None, [os.environ.get("PYTHONPATH")])])}
    env.pop("RECLA_TEST_HOOK", None)
    if hook:
        env["RECLA_TEST_HOOK"] = hook
    return env


def _reanalyze(d: Path) -> list[str]:
    return [sys.executable, "-m", "recla", "reanalyze", str(d / "cla.h5"),
            str(d / "sc_stiff.h5"), "-o", str(d / "out.h5"), "--method", "conversion",
            "--no-trust"]


def _check_clean(d: Path, before: dict[str, str], done: subprocess.CompletedProcess[str],
                 signum: int, lines_before: int = 0) -> None:
    name = signal.Signals(signum).name
    assert done.returncode == 128 + signum, done.stderr
    assert done.stdout == ""
    lines = done.stderr.splitlines()[lines_before:]
    assert lines == [f"recla reanalyze: interrupted by {name}; no partial output is left"]
    assert snapshot(d) == before  # no output, no temporary, inputs unchanged


@pytest.mark.parametrize(("point", "signum"), [
    pytest.param(point, signum, id=f"{point}-{signum.name}")
    for point, signum in zip(FILE_POINTS, itertools.cycle([signal.SIGINT, signal.SIGTERM]))])
def test_a_signal_at_each_point_of_a_write_leaves_nothing(d, point, signum):
    """Each point of a file's write, SIGINT and SIGTERM in turn (both from outside below)."""
    before = snapshot(d)
    hook = f"{point}:{signal.Signals(signum).name}"
    done = subprocess.run(_reanalyze(d), capture_output=True, text=True, env=_env(hook),
                          timeout=120, preexec_fn=_default_signals)
    _check_clean(d, before, done, signum)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_from_outside_while_the_writer_waits(d, signum):
    """The writer pauses with its HDF5 temporary open and written; the test sees the
    temporary, sends the signal, and the temporary is gone."""
    before = snapshot(d)
    process = subprocess.Popen(_reanalyze(d), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env=_env("hdf5-written:pause"),
                               preexec_fn=_default_signals)
    try:
        assert process.stderr is not None
        line = process.stderr.readline()
        assert line == "recla: test hook: paused at hdf5-written\n"
        temporaries = [p for p in d.iterdir() if p.name.startswith(".out.h5.")]
        assert len(temporaries) == 1 and temporaries[0].stat().st_size > 0
        process.send_signal(signum)
        stdout, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    done = subprocess.CompletedProcess(process.args, process.returncode, stdout, line + stderr)
    _check_clean(d, before, done, signum, lines_before=1)


def test_an_interrupted_write_keeps_the_existing_output(d):
    (d / "out.h5").write_bytes(b"the previous result\n")
    before = snapshot(d)
    done = subprocess.run(_reanalyze(d), capture_output=True, text=True,
                          env=_env("complete:SIGTERM"), timeout=120)
    _check_clean(d, before, done, signal.SIGTERM)
    assert (d / "out.h5").read_bytes() == b"the previous result\n"


def test_the_uninterrupted_run_writes_the_output(d):
    """The control: without the hook the same command writes its result."""
    done = subprocess.run(_reanalyze(d), capture_output=True, text=True, env=_env(None),
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert (d / "out.h5").is_file()
    assert not [p for p in d.iterdir() if p.name.startswith(".")]


FOLDER_SCRIPT = textwrap.dedent("""
    import sys
    from pathlib import Path
    from recla.cli.main import Terminated, _sigterm_raises
    from recla.io.atomic import atomic_folder, write_text

    with _sigterm_raises():
        try:
            with atomic_folder(sys.argv[1]) as folder:
                write_text(Path(folder) / "a.txt", "new")
                write_text(Path(folder) / "b.txt", "new")
        except (KeyboardInterrupt, Terminated):
            sys.exit(3)
    sys.exit(0)
""")


@pytest.mark.parametrize("point", ["complete", "folder-complete"])
def test_an_interrupted_folder_leaves_nothing_and_keeps_the_old_one(tmp_path, point):
    """The folder writer (the demonstrations' outputs), under the CLI's SIGTERM handler."""
    out = tmp_path / "demo"
    out.mkdir()
    (out / "a.txt").write_text("old")
    before = snapshot(tmp_path)
    done = subprocess.run([sys.executable, "-c", FOLDER_SCRIPT, str(out)], capture_output=True,
                          text=True, env=_env(f"{point}:SIGTERM"), timeout=120)
    assert done.returncode == 3, done.stderr
    assert snapshot(tmp_path) == before
    assert sha256(out / "a.txt") == before["demo/a.txt"]


def test_a_signal_during_the_folder_swap_waits_until_it_is_whole(tmp_path):
    """Signals are held back while the old folder is swapped for the new one: the new
    folder is in place, whole, and nothing else is left."""
    out = tmp_path / "demo"
    out.mkdir()
    (out / "a.txt").write_text("old")
    done = subprocess.run([sys.executable, "-c", FOLDER_SCRIPT, str(out)], capture_output=True,
                          text=True, env=_env("folder-swap:SIGTERM"), timeout=120)
    assert done.returncode == 3, done.stderr  # the signal arrived, after the swap
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo"]
    assert {p.name: p.read_text() for p in out.iterdir()} == {"a.txt": "new", "b.txt": "new"}


# --------------------------------------------------------------------------- the newer commands


def _interrupted(folder: Path, argv: list[object], hook: str, monkeypatch,
                 process: bool = False) -> None:
    """Run ``recla argv`` stopped by ``hook`` (``POINT:SIGNAL``), in this process (the
    command's own handlers turn the signal into its exception, as in a real one) or, with
    ``process``, in a real one; hold it to the rule: the interrupt's one line and status,
    nothing on stdout, ``folder`` as it was (no output, no temporary, old outputs kept)."""
    before = snapshot(folder)
    signum = getattr(signal, hook.split(":")[1])
    if process:
        done = subprocess.run([sys.executable, "-m", "recla", *map(str, argv)],
                              capture_output=True, text=True, env=_env(hook), timeout=120,
                              preexec_fn=_default_signals)
        status, stdout, stderr = done.returncode, done.stdout, done.stderr
    else:
        monkeypatch.setenv("RECLA_TEST_HOOK", hook)
        outcome = run(argv)
        monkeypatch.delenv("RECLA_TEST_HOOK")
        status, stdout, stderr = outcome.status, outcome.stdout, outcome.stderr
    assert status == 128 + signum, stderr
    assert stdout == ""
    assert stderr.splitlines()[-1:] == [f"recla {command_name(argv)}: interrupted by "
                                        f"{signal.Signals(signum).name}; no partial output is "
                                        "left"], stderr
    assert snapshot(folder) == before


@pytest.fixture
def results(files, tmp_path) -> Path:
    for name in ("result.h5", "reference.h5"):
        shutil.copy(files[name], tmp_path / name)
    return tmp_path


@pytest.mark.parametrize("hook", ["folder-created:SIGTERM", "complete:SIGINT",
                                  "folder-complete:SIGTERM", "folder-swap:SIGINT"])
def test_an_interrupted_report_leaves_the_old_folder(results, hook, monkeypatch):
    """The report folder: at its creation, after its first file, whole but not in place,
    and as the old one is swapped out (signals held back: the new one is then in place)."""
    (results / "report").mkdir()
    (results / "report" / "index.html").write_text("the previous report")
    argv: list[object] = ["report", results / "result.h5", "--reference",
                          results / "reference.h5", "-o", results / "report", "--no-srs",
                          "--worst", "0"]
    if hook.startswith("folder-swap"):
        monkeypatch.setenv("RECLA_TEST_HOOK", hook)
        assert run(argv).status == 128 + signal.SIGINT
        assert sorted(p.name for p in results.iterdir()) == ["reference.h5", "report",
                                                             "result.h5"]
        assert (results / "report" / "index.html").read_text().startswith("<!DOCTYPE html>")
        assert (results / "report" / "peaks.csv").is_file()
        return
    _interrupted(results, argv, hook, monkeypatch)


@pytest.mark.parametrize(("hook", "process"), [("together-complete:SIGTERM", True),
                                               ("folder-complete:SIGINT", False),
                                               ("complete:SIGTERM", False),
                                               ("created:SIGINT", False)])
def test_an_interrupted_export_writes_neither_output(results, hook, process, monkeypatch):
    """--op4 and --csv are written together: interrupted at any point before the renames,
    neither the OUTPUT4 file nor the CSV folder is there, and the old OUTPUT4 file is kept
    (once in a real process)."""
    (results / "r.op4").write_bytes(b"the previous export\n")
    _interrupted(results, ["export", results / "result.h5", "--op4", results / "r.op4",
                           "--csv", results / "csv"], hook, monkeypatch, process)


def test_an_interrupted_peaks_writes_neither_table(results, monkeypatch):
    (results / "peaks.csv").write_text("the previous table\n")
    _interrupted(results, ["peaks", results / "result.h5", "-o", results / "peaks.csv"],
                 "together-complete:SIGINT", monkeypatch)


def test_an_interrupted_demo_nastran_leaves_the_old_folder(tmp_path, monkeypatch):
    """The real-model demonstration stopped as its folder is made, and as its first file is
    complete: nothing is left, and the previous demonstration's folder stays."""
    (tmp_path / "demo").mkdir()
    (tmp_path / "demo" / "summary.json").write_text("{}")
    for hook in ("folder-created:SIGTERM", "complete:SIGINT"):
        _interrupted(tmp_path, ["demo", "nastran", "--no-sweep", "-o", tmp_path / "demo"],
                     hook, monkeypatch)


@pytest.mark.parametrize("command", ["cb", "main"])
def test_an_interrupted_import_leaves_nothing(tmp_path, command, monkeypatch):
    from nastran_files import stage_nastran

    staged = stage_nastran(tmp_path)
    argv: list[object] = (
        ["import", "cb", staged["outboard.op4"], "--asm", staged["outboard.asm"], "-o",
         tmp_path / "ob.h5"] if command == "cb" else
        ["import", "main", tmp_path / "nas2cam", "--se", "101", "--loads", staged["toes.toml"],
         "-o", tmp_path / "ib.h5"])
    hook = "hdf5-written:SIGINT" if command == "cb" else "complete:SIGTERM"
    _interrupted(tmp_path, argv, hook, monkeypatch)
