#!/usr/bin/env bash
# Build the sdist and the wheel, install the WHEEL (not editable) into a fresh virtual
# environment outside the source tree, and smoke-test the installed package there:
# `import granmix` (from the venv, not from src/), `granmix --version`, `granmix coefficients`,
# `granmix reproduce --only 1` from the shipped DSMC points (no simulation), the package data.
# Called by `make wheel-smoke` (and so by .ci/run). Usage: tools/wheel_smoke.sh [PYTHON]
# where PYTHON has `build` installed (the test extra; default .venv/bin/python).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PY=${1:-$ROOT/.venv/bin/python}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/granmix-wheel-smoke.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
unset PYTHONPATH
export PYTHONNOUSERSITE=1

step() { printf '\n== %s\n' "$*"; }
fail() { echo "wheel smoke test FAILED: $*" >&2; exit 1; }

step "build the sdist, then the wheel from the sdist (python -m build)"
"$PY" -m build --outdir "$WORK/dist" "$ROOT" >"$WORK/build.log" 2>&1 \
    || { cat "$WORK/build.log"; fail "python -m build"; }
ls -l "$WORK/dist"
wheel=$(ls "$WORK"/dist/granmix-*.whl)
sdist=$(ls "$WORK"/dist/granmix-*.tar.gz)
version=$(basename "$wheel" | cut -d- -f2)
tar -tzf "$sdist" >"$WORK/sdist.txt"
for f in LICENSE CITATION.cff CHANGELOG.md README.md pyproject.toml src/granmix/py.typed; do
    grep -qx "granmix-$version/$f" "$WORK/sdist.txt" || fail "sdist lacks $f"
done
echo "sdist has LICENSE, CITATION.cff, CHANGELOG.md, README.md, pyproject.toml, py.typed"

step "install the wheel into a fresh venv"
"$PY" -c 'import sys; print(sys._base_executable)' >"$WORK/base"
"$(cat "$WORK/base")" -m venv "$WORK/venv"
"$WORK/venv/bin/python" -m pip install --quiet --disable-pip-version-check "$wheel" \
    >"$WORK/pip.log" 2>&1 || { cat "$WORK/pip.log"; fail "pip install of the wheel"; }
VPY="$WORK/venv/bin/python"
GRANMIX="$WORK/venv/bin/granmix"
mkdir "$WORK/run"
cd "$WORK/run"  # outside the source tree: nothing can come from src/

step 'python -c "import granmix"'
where=$("$VPY" -c 'import granmix; print(granmix.__file__)')
echo "$where"
case "$where" in "$WORK/venv/"*) ;; *) fail "granmix imported from $where, not the venv";; esac
"$VPY" -c '
import importlib.metadata as md, pathlib, granmix
d = md.distribution("granmix")
assert not any(f.name.endswith(".pth") for f in d.files), "an editable install"
pkg = pathlib.Path(granmix.__file__).parent
assert (pkg / "py.typed").is_file(), "py.typed missing"
n = len(list((pkg / "figures" / "dsmc_reference").glob("*.json")))
assert n == 39, f"{n} shipped DSMC points, expected 39"
import json
conv = json.loads((pkg / "figures" / "converged_reference.json").read_text())["points"]
assert len(conv) > 100, f"{len(conv)} shipped converged points"
slab = json.loads((pkg / "figures" / "slab_reference.json").read_text())
assert slab["runs"] == 82, f"{slab['runs']} shipped slab runs, expected 82"
assert (d.read_text("licenses/LICENSE") or d.read_text("LICENSE") or "").startswith("BSD 3-Clause")
print("version", granmix.__version__, "| py.typed | 39 shipped DSMC points |", len(conv),
      "shipped converged points | 82 shipped slab runs | LICENSE in the metadata")
'

step "granmix --version"
out=$("$GRANMIX" --version)
echo "$out"
[ "$out" = "granmix, version $version" ] || fail "--version says '$out', the wheel is $version"

step "granmix coefficients --mass-ratio 4 --alpha 0.5,1 --columns alpha_12,D_star_1,D_star_2 --format csv"
out=$("$GRANMIX" coefficients --mass-ratio 4 --alpha 0.5,1 --columns alpha_12,D_star_1,D_star_2 \
      --format csv)
echo "$out"
expected='alpha_12,D_star_1,D_star_2
0.5,1.2210035259260457,1.1556207902702973
1.0,0.75,0.7770236412837489'
[ "$out" = "$expected" ] || fail "coefficients printed other values (README example)"
"$GRANMIX" coefficients --dimension 3 --mole-fraction 0.2 --mass-ratio 4 --alpha 0.5:1:3

step "granmix reproduce --only 1 (Fig. 1 from the shipped DSMC points)"
"$GRANMIX" reproduce --only 1 --out "$WORK/run/figs"
png="$WORK/run/figs/fig01_self_diffusion.png"
[ -s "$png" ] || fail "no $png"
grep -q '(points: [0-9]* shipped)' "$WORK/run/figs/index.html" \
    || fail "the report does not say that every DSMC point came from the shipped ones"
[ ! -e "$WORK/run/figs/cache/dsmc" ] || fail "reproduce ran DSMC points instead of reading them"
grep -o 'DSMC: [^<]*' "$WORK/run/figs/index.html" | head -1
echo "fig01_self_diffusion.png: $(stat -c %s "$png") bytes"

printf '\nwheel smoke test passed: %s\n' "$(basename "$wheel")"
