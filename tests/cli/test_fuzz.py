"""CLI fuzz test: every command with random and extreme options, each in a child process
under a memory limit (RLIMIT_AS) and a time limit. Whatever the options, the program must
answer with exit status 0 or 2 (3 only for a DSMC run that finished but is not converged),
never print a traceback and never be killed (by a signal, the memory limit or the time
limit). A fixed list of extreme cases (run two at a time) plus a hypothesis-generated set
(derandomized). Measured on 2 cores: 1.5-3 s per child (imports; up to 8 s for
``convergence --max-order 10``), about 3 minutes for the file when every case answers within
seconds (each case that hangs adds up to the time limit).
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

SRC = str(Path(__file__).resolve().parents[2] / "src")
#: address-space limit of a child: 2 GiB. The DSMC commands get the same: the numba JIT of the
#: kernels (and the cache load) fits in it (measured: a tiny `dsmc hcs` peaks at ~210 MB RSS).
MEMORY_LIMIT = 2 * 1024**3
#: seconds before a child is killed (a prompt answer or a refusal takes 2-20 s)
TIME_LIMIT = 60
TINY = ["--particles", "400", "--blocks", "1", "--block-length", "2", "--transient", "1",
        "--quiet", "--workers", "1"]


def _limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def run_granmix(args: list[str], cwd: Path) -> tuple[int, str, str]:
    """``python -m granmix ARGS`` in a child process (own process group, so a DSMC worker
    pool is killed with it), under the memory and time limits."""
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    env.pop("GRANMIX_MAX_MEMORY", None)
    proc = subprocess.Popen([sys.executable, "-m", "granmix", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_limit_memory, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=TIME_LIMIT)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        return -999, out, err + f"\n[killed after {TIME_LIMIT} s]"
    return proc.returncode, out, err


def problems(args: list[str], rc: int, out: str, err: str) -> list[str]:
    """What is wrong with the answer of ``granmix ARGS`` (empty: nothing)."""
    allowed = {0, 2, 3} if args and args[0] == "dsmc" else {0, 2}
    found = []
    if rc == -999:
        found.append(f"not finished within {TIME_LIMIT} s")
    elif rc < 0:
        found.append(f"killed by signal {-rc}")
    elif rc not in allowed:
        found.append(f"exit status {rc}")
    if "Traceback" in out or "Traceback" in err:
        found.append("a traceback")
    if rc == 2:
        lines = [ln for ln in err.splitlines() if ln.startswith("error: ")]
        if len(lines) != 1:
            found.append(f"{len(lines)} error lines (want one)")
    if not found:
        return []
    return [f"granmix {' '.join(args)}: {', '.join(found)}\n  stderr: {err[-600:]}"]


# ---------------------------------------------------------------------------- fixed cases
GRID_9E6 = ["--alpha", "0.5:1:3000", "--mass-ratio", "0.5:2:3000"]
FIXED = [
    # issue 14, items 1-2: refused before anything is allocated
    ["coefficients", "--order", "40"],
    ["coefficients", "--order", "1000"],
    ["coefficients", *GRID_9E6],
    # streamed in constant memory (~215 MB): 3e5 rows here, within the time limit (the 9e6
    # rows of the issue stream in 494 s and 216 MB under a 4 GB address-space limit, closing
    # note of issue 14; tests/test_resources.py checks the memory is constant)
    ["coefficients", "--alpha", "0.5:1:600", "--mass-ratio", "0.5:2:500", "--format", "csv",
     "--output", "grid.csv"],
    ["dsmc", "hcs", "--particles", "10000000000", "--quiet"],
    ["dsmc", "hcs", "--particles", "1e10", "--quiet"],
    ["dsmc", "hcs", "--pilot-particles", "10000000000", "--quiet"],
    ["dsmc", "hcs", "--particles", "400", "--blocks", "1000000000", "--quiet"],
    ["dsmc", "hcs", "--particles", "400", "--replicas", "1000000000", "--blocks", "1",
     "--quiet"],
    ["dsmc", "hcs", "--particles", "400", "--sample-interval", "1e-300", "--quiet",
     "--workers", "1"],
    # values that are not numbers, not finite, out of range, reversed or empty
    ["coefficients", "--mass-ratio", "inf"],
    ["coefficients", "--mass-ratio", "nan"],
    ["coefficients", "--mass-ratio", "1e308", "--diameter-ratio", "1e-308"],
    ["coefficients", "--mass-ratio", "5e-324"],
    ["coefficients", "--alpha", "1:0:5"],
    ["coefficients", "--alpha", "0.5:1:0"],
    ["coefficients", "--alpha", ""],
    ["coefficients", "--alpha", ","],
    ["coefficients", "--alpha", "0.5:1"],
    ["coefficients", "--mole-fraction", "1e-300", "--mass-ratio", "1e6"],
    ["coefficients", "--dimension", "1e10"],
    ["coefficients", "--dimension", "1000"],
    ["coefficients", "--order", ""],
    ["coefficients", "--order", "0"],
    ["coefficients", "--columns", "nonexistent"],
    ["coefficients", "--reference", "hcs-cumulants", "--order", "3", "--alpha", "0.05",
     "--mass-ratio", "100"],
    ["convergence", "--max-order", "10"],
    ["convergence", "--max-order", "0"],
    ["convergence", "--max-order", "1000"],
    ["convergence", "--mass-ratio", "1e300", "--max-order", "4"],
    ["segregation", "--alpha", "1:0:5"],
    ["segregation", "--phase-diagram", "p.png", "--resolution", "100000"],
    ["segregation", "--phase-diagram", "p.png", "--resolution", "0"],
    ["segregation", "--phase-diagram", "p.png", "--mass-ratio-range", "1:0"],
    ["segregation", "--phase-diagram", "p.png", "--mass-ratio-range", "0:inf"],
    ["segregation", "--phase-diagram", "p.txt", "--resolution", "20"],
    # bad paths
    ["coefficients", "--output", "/"],
    ["coefficients", "--output", "."],
    ["coefficients", "--output", "/dev/full", "--format", "csv"],
    ["coefficients", "--output", "a_file/x.json"],
    ["dsmc", "hcs", *TINY, "--out", "a_file"],
    ["dsmc", "hcs", *TINY, "--out", "/dev/full"],
    ["reproduce", "--quick", "--only", "10", "--out", "a_file"],
    # reproduce: only cheap cases
    ["reproduce", "--only", "99"],
    ["reproduce", "--only", ""],
    ["reproduce", "--quick", "--only", "12", "--out", "figs"],
    # tiny DSMC runs of every kind (finished, not converged: exit 3)
    ["dsmc", "hcs", *TINY, "--out", "r1"],
    ["dsmc", "self-diffusion", *TINY, "--out", "r2", "--dimension", "2"],
    ["dsmc", "tracer-diffusion", *TINY, "--out", "r3", "--mass-ratio", "1e6"],
    # omega = 1e3: the gas hardly collides (nu_2/nu_0 ~ 4e-6), so a transient of 1 collision
    # per particle of that species is s = 2.5e5, a legitimate ~10 min run; 0 keeps the
    # extreme kernel path within the time limit
    ["dsmc", "tracer-diffusion", *TINY, "--transient", "0", "--out", "r4", "--mass-ratio",
     "1e-6", "--diameter-ratio", "1e3"],
    ["dsmc", "hcs", *TINY, "--out", "r5", "--resume"],
    ["dsmc", "hcs", "--particles", "1", "--quiet"],
    ["dsmc", "hcs", "--block-length", "inf", "--quiet"],
    ["dsmc", "hcs", "--transient", "nan", "--quiet"],
    ["dsmc", "hcs", "--seed", "-1", *TINY, "--out", "r6"],
    ["dsmc", "hcs", "--seed", "1180591620717411303424", "--quiet"],
    ["dsmc", "hcs", "--workers", "0", "--quiet"],
    ["dsmc", "self-diffusion", "--mass-ratio", "2", "--quiet"],
    ["--debug"],
    ["nonexistent-command"],
    [],
]


def _folder(tmp_path: Path, i: int) -> Path:
    d = tmp_path / f"case{i}"
    d.mkdir()
    (d / "a_file").write_text("")
    return d


def test_fixed_extreme_cases(tmp_path):
    with ThreadPoolExecutor(max_workers=max(2, min(4, os.cpu_count() or 2))) as pool:
        answers = list(pool.map(lambda ia: (ia[1], *run_granmix(ia[1], _folder(tmp_path, ia[0]))),
                                enumerate(FIXED)))
    found = [p for args, rc, out, err in answers for p in problems(args, rc, out, err)]
    assert not found, f"{len(found)} of {len(FIXED)} cases:\n" + "\n".join(found)


# ---------------------------------------------------------------------------- generated cases
NUMBERS = st.one_of(
    st.sampled_from(["0", "-1", "1", "0.5", "2", "1e308", "-1e308", "1e-308", "5e-324", "inf",
                     "-inf", "nan", "", ",", "1:0:5", "0:1:0", "0.5:1:3", "0.2,0.9", "abc",
                     "1e10", "2.5", "0x10", " ", "1:2:1000000000", "0.5:1:4"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
MIXTURE = ["--dimension", "--mole-fraction", "--mass-ratio", "--diameter-ratio", "--alpha",
           "--alpha-11", "--alpha-22", "--alpha-12"]


@st.composite
def command_lines(draw):
    command = draw(st.sampled_from(["coefficients", "coefficients", "convergence",
                                    "segregation", "dsmc"]))
    args = [command]
    if command == "dsmc":
        args.append(draw(st.sampled_from(["hcs", "self-diffusion", "tracer-diffusion"])))
        args += TINY + ["--out", "run"]
        for opt in draw(st.lists(st.sampled_from(
                ["--particles", "--blocks", "--block-length", "--transient", "--seed",
                 "--sample-interval", "--replicas", "--alpha", "--mass-ratio"]),
                max_size=2, unique=True)):
            args += [opt, draw(st.sampled_from(["0", "-1", "1", "3", "inf", "nan", "1e10",
                                                "1e-300", "0.5", "abc", ""]))]
        return args
    for opt in draw(st.lists(st.sampled_from(MIXTURE), max_size=3, unique=True)):
        args += [opt, draw(NUMBERS)]
    if command == "coefficients":
        args += ["--order", draw(st.sampled_from(["1", "2", "both", "1,2,3", "3", "12", "40",
                                                  "0", "", "x"]))]
    if command == "convergence":
        args += ["--max-order", draw(st.sampled_from(["1", "3", "5", "0", "11", "-2"]))]
    if command == "segregation" and draw(st.booleans()):
        args += ["--phase-diagram", "p.png", "--resolution",
                 draw(st.sampled_from(["2", "20", "0", "-5", "1000000"]))]
    args += ["--format", draw(st.sampled_from(["table", "wide", "json", "csv", "xml"]))]
    return args


@settings(max_examples=16, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(args=command_lines())
def test_generated_command_lines(tmp_path_factory, args):
    cwd = tmp_path_factory.mktemp("fuzz")
    rc, out, err = run_granmix(args, cwd)
    found = problems(args, rc, out, err)
    assert not found, found[0]


@pytest.mark.parametrize("args", [["coefficients", "--mass-ratio", "inf"]])
def test_the_harness_sees_the_answer(tmp_path, args):
    """The harness reports what the child said (a check of the check): exit 2, one line."""
    rc, out, err = run_granmix(args, tmp_path)
    assert rc == 2 and not problems(args, rc, out, err)
    assert err.strip() == ("error: mass_ratio must be a finite number in (0, inf), got inf "
                           "(1 of 1 values out of range)")
    assert problems(args, 1, "", "Traceback (most recent call last):")
    assert problems(["dsmc"], -9, "", "")
