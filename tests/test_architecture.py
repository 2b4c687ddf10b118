"""What may import what (docs/architecture.md), read from the source by its syntax tree.

Two rules, checked over every import, also the ones inside functions:

* the packages of granmix form layers and import only from lower layers (:data:`LAYERS`), so
  there is no import cycle between packages (the one between ``theory`` and
  ``modified_sonine`` is gone: the HCS with cumulants lives in ``theory``);
* a private name (``_x``) is never imported across packages: not by another package of
  ``src/granmix``, not by ``tools/`` or ``benchmarks/``, which use the public API or an
  internal module documented as such (:data:`INTERNAL_MODULES`). Tests may use the private
  names of the module they test.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"

#: layer of each package (a module of granmix/ or a subpackage); imports go downwards only.
#: ``granmix`` is the facade ``granmix/__init__.py`` (Mixture, diffusion_coefficients, ...).
LAYERS = {
    "granmix.mixture": 0, "granmix.io": 0,
    "granmix.quadrature": 1, "granmix.resources": 1,
    "granmix.theory": 2,
    "granmix": 3,
    "granmix.modified_sonine": 4, "granmix.convergence": 4, "granmix.segregation_diagram": 4,
    "granmix.tables": 4, "granmix.dsmc": 4,
    "granmix.figures": 5,
    "granmix.cli": 6, "granmix.__main__": 7,
}

#: internal modules that named files outside their package may import, private names
#: included (the module's docstring says so)
INTERNAL_MODULES = {"granmix.dsmc._kernels": {"benchmarks/dsmc.py"},
                    # the slab benchmark times each kernel of the slab step
                    "granmix.dsmc._slab_kernels": {"benchmarks/dsmc_slab.py"},
                    "granmix.dsmc.slab": {"benchmarks/dsmc_slab.py"},
                    # the converged benchmark times the table passes, the solves and the
                    # operator set-up of a point by wrapping them
                    "granmix.quadrature.speed_grid": {"benchmarks/converged.py"},
                    "granmix.theory.converged": {"benchmarks/converged.py"}}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _package(module: str) -> str:
    return ".".join(module.split(".")[:2])


def _imports(path: Path):
    """(line, imported module, [imported names]) of every granmix import in ``path``."""
    inside = SRC in path.parents
    me = _module_name(path) if inside else ""
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = me.split(".")
                if path.name != "__init__.py":
                    base = base[:-1]
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target == "granmix" or target.startswith("granmix."):
                yield node.lineno, target, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "granmix" or a.name.startswith("granmix."):
                    yield node.lineno, a.name, []


def _sources():
    return sorted(SRC.rglob("*.py"))


def _outside_sources():
    return sorted([*(ROOT / "tools").rglob("*.py"), *(ROOT / "benchmarks").rglob("*.py")])


def test_every_package_has_a_layer():
    packages = {_package(_module_name(p)) for p in _sources()}
    missing = sorted(packages - set(LAYERS))
    assert not missing, f"add these packages to LAYERS (and docs/architecture.md): {missing}"


def test_packages_import_only_from_lower_layers():
    bad = []
    for path in _sources():
        me = _package(_module_name(path))
        for line, target, names in _imports(path):
            # `from granmix import x`: the facade, unless x is a subpackage or module
            pkgs = ({_package(f"granmix.{n}") for n in names if (SRC / "granmix" / n).exists()
                     or (SRC / "granmix" / f"{n}.py").exists()} or {"granmix"}) \
                if target == "granmix" else {_package(target)}
            for pkg in pkgs:
                if pkg != me and LAYERS.get(pkg, 99) >= LAYERS.get(me, -1):
                    bad.append(f"{path.relative_to(ROOT)}:{line}: {me} (layer {LAYERS.get(me)}) "
                               f"imports {pkg} (layer {LAYERS.get(pkg)})")
    assert not bad, "\n".join(bad)


def _internal_use(rel: str, modules: list[str]) -> bool:
    """``rel`` may use one of ``modules`` as a documented internal module."""
    return any(rel in INTERNAL_MODULES.get(m, set()) for m in modules)


def _private(target: str, names: list[str]) -> list[str]:
    parts = target.split(".") + names
    return [p for p in parts if p.startswith("_") and not p.startswith("__")]


@pytest.mark.parametrize("where", ["src", "tools and benchmarks"])
def test_no_private_name_is_imported_across_packages(where):
    bad = []
    files = _sources() if where == "src" else _outside_sources()
    for path in files:
        rel = str(path.relative_to(ROOT))
        me = _package(_module_name(path)) if where == "src" else None
        for line, target, names in _imports(path):
            if not _private(target, names) or (me is not None and _package(target) == me):
                continue
            if _internal_use(rel, [target, *(f"{target}.{n}" for n in names)]):
                continue
            bad.append(f"{rel}:{line}: from {target} import {', '.join(names)}")
    assert not bad, "private names used across packages:\n" + "\n".join(bad)


def _private_attributes(path: Path):
    """(line, module, [name]) for ``alias._name`` where ``alias`` is an imported granmix module
    or object (``from granmix.dsmc import _kernels as K`` ... ``K._uniform``)."""
    aliases = {}
    for _, target, names in _imports(path):
        tree_names = names or [target]
        for n in tree_names:
            aliases[n.split(".")[-1]] = f"{target}.{n}" if names else target
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, (ast.ImportFrom, ast.Import)):
            for a in node.names:
                if a.asname and a.name.split(".")[-1] in aliases:
                    aliases[a.asname] = aliases[a.name.split(".")[-1]]
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in aliases and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            yield node.lineno, aliases[node.value.id], [node.attr]


@pytest.mark.parametrize("where", ["src", "tools and benchmarks"])
def test_no_private_attribute_is_used_across_packages(where):
    bad = []
    files = _sources() if where == "src" else _outside_sources()
    for path in files:
        rel = str(path.relative_to(ROOT))
        me = _package(_module_name(path)) if where == "src" else None
        for line, target, names in _private_attributes(path):
            if (me is not None and _package(target) == me) or _internal_use(rel, [target]):
                continue
            bad.append(f"{rel}:{line}: {target}.{names[0]}")
    assert not bad, "private attributes used across packages:\n" + "\n".join(bad)


def test_the_checker_sees_a_private_import(tmp_path):
    """The rules are not vacuous: a planted cross-package private import is reported."""
    fake = tmp_path / "tools"
    fake.mkdir()
    (fake / "x.py").write_text("from granmix.theory.collision import _views\n"
                               "def f():\n    from granmix.dsmc._kernels import sample_pass\n")
    found = [(t, n) for _, t, n in _imports(fake / "x.py")]
    assert found == [("granmix.theory.collision", ["_views"]),
                     ("granmix.dsmc._kernels", ["sample_pass"])]
    assert all(_private(t, n) for t, n in found)
    (fake / "y.py").write_text("from granmix.dsmc import _kernels as K\nK.uniform\nK._mix\n")
    assert [(t, n) for _, t, n in _private_attributes(fake / "y.py")] == [
        ("granmix.dsmc._kernels", ["_mix"])]
