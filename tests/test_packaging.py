"""Packaging: one version everywhere, the type marker shipped, the citation and licence files.

The wheel itself is built and installed into a fresh virtual environment by
tools/wheel_smoke.sh (run by .ci/run); these tests check the source tree and the installed
metadata of the development install.
"""

from __future__ import annotations

import importlib.metadata
import re
import tomllib
from pathlib import Path

import granmix
from granmix.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_version_single_sourced():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in project["project"]  # read from granmix.__version__ at build time
    assert "version" in project["project"]["dynamic"]
    dynamic = project["tool"]["setuptools"]["dynamic"]["version"]
    assert dynamic == {"attr": "granmix.__version__"}
    assert importlib.metadata.version("granmix") == granmix.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", granmix.__version__)


def test_cli_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"granmix, version {granmix.__version__}"


def test_py_typed_is_package_data():
    assert (Path(granmix.__file__).parent / "py.typed").is_file()
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "py.typed" in project["tool"]["setuptools"]["package-data"]["granmix"]


def test_citation_and_changelog_carry_the_version():
    cff = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert re.search(rf"^version: {re.escape(granmix.__version__)}$", cff, re.M)
    assert "cff-version: 1.2.0" in cff
    assert "Physics of Fluids" in cff and "Thermal diffusion segregation" in cff
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert f"## [{granmix.__version__}]" in changelog


def test_license_is_bsd3():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License")
    assert "the granmix developers" in text
    assert "Neither the name of the copyright holder" in text
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert project["project"]["license"] == "BSD-3-Clause"
    assert project["project"]["license-files"] == ["LICENSE"]
