"""Every file of ``granmix reproduce`` (PNG, PDF, CSV, timings.json, index.html) and of the
phase diagram is written atomically with the mode of an ordinary new file under the umask."""

import stat

import pytest

from granmix.figures.phase import write_phase_diagram
from granmix.figures.reproduce import reproduce
from granmix.mixture import ParameterError


def _modes(folder):
    return {str(p.relative_to(folder)): stat.S_IMODE(p.stat().st_mode)
            for p in folder.rglob("*") if p.is_file()}


def test_reproduce_files_have_the_mode_of_open(tmp_path, umask):
    res = reproduce(tmp_path / "figs", quick=True, only=["10"])
    modes = _modes(res.out_dir)
    assert {"index.html", "timings.json", "fig10_lambda_elastic.png",
            "fig10_lambda_elastic.pdf"} <= set(modes)
    assert any(k.endswith(".csv") for k in modes)
    assert set(modes.values()) == {0o666 & ~umask}, modes
    assert not [k for k in modes if k.endswith(".tmp")]


def test_phase_diagram_files_have_the_mode_of_open(tmp_path, umask):
    png, csv_path = write_phase_diagram(tmp_path / "p.png", dimension=3, mole_fraction=0.5,
                                        alpha_11=0.8, alpha_22=0.8, alpha_12=0.8,
                                        resolution=20)
    assert _modes(tmp_path) == {"p.png": 0o666 & ~umask, "p.csv": 0o666 & ~umask}
    assert png.read_bytes()[:4] == b"\x89PNG" and csv_path.read_text().startswith("order,")


def test_an_unknown_image_suffix_is_refused_before_computing(tmp_path):
    with pytest.raises(ParameterError, match=r"cannot write .*p\.txt: unknown image format"):
        write_phase_diagram(tmp_path / "p.txt", dimension=3, mole_fraction=0.5, alpha_11=0.8,
                            alpha_22=0.8, alpha_12=0.8, resolution=10**9)
    assert list(tmp_path.iterdir()) == []
