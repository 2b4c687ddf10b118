"""The dsmc command group (`granmix dsmc ...`): outputs, determinism, resume, verdict and exit
status, one-line errors, no warnings."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from granmix.cli import main as granmix_main


def main(argv):
    """`granmix dsmc ARGV...` in this process."""
    return granmix_main(["dsmc", *argv])


# run length from the policy (pilot on the same 400 particles): a few seconds
ARGS = ["--dimension", "3", "--alpha", "0.7", "--particles", "400", "--replicas", "2",
        "--seed", "4", "--workers", "1", "--quiet"]


def _estimates(path):
    data = json.loads((Path(path) / "result.json").read_text())
    return data["estimates"], data


def test_self_diffusion_writes_json_and_npz_and_is_reproducible(tmp_path):
    assert main(["self-diffusion", *ARGS, "--out", str(tmp_path / "a")]) == 0
    assert main(["self-diffusion", *ARGS, "--out", str(tmp_path / "b")]) == 0
    ea, data = _estimates(tmp_path / "a")
    eb, _ = _estimates(tmp_path / "b")
    assert ea == eb
    assert data["replicas"] == 2 and data["species_counts"] == [200, 200]
    assert data["status"] == "converged" and data["reasons"] == []
    d = ea["diffusion"]["msd"]
    assert 0.5 < d["value"] < 2.0 and d["error"] > 0 and d["n"] == 2 * data["config"]["blocks"]
    assert data["result"]["D_star"] == d and data["result"]["estimator"] == "msd"
    # how the result was obtained: run length in correlation times, kernel, version
    rl = data["run_length"]
    assert rl["blocks"] >= 10 and rl["window_start_correlation_times"] >= 10
    assert rl["transient_correlation_times"] >= 10 and rl["correlation_time"] > 0
    assert rl["choices"]["block_length"]["source"] == "policy"
    assert data["kernel_version"] >= 3 and data["granmix_version"]
    assert data["pilot"]["correlation_time"]["resolved"]
    assert json.loads((tmp_path / "a" / "plan.json").read_text())["config"] == data["config"]
    with np.load(tmp_path / "a" / "series.npz") as z:
        assert z["msd"].shape == z["s"].shape and np.all(np.diff(z["msd"]) > 0)
    assert not list((tmp_path / "a" / "checkpoints").iterdir())


def test_a_run_too_short_for_its_correlation_time_is_not_a_result(tmp_path, capsys):
    """Blocks of 2/nu_0 cannot measure D (correlation time ~1/nu_0): the run says so,
    exits 3 and flags result.json, instead of printing a tight error bar."""
    out = tmp_path / "short"
    assert main(["self-diffusion", *ARGS, "--block-length", "2", "--blocks", "6",
                 "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert "NOT CONVERGED" in err and "blocks too short" in err
    _, data = _estimates(out)
    assert data["status"] == "not converged"
    assert any("correlation times" in r or "decayed" in r for r in data["reasons"])
    assert not any(r.startswith("only") for r in data["reasons"])  # 12 blocks are enough
    assert data["run_length"]["choices"]["block_length"]["source"] == "user"


def test_resume_after_partial_run_gives_the_same_result(tmp_path):
    assert main(["tracer-diffusion", *ARGS, "--mass-ratio", "2", "--out",
                 str(tmp_path / "straight")]) == 0
    # a run that did only replica 0: delete replica 1's finished file to mimic an interruption
    part = tmp_path / "part"
    assert main(["tracer-diffusion", *ARGS, "--mass-ratio", "2", "--out", str(part)]) == 0
    (part / "result.json").unlink()
    for f in (part / "replicas").glob("replica_0001_*"):
        f.unlink()
    assert main(["tracer-diffusion", *ARGS, "--mass-ratio", "2", "--out", str(part),
                 "--resume"]) == 0
    assert _estimates(part)[0] == _estimates(tmp_path / "straight")[0]


@pytest.mark.parametrize("argv, message", [
    (["hcs", "--alpha", "1.5"], "error: alpha must be a finite number in (0, 1]"),
    (["hcs", "--alpha-11", "1.5"], "error: alpha_11 must be a finite number in (0, 1]"),
    (["hcs", "--alpha", "0.5,0.7"], "error: dsmc hcs takes one mixture point"),
    (["hcs", "--dimension", "4"], "error: dimension must be 2 or 3"),
    (["self-diffusion", "--mass-ratio", "2"], "error: self-diffusion needs mechanically "
                                              "equivalent particles"),
    (["tracer-diffusion", "--mole-fraction", "0.2"], "error: the tracer scheme is the limit"),
    (["hcs", "--particles", "abc"], "error: Invalid value for '--particles'"),
    (["hcs", "--replicas", "0"], "error: replicas must be an integer >= 1"),
    (["hcs", "--block-length", "-1"], "error: block_length must be a finite number in (0, inf)"),
    (["hcs", "--blocks", "0"], "error: blocks must be an integer >= 1"),
    (["hcs", "--time", "never"], "error: Invalid value for '--time'"),
    (["hcs", "--pilot-particles", "0"], "error: pilot_particles must be an integer >= 1"),
])
def test_bad_parameters_give_one_line_and_exit_2(capsys, argv, message, tmp_path):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(message), err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_ctrl_c_leaves_a_valid_checkpoint_and_resume_completes(tmp_path):
    """SIGINT during a run: exit 130, checkpoint on disk, --resume reproduces a straight run."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[2] / "src") + os.pathsep + \
        env.get("PYTHONPATH", "")
    args = ["hcs", "--particles", "10000", "--replicas", "1", "--collisions-per-particle", "800",
            "--alpha", "0.8", "--seed", "9", "--workers", "1", "--quiet"]
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "granmix", "dsmc", *args, "--out", str(out)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 120
    while not list((out / "checkpoints").glob("*.npz")) and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()
    assert b"--resume" in err
    assert not (out / "result.json").exists()
    assert main([*args, "--out", str(out), "--resume"]) == 0
    assert main([*args, "--out", str(tmp_path / "straight")]) == 0
    assert _estimates(out)[0] == _estimates(tmp_path / "straight")[0]


def test_no_python_warnings_in_the_output(tmp_path):
    """A heavy, hot tracer whose theory flags D_p*, D'* (the case of the issue): the printed
    output has no RuntimeWarning lines, only the table and the run-length summary."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[2] / "src") + os.pathsep + \
        env.get("PYTHONPATH", "")
    proc = subprocess.run(
        [sys.executable, "-m", "granmix", "dsmc", "tracer-diffusion", "--mass-ratio", "5",
         "--diameter-ratio", "0.5", "--alpha", "0.5", "--particles", "300", "--replicas", "1",
         "--blocks", "10", "--workers", "1", "--quiet", "--out", str(tmp_path / "t")],
        env=env, capture_output=True, text=True, timeout=600)
    text = proc.stdout + proc.stderr
    assert proc.returncode in (0, 3), text
    assert "Warning" not in text and "warnings.warn" not in text, text
    assert "T1/T2" in proc.stdout and "run length:" in proc.stdout


def test_undefined_theory_values_say_why_in_one_word(capsys):
    """Where the second Sonine D* is undefined the table shows one word and the reason once
    below (a hot tracer: mu = 5.7, omega = 0.2, alpha_12 = 0.1)."""
    from granmix import Mixture
    from granmix.cli.dsmc import _print_table
    from granmix.dsmc.measure import Estimate
    from granmix.dsmc.reference import theory_values

    th = theory_values(Mixture.create(3, 0.0, 5.736, 0.2, alpha_11=1.0, alpha_22=0.5,
                                      alpha_12=0.1))
    assert th["undefined"]["D_star_second_sonine"]["word"] == "unstable"
    e = Estimate(1.0, 0.1, 10)
    summary = {"command": "tracer-diffusion", "theory": th, "replicas": 1,
               "species_counts": [10, 10], "collisions_per_particle": 1.0,
               "estimates": {"hcs": {k: e for k in ("temperature_ratio", "zeta_star", "a2_1",
                                                     "a2_2")},
                             "diffusion": {k: e for k in ("msd", "gk", "real_time",
                                                          "window_dependence")}},
               "result": {"estimator": "msd"},
               "run_length": {"blocks": 10, "block_length": 8.0, "transient_reduced_time": 5.0,
                              "transient_correlation_times": 10.0, "window": [4.0, 8.0],
                              "window_start_correlation_times": 10.0,
                              "correlation_time": 0.4, "degrees_of_freedom": 9}}
    _print_table(summary)
    out = capsys.readouterr().out
    assert "unstable" in out
    reason = th["undefined"]["D_star_second_sonine"]["reason"]
    assert out.count("mutual-diffusion moment equations are unstable") == 1, out
    assert reason.startswith("the mutual-diffusion moment equations")


def test_the_granmix_program_passes_the_exit_status_on(tmp_path, capsys):
    """`granmix dsmc ...` (the installed program) exits 2 for bad input and 3 for a run that
    is not converged, like `python -m granmix dsmc`."""
    from granmix.cli import main as granmix_main

    assert granmix_main(["dsmc", "hcs", "--alpha", "1.5", "--out", str(tmp_path / "a")]) == 2
    assert capsys.readouterr().err.startswith("error: alpha must be")
    assert granmix_main(["dsmc", "self-diffusion", *ARGS, "--block-length", "2", "--blocks", "6",
                         "--out", str(tmp_path / "b")]) == 3
    assert granmix_main(["dsmc", "self-diffusion", *ARGS, "--out", str(tmp_path / "c")]) == 0
