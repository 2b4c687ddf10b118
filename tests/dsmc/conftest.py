import numpy as np
import pytest

from granmix.dsmc.run import RunConfig, build_system, start_block
from granmix.mixture import Mixture


def small_system(dimension, scheme, particles=40, seed=3):
    """A small, asymmetric system (unequal masses, sizes, restitution) at a block start."""
    x = 0.0 if scheme == "tracer" else 0.4
    mix = Mixture.create(dimension, x, 2.5, 0.6, alpha_11=0.7, alpha_22=0.5, alpha_12=0.9)
    cfg = RunConfig(mix, scheme=scheme, particles=particles)
    rng = np.random.default_rng(seed)
    sysm = build_system(cfg, rng)
    start_block(sysm)
    return sysm, rng


@pytest.fixture(params=[2, 3], ids=["d2", "d3"])
def dimension(request):
    return request.param


@pytest.fixture(params=["mixture", "tracer"])
def scheme(request):
    return request.param


def measured(command, mixture, *, particles, seed, replicas=1, **overrides):
    """A measurement as the ``granmix dsmc`` commands make it (pilot, run-length policy,
    verdict), run in this process: the summary of :func:`granmix.dsmc.study.summarize`."""
    from granmix.dsmc.run import run_replica
    from granmix.dsmc.study import plan_measurement, summarize

    plan = plan_measurement(command, mixture, particles=particles, replicas=replicas,
                            seed=seed, **overrides)
    results = [run_replica(plan.config, k) for k in range(replicas)]
    return summarize(command, plan, results)
