"""``recla peaks`` and ``recla report``: the tables against the files, and the page in a real
browser (headless Chromium through playwright).

The files are the beam demonstration's flow at a coarse time step. The browser test needs
Debian's chromium (``make test`` installs it as root) and playwright (the test extra); it
skips only when one is missing *and* ``RECLA_ALLOW_NO_BROWSER=1`` says that is allowed, and
fails otherwise. Its screenshot is kept in the test's tmp dir, and copied into
``$RECLA_ARTIFACTS`` when that is set.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import h5py
import numpy as np
import pytest

from recla.cli.main import main
from recla.demos import beam
from recla.demos.beam_report import write_inputs
from recla.io.models import write_main
from recla.io.results import read_responses
from recla.report.loads import read_csv
from recla.results.compare import response_groups
from recla.results.srs import default_frequencies, shock_response_spectra

DT = 1e-2


def recla(argv: Sequence[str | Path]) -> tuple[int, str, str]:
    """``recla ARGV`` in this process: exit status, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in argv])
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="session")
def beam_flow(tmp_path_factory) -> Path:
    """reduce (with /xyz: ifl and ifl_net) -> cla 5 + 8 -> conversion and projection
    results, and the full re-run CLA of the changed beam."""
    d = tmp_path_factory.mktemp("beam_flow")
    write_inputs(d)
    write_main(d / "beam_b.h5", beam.main_structure(dt=DT))
    steps = [
        ["reduce", d / "beam_a.fe.h5", "-o", d / "sc.h5"],
        ["reduce", d / "beam_a_stiff.fe.h5", "-o", d / "sc_stiff.h5"],
        ["cla", d / "beam_b.h5", d / "sc.h5", "-o", d / "cla13.h5", "--modes", "13"],
        ["cla", d / "beam_b.h5", d / "sc_stiff.h5", "-o", d / "rerun.h5"],
        ["reanalyze", d / "cla13.h5", d / "sc_stiff.h5", "-o", d / "conv.h5", "--method",
         "conversion"],
        ["reanalyze", d / "cla13.h5", d / "sc_stiff.h5", "-o", d / "proj.h5", "--method",
         "projection", "--no-trust"],
    ]
    for step in steps:
        status, _, err = recla(step)
        assert status == 0, err
    return d


@pytest.fixture(scope="session")
def beam_report(beam_flow) -> Path:
    """``recla report conv.h5 --reference rerun.h5 --reference proj.h5 -o report``."""
    out = beam_flow / "report"
    status, stdout, err = recla(["report", beam_flow / "conv.h5", "--reference",
                                 beam_flow / "rerun.h5", "--reference", beam_flow / "proj.h5",
                                 "-o", out, "--worst", "2", "--srs-rows", "1"])
    assert status == 0, err
    assert "index.html" in stdout
    return out


def test_peaks_csv_holds_every_rows_extremes_with_labels(beam_flow, tmp_path):
    out = tmp_path / "peaks.csv"
    status, _, err = recla(["peaks", beam_flow / "conv.h5", "-o", out])
    assert status == 0, err
    rows = read_csv(out)
    response = read_responses(beam_flow / "conv.h5")["lateral"]
    groups = response_groups(response)
    assert len(rows) == sum(y.shape[0] for y in groups.values())
    assert list(rows[0]) == ["case", "group", "row", "label", "max", "t_max", "min", "t_min"]
    for row in rows:
        y = groups[row["group"]][int(row["row"])]
        k_max, k_min = int(np.argmax(y)), int(np.argmin(y))
        assert float(row["max"]) == y[k_max] and float(row["min"]) == y[k_min]
        assert float(row["t_max"]) == response.time[k_max]
        assert float(row["t_min"]) == response.time[k_min]
    labels = {(r["group"], r["row"]): r["label"] for r in rows}
    assert labels[("recovery/dtm", "0")] == "point 1 ux"
    assert labels[("recovery/ifl", "4")] == "dof 24 R2"
    assert labels[("recovery/ifl_net", "4")] == "My about (0, 0, 0.45)"
    assert labels[("outputs/a", "0")] == "dof 20"
    assert '"My about (0, 0, 0.45)"' in out.read_text()  # a label with commas is quoted
    envelope = read_csv(tmp_path / "envelope.csv")
    assert list(envelope[0]) == ["group", "row", "label", "max", "case_max", "min", "case_min"]
    assert {r["case_max"] for r in envelope} == {"lateral"}
    assert len(envelope) == len(rows)
    assert "lateral      recovery/dtm" in recla(["peaks", beam_flow / "conv.h5"])[1]


def test_compare_csv_is_rptpct_against_each_reference(beam_flow, beam_report):
    rows = read_csv(beam_report / "compare.csv")
    assert {r["reference"] for r in rows} == {str(beam_flow / "rerun.h5"),
                                               str(beam_flow / "proj.h5")}
    result = response_groups(read_responses(beam_flow / "conv.h5")["lateral"])
    rerun = response_groups(read_responses(beam_flow / "rerun.h5")["lateral"])
    mine = [r for r in rows if r["reference"].endswith("rerun.h5")]
    assert len(mine) == sum(y.shape[0] for y in result.values())
    checked = 0
    for row in mine:
        a = np.max(np.abs(result[row["group"]][int(row["row"])]))
        b = np.max(np.abs(rerun[row["group"]][int(row["row"])]))
        assert float(row["peak"]) == a and float(row["reference_peak"]) == b
        top = max(np.max(np.abs(y)) for y in [rerun[row["group"]]])
        if b < 1e-6 * top:
            assert row["pct_diff"] == ""
        else:
            assert float(row["pct_diff"]) == pytest.approx(100 * (a - b) / b, rel=1e-12)
            checked += 1
    assert checked > 20
    # the net moment about the beam's axis is zero: it has no percent difference
    (mz,) = [r for r in mine if r["group"] == "recovery/ifl_net" and r["row"] == "5"]
    assert mz["pct_diff"] == "" and mz["label"] == "Mz about (0, 0, 0.45)"


def test_srs_csv_holds_the_spectra_of_the_acceleration_rows(beam_flow, beam_report):
    rows = read_csv(beam_report / "srs.csv")
    assert {r["group"] for r in rows} == {"outputs/a", "recovery/atm"}  # never component/a
    response = read_responses(beam_flow / "conv.h5")["lateral"]
    freq = default_frequencies(1 / DT, 1.0)
    assert freq[0] == 2.0 and freq[-1] == pytest.approx(20.0)  # sr / 5 of the coarse step
    n_rows = response.outputs.a.shape[0] + response.recovered["atm"].shape[0]
    assert len(rows) == n_rows * 3 * freq.size
    tip = [r for r in rows if r["group"] == "recovery/atm" and r["row"] == "0"]
    srs = shock_response_spectra(response.time, response.recovered["atm"][:1], freq)
    for q, Q in enumerate((10.0, 25.0, 50.0)):
        values = [float(r["srs"]) for r in tip if float(r["Q"]) == Q]
        np.testing.assert_allclose(values, srs[q, 0], rtol=1e-12)
    assert {r["label"] for r in tip} == {"point 1 ux"}


def test_report_page_names_the_inputs_and_flags_filtered_rows(beam_flow, beam_report):
    page = (beam_report / "index.html").read_text()
    with h5py.File(beam_flow / "conv.h5") as f:
        assert f.attrs["package_sha256"] in page and f.attrs["changed_sha256"] in page
    assert "conversion" in page and "trust verdict" in page
    assert "⚑" in page and 'class="filtered"' in page
    assert "http://" not in page and "https://" not in page and "<script" not in page
    assert 'loading="lazy"' not in page
    pictures = sorted(p.name for p in (beam_report / "figures").iterdir())
    assert len(pictures) == 2 + 2 * 2 + 2  # pct per reference, worst rows, spectra
    for name in pictures:
        assert f'src="figures/{name}"' in page


def test_a_failed_report_leaves_no_folder_and_the_old_one_intact(beam_flow, tmp_path):
    out = tmp_path / "report"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    status, stdout, err = recla(["report", beam_flow / "conv.h5", "--reference",
                                 tmp_path / "missing.h5", "-o", out])
    assert status == 2 and stdout == ""
    assert err == f"recla report: error: {tmp_path / 'missing.h5'}: no such file\n"
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]
    status, _, err = recla(["report", beam_flow / "conv.h5", "--srs-band", "5", "80", "-o",
                            tmp_path / "r2"])
    assert status == 2 and "--srs-band" in err and "Nyquist" in err
    assert not (tmp_path / "r2").exists()
    status, _, err = recla(["report", beam_flow / "conv.h5", "--worst", "-1", "-o",
                            tmp_path / "r3"])
    assert (status, err) == (2, "recla report: error: --worst: is -1; expected 0 or more "
                                f"({beam_flow / 'conv.h5'})\n")


# --------------------------------------------------------------------------- the browser

BROWSER_ARGS = ["--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update",
                "--disable-sync", "--no-sandbox"]
"""Playwright adds --headless and a fresh profile; these keep chromium off the network."""

IMAGES = """() => Array.from(document.images).map(i => ({
    src: i.getAttribute('src'), complete: i.complete, width: i.naturalWidth}))"""


def _unavailable(reason: str) -> None:
    if os.environ.get("RECLA_ALLOW_NO_BROWSER") == "1":
        pytest.skip(reason + " (allowed by RECLA_ALLOW_NO_BROWSER=1)")
    pytest.fail(reason + ": `make test` installs both (RECLA_ALLOW_NO_BROWSER=1 allows a skip)")


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Headless chromium (``$CHROMIUM``, else the one on PATH) driven by playwright."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _unavailable("playwright is not installed")
    executable = os.environ.get("CHROMIUM") or shutil.which("chromium")
    if not executable or not Path(executable).exists():
        _unavailable("no chromium on PATH")
    with sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=executable, headless=True,
                                     args=BROWSER_ARGS, timeout=60_000)
        yield chromium
        chromium.close()


def inspect(browser: Any, index: Path, screenshot: Path) -> dict[str, Any]:
    """Load ``index`` from file://; its images, tables, console and page errors, failed and
    non-local requests, and a full-page screenshot."""
    context = browser.new_context(viewport={"width": 1200, "height": 900})
    external: list[str] = []

    def local_only(route: Any) -> None:
        if route.request.url.startswith(("file:", "data:")):
            route.continue_()
        else:
            external.append(route.request.url)
            route.abort()

    context.route("**/*", local_only)
    page = context.new_page()
    console: list[str] = []
    errors: list[str] = []
    failed: list[str] = []
    page.on("console", lambda m: console.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("requestfailed", lambda r: failed.append(r.url))
    page.goto(index.resolve().as_uri(), wait_until="load", timeout=30_000)
    found = dict(
        images=page.evaluate(IMAGES),
        tables=page.evaluate("() => Array.from(document.tables || "
                             "document.querySelectorAll('table')).map(t => t.id)"),
        console=console, errors=errors, failed=failed, external=external,
        title=page.title(),
    )
    page.screenshot(path=str(screenshot), full_page=True)
    context.close()
    return found


def _problems(found: dict[str, Any]) -> list[str]:
    out = [f"image not loaded: {i['src']}" for i in found["images"]
           if not (i["complete"] and i["width"] > 0)]
    out += [f"console error: {m}" for m in found["console"]]
    out += [f"page error: {m}" for m in found["errors"]]
    out += [f"request failed: {m}" for m in found["failed"]]
    out += [f"external request: {m}" for m in found["external"]]
    return out


def test_report_renders_in_a_real_browser(browser, beam_report, tmp_path):
    shot = tmp_path / "report.png"
    found = inspect(browser, beam_report / "index.html", shot)
    assert _problems(found) == []
    figures = sorted((beam_report / "figures").iterdir())
    assert len(found["images"]) == len(figures) == 8
    assert all(i["width"] >= 600 for i in found["images"])
    tables = found["tables"]
    assert {"summary", "inputs", "peaks-lateral_recovery-ifl", "compare-0-lateral_recovery-atm",
            "compare-1-lateral_recovery-ifl-net"} <= set(tables)
    assert found["title"] == "Loads report: conv.h5"
    assert shot.stat().st_size > 100_000
    artifacts = os.environ.get("RECLA_ARTIFACTS")
    if artifacts:
        Path(artifacts).mkdir(parents=True, exist_ok=True)
        shutil.copy(shot, Path(artifacts) / "report_screenshot.png")


def test_the_browser_check_sees_a_missing_image(browser, beam_report, tmp_path):
    """The check can fail: a report with one figure removed is caught."""
    broken = tmp_path / "broken"
    shutil.copytree(beam_report, broken)
    victim = sorted((broken / "figures").iterdir())[0]
    victim.unlink()
    problems = _problems(inspect(browser, broken / "index.html", tmp_path / "shot.png"))
    assert f"image not loaded: figures/{victim.name}" in problems
    assert any(p.startswith("console error: Failed to load resource") for p in problems)
