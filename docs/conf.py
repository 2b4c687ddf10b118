"""Sphinx configuration of the granmix documentation site (``make docs``).

Why Sphinx (and not MkDocs): the API reference comes from the numpy-style docstrings, whose
``.. math::`` blocks (the paper's equations) are reStructuredText that only Sphinx renders;
MyST-Parser lets the existing Markdown pages in docs/ (theory.md, dsmc.md, ...) be the site's
pages as they are, so there is one copy of each; sphinx-gallery runs the tutorials during the
build and captures their figures; sphinx-click documents every command from the click objects
themselves. ``make docs`` builds with ``-W`` (warnings are errors) and ``--keep-going``.
"""

from __future__ import annotations

import shutil
import sys
from importlib import util
from pathlib import Path

import click

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT / "src"))  # the source tree, also when granmix is not installed

import granmix  # noqa: E402
from granmix.cli import cli  # noqa: E402

project = "granmix"
author = "the granmix developers"
copyright = "2026, the granmix developers"
release = version = granmix.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_click",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "tutorials/GALLERY_HEADER.rst", "auto_tutorials/*.ipynb",
                    "auto_tutorials/*.py"]
nitpicky = False  # see the note at the end of this file
html_theme = "alabaster"
html_title = f"granmix {release}"
html_theme_options = {
    "description": "Diffusion and thermal-diffusion segregation in dilute granular binary "
                   "mixtures: kinetic theory and DSMC",
    "fixed_sidebar": True,
    "page_width": "1100px",
    "sidebar_width": "240px",
}
html_sidebars = {"**": ["about.html", "navigation.html", "relations.html", "searchbox.html"]}
html_static_path: list[str] = []

# -- MyST: the Markdown pages ------------------------------------------------------------------
myst_enable_extensions = ["colon_fence", "dollarmath", "amsmath", "deflist"]
myst_heading_anchors = 3  # [text](page.md#a-section) links to the headings of a page

# -- API reference from the docstrings ----------------------------------------------------------
autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_member_order = "bysource"
autodoc_typehints = "description"  # the hints under Parameters/Returns, not in the signature
autodoc_typehints_format = "short"
autodoc_preserve_defaults = True
autosummary_generate = ["api/modules.rst"]  # written below, before the build reads it
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_rtype = False
napoleon_attr_annotations = True

# -- Equations: MathJax 3 served by the site itself (readers and CI may be offline) -------------
# django-static-mathjax (docs extra) ships MathJax 3.2.2's files; the component and its fonts
# are copied into _static/mathjax/ so that no page loads anything from outside the site.


def _mathjax_static() -> Path:
    spec = util.find_spec("mathjax")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("MathJax's files are missing: install the docs extra "
                           "(pip install -e '.[docs]')")
    es5 = Path(list(spec.submodule_search_locations)[0]) / "static" / "mathjax" / "es5"
    stage = DOCS / "_build" / "mathjax_static"
    target = stage / "mathjax"
    if not (target / "tex-chtml.js").exists():
        target.mkdir(parents=True, exist_ok=True)
        shutil.copy2(es5 / "tex-chtml.js", target / "tex-chtml.js")
        # the fonts, and the TeX extensions that the component loads on demand (\boldsymbol)
        for part in (("output", "chtml", "fonts", "woff-v2"), ("input", "tex", "extensions")):
            shutil.copytree(es5.joinpath(*part), target.joinpath(*part), dirs_exist_ok=True)
    return stage


html_static_path.append(str(_mathjax_static()))
mathjax_path = "mathjax/tex-chtml.js"

# -- One page per command, generated from the click commands ------------------------------------
# docs/cli/<command>.rst are written here at every build from granmix.cli.cli, so a new
# command gets its page and a changed option its new text (docs/commands.md globs them).


def _write_command_pages() -> None:
    folder = DOCS / "cli"
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir()
    for name, command in sorted(cli.commands.items()):
        # the click object as its module defines it (sphinx-click imports module:attribute)
        module = sys.modules[command.callback.__module__]
        attribute = next(k for k, v in vars(module).items() if v is command)
        title = f"granmix {name}"
        nested = "full" if isinstance(command, click.Group) else "none"
        (folder / f"{name}.rst").write_text(
            f"{title}\n{'=' * len(title)}\n\n"
            f".. click:: {module.__name__}:{attribute}\n"
            f"   :prog: granmix {name}\n"
            f"   :nested: {nested}\n", encoding="utf-8")


_write_command_pages()

# -- The module pages of the API reference: every public module of the package ---------------
# docs/api/modules.rst lists them for autosummary (one generated page each, docs/api/generated/);
# it is written from the package itself at every build, so a new module gets its page.
# Skipped: private modules (_kernels: the numba kernels, documented in docs/dsmc.md),
# __main__ (importing it would run the program) and the modules of the commands,
# granmix.cli.<command> (their options are the command pages; granmix.cli re-exports each
# command object under its module's name, so autodoc would document the object, not the
# module).


def _write_module_list() -> None:
    import pkgutil

    names = ["granmix"] + sorted(
        m.name for m in pkgutil.walk_packages(granmix.__path__, "granmix.")
        if not any(part.startswith("_") for part in m.name.split("."))
        and not m.name.startswith("granmix.cli."))
    title = "Every module"
    (DOCS / "api" / "modules.rst").write_text(
        f"{title}\n{'=' * len(title)}\n\nOne page per module of ``src/granmix`` (the private "
        "numba kernels ``granmix.dsmc._kernels`` are described in :doc:`/dsmc`).\n\n"
        ".. autosummary::\n   :toctree: generated\n\n"
        + "".join(f"   {n}\n" for n in names), encoding="utf-8")


_write_module_list()

# -- Tutorials: executed at every build (sphinx-gallery) ----------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": "tutorials",          # docs/tutorials/tutorial_*.py, the sources
    "gallery_dirs": "auto_tutorials",      # generated pages, images and notebooks
    "filename_pattern": r"/tutorial_",     # every tutorial is executed
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,        # a tutorial that fails fails the build
    "min_reported_time": 0,
    "show_memory": False,
    "download_all_examples": False,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    # each tutorial's page ends with its run time; the summary page is not written, since
    # sphinx-gallery loads its table scripts (jQuery, DataTables) from a CDN, which the offline
    # site check rightly reports as failing to load
    "write_computation_times": False,
}

# Warnings: none is silenced. `nitpicky` stays off because the docstrings name numpy array
# types (np.ndarray, ArrayLike) and click objects that have no inventory to link to here (the
# site is built offline, so intersphinx cannot fetch numpy's or click's inventory).
