"""Damaged run files of a resumed DSMC run are never used: a corrupt checkpoint, replica file
or plan.json is treated as absent and recomputed (giving the numbers of a straight run); a
sound checkpoint of another run is refused with one line. Every file of a run gets the mode
of an ordinary new file under the umask."""

import json
import os
import stat

import numpy as np
import pytest

from granmix.dsmc.run import RunConfig, _load_checkpoint, run_replica
from granmix.dsmc.study import _save_replica, load_replica, read_pilot
from granmix.mixture import Mixture, ParameterError

MIX = Mixture.create(3, 0.5, alpha=0.9)
CFG = RunConfig(MIX, particles=300, blocks=3, block_length=1.0, transient=1.0, seed=5)


class _Stop(Exception):
    pass


def _partial_checkpoint(path, stop_at=2):
    """A checkpoint as an interrupted run leaves it (after block ``stop_at - 1``)."""
    def progress(done, total):
        if done == stop_at:
            raise _Stop

    with pytest.raises(_Stop):
        run_replica(CFG, 0, checkpoint=str(path), progress=progress)
    assert _load_checkpoint(str(path), CFG, 0) is not None
    return path


@pytest.fixture(scope="module")
def straight():
    return run_replica(CFG, 0)


def _same(a, b):
    for k, v in a.to_arrays().items():
        np.testing.assert_array_equal(v, getattr(b, k), err_msg=k)
    assert a.collisions == b.collisions and a.reduced_time == b.reduced_time


def _damage(kind, path):
    """Damage the file at ``path`` in one of several ways."""
    if kind == "garbage":
        path.write_bytes(os.urandom(2000))
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "truncated":
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    elif kind in ("missing-array", "wrong-shape", "bad-meta"):
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
        if kind == "missing-array":
            arrays.pop(sorted(k for k in arrays if k != "meta")[0])
        elif kind == "wrong-shape":
            for k in arrays:
                if k not in ("meta", "sample_s"):
                    arrays[k] = arrays[k][..., :1]
        else:
            arrays["meta"] = np.array("{not json")
        with open(path, "wb") as fh:
            np.savez(fh, **arrays)
    else:
        raise AssertionError(kind)


KINDS = ["garbage", "empty", "truncated", "missing-array", "wrong-shape", "bad-meta"]


@pytest.mark.parametrize("kind", KINDS)
def test_a_corrupt_checkpoint_is_recomputed(tmp_path, straight, kind):
    cp = _partial_checkpoint(tmp_path / "c.npz")
    _damage(kind, cp)
    assert _load_checkpoint(str(cp), CFG, 0) is None
    _same(run_replica(CFG, 0, checkpoint=str(cp), resume=True), straight)


def test_a_sound_checkpoint_resumes_and_one_of_another_run_is_refused(tmp_path, straight):
    cp = _partial_checkpoint(tmp_path / "c.npz")
    with pytest.raises(ParameterError, match="belongs to a different run"):
        _load_checkpoint(str(cp), CFG, 1)
    _same(run_replica(CFG, 0, checkpoint=str(cp), resume=True), straight)


def test_a_checkpoint_at_the_block_start_resumes(tmp_path, straight):
    cp = _partial_checkpoint(tmp_path / "c.npz", stop_at=1)  # after the transient only
    _same(run_replica(CFG, 0, checkpoint=str(cp), resume=True), straight)


@pytest.mark.parametrize("kind", KINDS)
def test_a_corrupt_replica_file_is_absent(tmp_path, straight, kind):
    path = tmp_path / "r.npz"
    _save_replica(path, straight)
    _same(load_replica(path, CFG), straight)
    _damage(kind, path)
    assert load_replica(path, CFG) is None


@pytest.mark.parametrize("text", ["", "{", "[1, 2]", '"x"', '{"pilot_key": "k", "pilot": 3}',
                                  '{"pilot_key": "k", "pilot": {"nonsense": 1}}',
                                  '{"pilot_key": "k", "pilot": []}', "\udcff"])
def test_a_corrupt_plan_json_gives_no_pilot(tmp_path, text):
    path = tmp_path / "plan.json"
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    assert read_pilot(path, "k") is None


def test_run_files_have_the_mode_of_open(tmp_path, umask):
    """plan.json, result.json, series.npz, replicas and checkpoints (a tiny run)."""
    from granmix.dsmc.study import plan_measurement, run_measurement

    mask = umask
    plan = plan_measurement("hcs", MIX, particles=300, replicas=1, seed=1, blocks=2,
                            block_length=1.0, transient=1.0)
    run_measurement("hcs", plan, replicas=1, out=tmp_path / "run", workers=1)
    cp = _partial_checkpoint(tmp_path / "run" / "checkpoints" / "c.npz")
    files = [p for p in (tmp_path / "run").rglob("*") if p.is_file()]
    names = {p.name for p in files}
    assert {"plan.json", "result.json", "series.npz", "c.npz"} <= names
    assert any(p.parent.name == "replicas" for p in files)
    for p in files + [cp]:
        assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask, p
    json.loads((tmp_path / "run" / "result.json").read_text())
