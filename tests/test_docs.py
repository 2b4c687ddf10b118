"""The examples in the README and docs run and print what they claim."""

import doctest
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("path", ["README.md", "docs/theory.md", "docs/dsmc.md",
                                  "docs/converged.md", "docs/guide_segregation.md",
                                  "docs/guide_convergence.md"])
def test_markdown_examples(path):
    result = doctest.testfile(str(ROOT / path), module_relative=False,
                              optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0


def test_package_docstring_example():
    import granmix

    result = doctest.testmod(granmix, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def test_diffusion_module_docstring_examples():
    from granmix.theory import diffusion

    result = doctest.testmod(diffusion)
    assert result.attempted > 0 and result.failed == 0


def test_tables_module_docstring_examples():
    from granmix import tables

    result = doctest.testmod(tables)
    assert result.attempted > 0 and result.failed == 0
