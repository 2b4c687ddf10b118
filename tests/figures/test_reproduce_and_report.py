"""Every figure computes and plots in quick mode; CSVs; the HTML report in headless Chromium."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from granmix.figures import FIGURES, GROUPS, figure_by_name
from granmix.figures.base import curve_names

CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome")
                 if shutil.which(n)), None)


def test_fifteen_figures_in_paper_order_then_ours():
    assert [s.number for s in FIGURES] == list(range(1, 21))
    assert figure_by_name("4").name == "fig04_D_alpha"
    with pytest.raises(KeyError, match="unknown figure"):
        figure_by_name("fig99")


def test_every_figure_written_with_png_pdf_and_csv(quick_run):
    out = quick_run.out_dir
    assert [s.name for s in quick_run.figures] == [s.name for s in FIGURES]
    for spec in FIGURES:
        png, pdf = out / f"{spec.name}.png", out / f"{spec.name}.pdf"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
        assert pdf.read_bytes()[:5] == b"%PDF-"
        csvs = sorted((out / "data" / spec.name).glob("*.csv"))
        assert csvs, spec.name
    meta = json.loads((out / "timings.json").read_text())
    assert meta["quick"] is True and set(meta["timings_s"]) == set(GROUPS)


def test_csv_round_trips_the_curves(quick_run, quick_data):
    folder = quick_run.out_dir / "data" / "fig04_D_alpha"
    path = folder / "mu=4_second_Sonine.csv"
    lines = path.read_text().splitlines()
    assert lines[0] == "# mu=4, second Sonine"
    rows = list(csv.DictReader(lines[1:]))
    got = np.array([float(r["D_ratio"]) for r in rows])
    np.testing.assert_allclose(got, quick_data["alpha_dependence"]["mu=4, second Sonine:D_ratio"],
                               rtol=1e-15)
    n_curves = len(curve_names(quick_data["alpha_dependence"]))
    assert len(list(folder.glob("*.csv"))) == n_curves


def test_each_group_returns_arrays_only(quick_data):
    for group, data in quick_data.items():
        assert data, group
        for k, v in data.items():
            assert isinstance(v, np.ndarray), (group, k)


def test_dsmc_figures_carry_their_dsmc_points_and_run_length(quick_data):
    for group in ("self_diffusion", "tracer"):
        st = str(quick_data[group]["dsmc_status"])
        assert st.startswith("DSMC: ") and "particles" in st
        keys = [k for k in quick_data[group] if "DSMC:" in k]
        assert keys and all(np.all(np.isfinite(quick_data[group][k])) for k in keys)


def test_report_lists_all_figures_with_relative_links(quick_run):
    text = (quick_run.out_dir / "index.html").read_text()
    for spec in FIGURES:
        assert f"src='{spec.name}.png'" in text
    assert "file://" not in text and "http" not in text
    assert "Headline numbers" in text


_PROBE = """<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe id="f" src="index.html" style="width:1200px;height:900px"></iframe>
<script>
document.getElementById('f').addEventListener('load', function () {
  var doc = this.contentDocument, out = [];
  if (!doc) { document.getElementById('result').textContent = 'RESULTnullEND'; return; }
  var imgs = doc.getElementsByTagName('img');
  for (var i = 0; i < imgs.length; i++)
    out.push({src: imgs[i].getAttribute('src'), complete: imgs[i].complete,
              width: imgs[i].naturalWidth, height: imgs[i].naturalHeight});
  document.getElementById('result').textContent =
    'RESULT' + JSON.stringify({figures: doc.getElementsByTagName('figure').length,
                               images: out}) + 'END';
});
</script></body></html>"""


def _browser_images(folder: Path) -> dict:
    """Load folder/index.html from file:// in headless Chromium; report every <img>."""
    probe = folder / "_browser_probe.html"
    probe.write_text(_PROBE)
    try:
        proc = subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
             "--allow-file-access-from-files", "--virtual-time-budget=15000", "--dump-dom",
             probe.resolve().as_uri()], capture_output=True, text=True, timeout=120)
    finally:
        probe.unlink()
    text = proc.stdout
    start, end = text.find("RESULT"), text.find("END", text.find("RESULT"))
    assert start >= 0 and end > start, f"no result from chromium: {proc.stderr[-2000:]}"
    payload = text[start + 6:end].replace("&amp;", "&").replace("&quot;", '"')
    return json.loads(payload)


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed "
                    "(Debian: apt-get install -y chromium); the report browser test needs it")
def test_report_in_headless_chromium(quick_run, tmp_path):
    res = _browser_images(quick_run.out_dir)
    assert res["figures"] == len(FIGURES)
    assert len(res["images"]) == len(FIGURES)
    bad = [im for im in res["images"] if not (im["complete"] and im["width"] > 0
                                              and im["height"] > 0)]
    assert not bad, bad
    # negative control: the same probe sees a missing image
    copy = tmp_path / "broken"
    shutil.copytree(quick_run.out_dir, copy, ignore=shutil.ignore_patterns("data", "cache",
                                                                         "*.pdf"))
    (copy / "fig07_D_ratio_x1.png").unlink()
    res = _browser_images(copy)
    widths = {im["src"]: im["width"] for im in res["images"]}
    assert widths["fig07_D_ratio_x1.png"] == 0 and widths["fig06_Dprime_alpha.png"] > 0


def test_reproduce_only_selected_figures(tmp_path):
    from granmix.figures.reproduce import reproduce

    res = reproduce(tmp_path, quick=True, only=["10", "fig11_lambda_restitution"])
    assert [s.number for s in res.figures] == [10, 11]
    assert (tmp_path / "fig10_lambda_elastic.png").exists()
    assert not (tmp_path / "fig04_D_alpha.png").exists()
