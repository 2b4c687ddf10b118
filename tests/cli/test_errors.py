"""The one error path of the command line (granmix.cli.main): every failure is one line
``error: ...`` on stderr and an exit status (2 bad input or environment, 1 internal error,
130 interrupted), never a traceback unless ``granmix --debug``; output files get the mode of
an ordinary new file under the umask."""

import os
import shutil
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

import granmix.mixture
from granmix.cli import main

SRC = str(Path(__file__).resolve().parents[2] / "src")
TINY_DSMC = ["--particles", "500", "--replicas", "2", "--blocks", "1", "--block-length", "2",
             "--transient", "1", "--workers", "1", "--quiet", "--seed", "3"]


def _one_error_line(err: str) -> str:
    assert err.count("\n") == 1 and err.startswith("error: "), err
    assert "Traceback" not in err
    return err.rstrip("\n")


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize("fmt", ["json", "csv", "table"])
def test_a_full_disk_is_one_line(capsys, fmt):
    assert main(["coefficients", "--format", fmt, "--output", "/dev/full"]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line == "error: cannot write /dev/full: No space left on device"
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)  # the device is still there


def test_a_directory_as_output_is_one_line(capsys):
    assert main(["coefficients", "--output", "/"]) == 2
    assert "is a directory" in _one_error_line(capsys.readouterr().err)


def test_an_unknown_image_format_is_one_line(capsys, tmp_path):
    assert main(["segregation", "--phase-diagram", str(tmp_path / "p.txt")]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith(f"error: cannot write {tmp_path / 'p.txt'}: unknown image format")


def _exhaust_memory(self):
    np.ones(2**45)  # 256 TiB: numpy's _ArrayMemoryError, a MemoryError


def _bug(self):
    raise RuntimeError("boom\nsecond line")


def test_memory_exhausted_is_one_line_and_exit_2(capsys, monkeypatch):
    monkeypatch.setattr(granmix.mixture.Mixture, "__post_init__", _exhaust_memory)
    assert main(["coefficients"]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith("error: out of memory (Unable to allocate"), line


def test_an_internal_error_is_one_line_and_exit_1(capsys, monkeypatch):
    monkeypatch.setattr(granmix.mixture.Mixture, "__post_init__", _bug)
    assert main(["coefficients"]) == 1
    assert _one_error_line(capsys.readouterr().err) == (
        "error: internal error (RuntimeError: boom second line); rerun with --debug for the "
        "traceback")


def test_debug_lets_the_traceback_through(monkeypatch):
    monkeypatch.setattr(granmix.mixture.Mixture, "__post_init__", _bug)
    with pytest.raises(RuntimeError, match="boom"):
        main(["--debug", "coefficients"])


def test_an_os_error_of_a_read_names_the_path(capsys, monkeypatch):
    def unreadable(self):
        raise PermissionError(13, "Permission denied", "/some/file.json")

    monkeypatch.setattr(granmix.mixture.Mixture, "__post_init__", unreadable)
    assert main(["coefficients"]) == 2
    assert _one_error_line(capsys.readouterr().err) == (
        "error: cannot access /some/file.json: Permission denied")


def test_interrupted_is_one_line_and_exit_130(capsys, monkeypatch):
    def interrupt(self):
        raise KeyboardInterrupt

    monkeypatch.setattr(granmix.mixture.Mixture, "__post_init__", interrupt)
    assert main(["coefficients"]) == 130
    # click ends the line of the terminal's ^C first (one empty line)
    assert _one_error_line(capsys.readouterr().err.lstrip("\n")) == "error: interrupted"


def test_debug_is_in_the_help(capsys):
    assert main(["--help"]) == 0
    assert "--debug" in capsys.readouterr().out


def test_a_closed_pipe_ends_quietly():
    """``granmix coefficients ... | head -1``: no traceback, no error line (click ends a
    command whose standard output is a closed pipe with exit status 1, quietly)."""
    proc = subprocess.Popen([sys.executable, "-m", "granmix", "coefficients", "--alpha",
                             "0.5:1:3000", "--format", "csv"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env={**os.environ, "PYTHONPATH": SRC})
    proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=60)
    assert "Traceback" not in err and "Exception ignored" not in err, err
    assert err == "" and proc.returncode in (0, 1), (proc.returncode, err)


@pytest.mark.parametrize("fmt", ["json", "csv"])
def test_output_files_have_the_mode_of_open(tmp_path, umask, fmt, capsys):
    assert main(["coefficients", "--format", fmt, "--output",
                 str(tmp_path / f"x.{fmt}")]) == 0
    assert stat.S_IMODE((tmp_path / f"x.{fmt}").stat().st_mode) == 0o666 & ~umask


# ------------------------------------------------------------------ a resumed DSMC run
def test_corrupt_run_files_are_recomputed_on_resume(tmp_path, capsys):
    """plan.json, a finished replica and a checkpoint damaged in a --resume run folder: the
    run recomputes them and gives the numbers of a straight run (no garbage is used)."""
    import json

    args = ["dsmc", "hcs", *TINY_DSMC]
    rc = main([*args, "--out", str(tmp_path / "straight")])
    assert rc in (0, 3)
    run = tmp_path / "run"
    assert main([*args, "--out", str(run)]) == rc
    (run / "result.json").unlink()
    (run / "plan.json").write_text('{"pilot_key": ')
    rep0, rep1 = sorted((run / "replicas").glob("*.npz"))
    rep0.write_bytes(rep0.read_bytes()[:100])
    (run / "checkpoints" / rep1.name).write_bytes(b"PK\x03\x04 not a zip")
    rep1.unlink()
    capsys.readouterr()
    assert main([*args, "--out", str(run), "--resume"]) == rc
    assert "Traceback" not in capsys.readouterr().err

    def estimates(p):
        return json.loads((p / "result.json").read_text())["estimates"]

    assert estimates(run) == estimates(tmp_path / "straight")
    json.loads((run / "plan.json").read_text())  # rewritten


# ------------------------------------------------------------------ read-only folders
def _unprivileged(argv):
    """``argv`` run as ``nobody`` when the tests run as root (root writes into read-only
    folders, so the case cannot be made otherwise), through util-linux ``setpriv``."""
    if os.geteuid() != 0:
        return argv
    setpriv = shutil.which("setpriv")
    if setpriv is None:
        pytest.skip("running as root and no setpriv to drop the privileges")
    return [setpriv, "--reuid=65534", "--regid=65534", "--clear-groups", *argv]


@pytest.fixture(scope="module")
def sandbox():
    """A folder readable by everyone with a read-only folder ``ro`` in it, a numba cache the
    child can write, and a check that an unprivileged child can run granmix at all."""
    base = Path(tempfile.mkdtemp(prefix="granmix-ro-", dir="/tmp"))
    base.chmod(0o755)
    cache = base / "numba"
    cache.mkdir()
    cache.chmod(0o777)
    (base / "ro").mkdir()
    (base / "ro").chmod(0o555)
    env = {**os.environ, "PYTHONPATH": SRC, "NUMBA_CACHE_DIR": str(cache), "HOME": str(cache)}
    probe = subprocess.run(_unprivileged([sys.executable, "-c", "import granmix.cli"]),
                           env=env, cwd=base, capture_output=True, text=True)
    if probe.returncode != 0:
        shutil.rmtree(base)
        pytest.skip(f"an unprivileged child cannot import granmix: {probe.stderr[-300:]}")
    yield base, env
    (base / "ro").chmod(0o755)
    shutil.rmtree(base)


@pytest.mark.parametrize("args, message", [
    (["coefficients", "--output", "{ro}/x.json"],
     "error: cannot write {ro}/x.json: Permission denied"),
    (["coefficients", "--format", "csv", "--output", "/nonexistent/dir/x.csv"],
     "error: cannot write /nonexistent/dir/x.csv: Permission denied (cannot create the "
     "folder /nonexistent)"),
    (["segregation", "--phase-diagram", "{ro}/p.png", "--resolution", "20"],
     "error: cannot write {ro}/p.png: Permission denied"),
    (["dsmc", "hcs", *TINY_DSMC, "--out", "{ro}/run"],
     "error: cannot write {ro}/run/checkpoints: Permission denied (cannot create the folder "
     "{ro}/run)"),
    (["reproduce", "--quick", "--only", "10", "--out", "{ro}/figs"],
     "error: cannot write {ro}/figs: Permission denied (cannot create the folder {ro}/figs)"),
], ids=["coefficients", "missing-folder", "phase-diagram", "dsmc", "reproduce"])
def test_a_read_only_folder_is_one_line(sandbox, args, message):
    base, env = sandbox
    ro = str(base / "ro")
    if os.geteuid() != 0 and os.access("/", os.W_OK):
        pytest.skip("this user can write to /")
    argv = [sys.executable, "-m", "granmix", *[a.format(ro=ro) for a in args]]
    proc = subprocess.run(_unprivileged(argv), env=env, cwd=base, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    assert proc.stderr.strip().splitlines()[-1] == message.format(ro=ro), proc.stderr
    assert not os.path.exists("/nonexistent")


def test_a_read_only_install_without_a_writable_home_still_runs(tmp_path):
    """Package folder read-only (a system-wide install), HOME not writable: numba's
    ``cache=True`` raised a RuntimeError traceback at import, before main() could report;
    the kernels now send the cache to a per-user folder in the temporary directory."""
    copy = tmp_path / "src"
    shutil.copytree(SRC, copy, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    for p in [copy, *copy.rglob("*")]:
        p.chmod(0o555 if p.is_dir() else 0o444)
    tmp_path.chmod(0o755)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(PYTHONPATH=str(copy), HOME="/nonexistent")
    try:
        done = subprocess.run(_unprivileged([sys.executable, "-m", "granmix", "coefficients",
                                             "--alpha", "0.8", "--format", "csv"]),
                              env=env, cwd=tmp_path, capture_output=True, text=True,
                              timeout=300)
    finally:
        for p in [copy, *copy.rglob("*")]:
            p.chmod(0o755 if p.is_dir() else 0o644)
    assert done.returncode == 0, done.stderr[-600:]
    assert "Traceback" not in done.stderr and done.stdout.startswith("dimension,")


def test_reproduce_only_with_no_figure_is_refused(capsys):
    """``--only ""`` names no figure: an error, not every figure (minutes of work)."""
    from granmix.cli import main

    assert main(["reproduce", "--only", ""]) == 2
    assert "--only needs a figure number or name" in capsys.readouterr().err
