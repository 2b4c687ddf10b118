"""The DSMC adapter: cache keys, atomic cache files, DSMC against theory."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from granmix.figures import dsmc_points as dp


def _req(**kw):
    fields = {"dimension": 3, "alpha_11": 0.5, "alpha_22": 0.5, "alpha_12": 0.5,
              "scale": "quick", **kw}
    return dp.DSMCRequest("self", **fields)


def _record(req, value, error, **extra):
    return {"key": req.key(), "request": dp.asdict(req), "value": value, "error": error,
            "wall_s": 0.0, "status": "converged", **extra}


def test_key_depends_on_physics_scale_and_policy_version_only(monkeypatch):
    base = _req()
    assert base.key() == _req().key()
    for change in ({"alpha_12": 0.6}, {"dimension": 2}, {"scale": "full"}, {"kind": "tracer"}):
        assert replace(base, **change).key() != base.key()
    import granmix.dsmc.policy as policy

    key = base.key()
    monkeypatch.setattr(policy, "POLICY_VERSION", policy.POLICY_VERSION + 1)
    assert base.key() != key  # a new run-length policy: new points
    with pytest.raises(ValueError, match="kind must be"):
        dp.DSMCRequest("nonsense", 3)
    with pytest.raises(ValueError, match="scale must be one of"):
        dp.DSMCRequest("self", 3, scale="huge")


def test_cache_round_trip_is_instant_and_exact(tmp_path):
    req = _req()
    path = tmp_path / "dsmc" / f"{req.key()}.json"
    dp.atomic_write_json(path, _record(req, 1.25, 0.01))
    hit = dp.measure_diffusion(req, tmp_path)  # no simulation needed: cache hit
    assert (hit.value, hit.error, hit.source, hit.converged) == (1.25, 0.01, "cache", True)
    assert not list(path.parent.glob("*.tmp"))


def test_foreign_or_corrupt_cache_files_are_ignored(tmp_path):
    req = _req()
    path = tmp_path / "dsmc" / f"{req.key()}.json"
    path.parent.mkdir(parents=True)
    path.write_text("{ truncated")
    assert dp.read_cached(tmp_path, req) is None
    other = replace(req, alpha_12=0.9)
    path.write_text(json.dumps({**_record(req, 1, 0), "request": dp.asdict(other)}))
    assert dp.read_cached(tmp_path, req) is None


def test_ratio_series_propagates_errors(tmp_path):
    ref, pt = _req(alpha_11=1.0, alpha_22=1.0, alpha_12=1.0), _req()
    for r, v, e in ((ref, 2.0, 0.02), (pt, 3.0, 0.06)):
        dp.atomic_write_json(tmp_path / "dsmc" / f"{r.key()}.json", _record(r, v, e))
    val, err = dp.ratio_series([pt], ref, tmp_path)
    assert val[0] == pytest.approx(1.5)
    assert err[0] == pytest.approx(1.5 * (0.02**2 + 0.01**2) ** 0.5)


@pytest.mark.slow
def test_dsmc_self_diffusion_agrees_with_second_sonine(tmp_path):
    """Sec. 4, Fig. 1: 'the agreement between theory and simulation improves ... when the
    second Sonine approximation is considered'. Runs once granmix.dsmc is merged."""
    from granmix import self_diffusion_coefficient

    ref = _req(alpha_11=1.0, alpha_22=1.0, alpha_12=1.0, dimension=2)
    pt = _req(dimension=2)
    val, err = dp.ratio_series([pt], ref, tmp_path)
    second = self_diffusion_coefficient(2, 0.5, 2) / self_diffusion_coefficient(2, 1.0, 2)
    first = self_diffusion_coefficient(2, 0.5, 1) / self_diffusion_coefficient(2, 1.0, 1)
    assert abs(val[0] - second) < abs(val[0] - first) + 3 * err[0]


@pytest.mark.slow
def test_hcs_cumulants_against_dsmc(tmp_path):
    """Issue 4 item 3: the Sonine-theory cumulants against granmix DSMC (once merged).

    Measured once by hand with the dsmc branch (docs/figures.md): d = 3, x_1 = 0.2, mu = 4,
    alpha = 0.5: DSMC gamma = 2.3805(25), a_2,1 = 0.0996(13), a_2,2 = 0.0405(2); theory
    2.3787, 0.1115, 0.0452 (Maxwellian gamma 2.4106)."""
    from granmix import Mixture
    from granmix.theory.hcs_cumulants import hcs_with_cumulants

    m = Mixture.create(3, 0.2, 4.0, 1.0, alpha=0.5)
    r = dp.measure_hcs_cumulants(m, particles=100_000, replicas=2, cache_dir=tmp_path)
    assert r["status"] == "converged"
    h = hcs_with_cumulants(m)
    g, g_err = r["temperature_ratio"]
    # the cumulant-corrected gamma is closer to DSMC than the Maxwellian one
    assert abs(g - h.temperature_ratio) < abs(g - h.maxwellian_temperature_ratio)
    # linearized Sonine theory overestimates a_2 by ~10-15 % at alpha = 0.5
    for key, theory in (("a2_1", h.a2_1), ("a2_2", h.a2_2)):
        assert abs(r[key][0] / theory - 1) < 0.2


def _full_run_requests(monkeypatch):
    """Every DSMC request of a full `granmix reproduce`, without running it."""
    import granmix.figures.convergence as convergence
    from granmix.figures.reproduce import GROUPS

    seen = []

    def record(req, cache_dir=None):
        seen.append(req)
        return dp.DSMCPoint(1.0, 0.01, dp.asdict(req), 0.0, "test")

    monkeypatch.setattr(dp, "measure_diffusion", record)
    monkeypatch.setattr(convergence, "measure_diffusion", record)
    for name in ("self_diffusion", "tracer", "convergence"):
        GROUPS[name].compute(False, dsmc_cache=None)
    return list(dict.fromkeys(seen))


def test_every_full_run_point_is_shipped_and_meets_the_policy(monkeypatch):
    """The full `granmix reproduce` reads all its DSMC points from the shipped results, and
    each of them is a result by the run-length policy it was measured with: converged by
    its own diagnostics (which include no drift over the blocks), >= 10 blocks, the window
    >= 10 correlation times (of its own VACF) into a block, a transient of >= 10 pilot
    correlation times and >= 15 pilot relaxation times (where the pilot resolved one), run
    at the full scale, with estimator, kernel version and policy version recorded."""
    from granmix.dsmc.measure import MIN_BLOCKS, WINDOW_START
    from granmix.dsmc.policy import POLICY_VERSION, TRANSIENT_RELAXATIONS

    requests = _full_run_requests(monkeypatch)
    assert len(requests) >= 30
    assert {r.scale for r in requests} == {"full"}
    for req in requests:
        point = dp.read_shipped(req)
        assert point is not None, f"no shipped point for {req}"
        assert point.source == "shipped" and point.converged, point
        rec = point.record
        rl = rec["run_length"]
        where = f"{req}: {rl}"
        assert rec["reasons"] == [], where
        assert rl["policy_version"] == POLICY_VERSION, where
        assert rl["blocks"] >= MIN_BLOCKS and rec["blocks"] == rl["blocks"], where
        assert rl["window_start_correlation_times"] >= WINDOW_START, where
        s_tr = rl["transient_reduced_time"]
        assert s_tr >= WINDOW_START * rec["pilot_correlation_time"]["value"] - 1e-9, where
        assert rl["transient_correlation_times"] >= 0.9 * WINDOW_START, where  # own VACF
        if rl["transient_relaxation_times"] is not None:
            assert rl["transient_relaxation_times"] >= TRANSIENT_RELAXATIONS - 1e-9, where
        assert rec["particles"] == dp.SCALES["full"]["particles"], where
        assert rec["replicas"] == dp.SCALES["full"]["replicas"], where
        assert rec["estimator"] == "msd" and rec["kernel_version"] >= 3, where
        assert 0 < point.error < 2e-3 * abs(point.value), point


def test_shipped_points_are_used_unless_switched_off(tmp_path):
    shipped = sorted(dp.SHIPPED_DIR.glob("*.json"))
    assert shipped
    payload = json.loads(shipped[0].read_text())
    req = dp.DSMCRequest(**payload["request"])
    assert dp.measure_diffusion(req, tmp_path).source == "shipped"
    dp.use_shipped(False)
    try:
        assert dp.read_cached(tmp_path, req) is None  # would run DSMC: not called here
        assert dp._use_shipped is False
    finally:
        dp.use_shipped(True)


def test_a_point_that_is_not_converged_is_marked_in_the_figure_note(tmp_path):
    req = _req()
    dp.atomic_write_json(tmp_path / "dsmc" / f"{req.key()}.json",
                         {**_record(req, 1.0, 0.01), "status": "not converged",
                          "reasons": ["blocks too short"]})
    dp.describe_run("quick")  # reset the counters
    point = dp.measure_diffusion(req, tmp_path)
    assert not point.converged
    assert "1 NOT CONVERGED" in dp.describe_run("quick")


def test_a_stale_point_is_reported_kept_and_not_used(tmp_path, monkeypatch):
    """A point made under another run-length policy is never used, never deleted, and the
    recompute it leads to is announced (a warning naming the file and the versions, and the
    figure note)."""
    import granmix.dsmc.policy as policy

    req = _req()
    monkeypatch.setattr(policy, "POLICY_VERSION", policy.POLICY_VERSION - 1)
    old_key = req.key()
    stale = tmp_path / "dsmc" / f"{old_key}.json"
    dp.atomic_write_json(stale, {**_record(req, 1.0, 0.01), "policy_version":
                                 policy.POLICY_VERSION, "cache_version": dp.CACHE_VERSION})
    monkeypatch.undo()
    assert req.key() != old_key and dp.read_cached(tmp_path, req) is None
    [entry] = dp.stale_entries(req, tmp_path)
    assert entry["path"] == str(stale) and entry["policy_version"] == policy.POLICY_VERSION - 1

    class Simulated(Exception):
        pass

    def simulate(*args):
        raise Simulated

    monkeypatch.setattr(dp, "_simulate", simulate)
    dp.describe_run("quick")  # reset the counters
    with pytest.warns(RuntimeWarning, match=r"stale DSMC point kept, not used: .*policy "
                                            rf"{policy.POLICY_VERSION - 1}.*now "
                                            rf"{policy.POLICY_VERSION}"):
        with pytest.raises(Simulated):  # it goes on to measure the point anew
            dp.measure_diffusion(req, tmp_path)
    assert stale.exists()
    assert "1 stale stored point(s) kept, not used" in dp.describe_run("quick")
    assert dp.stale_entries(_req(alpha_12=0.9), tmp_path) == []  # other physics: not stale


@pytest.mark.parametrize("text", ["[1]", '"x"', "null", "3", '{"key": 1, "run_length": 5}'])
def test_valid_json_that_is_not_a_record_is_ignored(tmp_path, text):
    req = _req()
    for name in (f"{req.key()}.json", "other.json"):
        path = tmp_path / "dsmc" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    assert dp.read_cached(tmp_path, req) is None
    assert dp.stale_entries(req, tmp_path) == []


def test_a_stale_record_with_a_damaged_run_length_is_still_reported(tmp_path):
    req = _req()
    path = tmp_path / "dsmc" / "old.json"
    dp.atomic_write_json(path, {"key": "old", "request": dp.asdict(req), "run_length": 5})
    [entry] = dp.stale_entries(req, tmp_path)
    assert entry["path"] == str(path) and entry["policy_version"] is None
