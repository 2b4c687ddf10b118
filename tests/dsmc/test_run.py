"""Replica runner: determinism, resume == straight run, validation, NUMBA_DISABLE_JIT."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from granmix.dsmc.run import RunConfig, run_replica
from granmix.mixture import Mixture, ParameterError

TINY = dict(particles=300, transient=2.0, blocks=3, block_length=2.0, sample_interval=0.5)


def tiny_config(**kw):
    mix = kw.pop("mixture", Mixture.create(3, 0.5, 2.0, 0.8, alpha=0.7))
    return RunConfig(mix, **{**TINY, **kw})


def assert_same_result(a, b):
    for key, va in a.to_arrays().items():
        np.testing.assert_array_equal(va, getattr(b, key), err_msg=key)
    assert (a.collisions, a.candidates, a.reduced_time) == (b.collisions, b.candidates,
                                                            b.reduced_time)


def test_same_seed_same_numbers_and_replicas_differ():
    cfg = tiny_config(seed=7)
    a, b, c = run_replica(cfg, 0), run_replica(cfg, 0), run_replica(cfg, 1)
    assert_same_result(a, b)
    assert not np.array_equal(a.msd, c.msd)
    assert a.msd.shape == (3, 4, 2)


class _Interrupt(Exception):
    pass


@pytest.mark.parametrize("scheme", ["mixture", "tracer"])
def test_resume_equals_straight_run(tmp_path, scheme):
    mix = Mixture.create(2, 0.0 if scheme == "tracer" else 0.3, 0.5, 1.2, alpha_11=0.8,
                         alpha_22=0.6, alpha_12=0.9)
    cfg = tiny_config(mixture=mix, scheme=scheme, seed=3, blocks=4)
    straight = run_replica(cfg, 2)
    cp = tmp_path / "cp.npz"

    def stop_after_two(done, total):
        if done == 3:  # transient + two blocks written to the checkpoint
            raise _Interrupt

    with pytest.raises(_Interrupt):
        run_replica(cfg, 2, checkpoint=str(cp), progress=stop_after_two)
    assert cp.exists()
    resumed = run_replica(cfg, 2, checkpoint=str(cp), resume=True)
    assert_same_result(straight, resumed)


def test_resume_refuses_foreign_checkpoint(tmp_path):
    cp = tmp_path / "cp.npz"
    run_replica(tiny_config(seed=1, blocks=2), 0, checkpoint=str(cp))
    with pytest.raises(ParameterError, match="different run"):
        run_replica(tiny_config(seed=2, blocks=2), 0, checkpoint=str(cp), resume=True)


@pytest.mark.parametrize("kw, message", [
    (dict(particles=2), r"simulated particles of species 1; need at least 2"),
    (dict(particles=2.5), r"particles must be an integer"),
    (dict(block_length=1.2), r"block_length must be an integer multiple"),
    (dict(sample_interval=0.0), r"sample_interval must be a finite number in \(0, inf\)"),
    (dict(scheme="nope"), r"scheme must be one of"),
    (dict(blocks=0), r"blocks must be an integer >= 1"),
    (dict(seed=-1), r"seed must be a non-negative integer"),
])
def test_config_errors_name_the_parameter(kw, message):
    with pytest.raises(ParameterError, match=message):
        tiny_config(**kw)


def test_config_rejects_bad_mixtures():
    with pytest.raises(ParameterError, match="dimension must be 2 or 3"):
        RunConfig(Mixture.create(4, 0.5))
    with pytest.raises(ParameterError, match="tracer scheme is the limit mole_fraction -> 0"):
        RunConfig(Mixture.create(3, 0.2), scheme="tracer")
    with pytest.raises(ParameterError, match="scalar mixture"):
        RunConfig(Mixture.create(3, [0.2, 0.4]))


_SCRIPT = """
import json, sys, numpy as np
from granmix.mixture import Mixture
from granmix.dsmc.run import RunConfig, run_replica
mix = Mixture.create({d}, 0.4, 1.5, 0.7, alpha=0.6)
cfg = RunConfig(mix, particles=60, transient=1.0, blocks=2, block_length=1.0,
                sample_interval=0.5, seed=5)
r = run_replica(cfg, 1)
np.savez(sys.argv[1], **r.to_arrays(), counts=np.array([r.collisions, r.candidates]))
"""


@pytest.mark.parametrize("d", [2, 3])
def test_numba_disable_jit_gives_the_same_numbers(tmp_path, d):
    """The kernels run as plain Python under NUMBA_DISABLE_JIT=1 and draw the same numbers."""
    out = tmp_path / "nojit.npz"
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    src = str(Path(__file__).resolve().parents[2] / "src")
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    subprocess.run([sys.executable, "-c", _SCRIPT.format(d=d), str(out)], check=True, env=env,
                   timeout=300)
    mix = Mixture.create(d, 0.4, 1.5, 0.7, alpha=0.6)
    jit = run_replica(RunConfig(mix, particles=60, transient=1.0, blocks=2, block_length=1.0,
                                sample_interval=0.5, seed=5), 1)
    with np.load(out) as z:
        assert list(z["counts"]) == [jit.collisions, jit.candidates]
        assert jit.collisions > 50
        for key, val in jit.to_arrays().items():
            np.testing.assert_allclose(z[key], val, rtol=1e-10, atol=1e-13, err_msg=key)
