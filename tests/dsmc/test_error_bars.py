"""Error bars that mean what they say (issue: DSMC right in every regime, item 3).

Many short, independent measurements of a case whose answer is known to 1e-6: elastic
self-diffusion of hard spheres, where the Sonine sequence converges (N = 8: 0.764215,
``granmix convergence --alpha 1 --max-order 8``; Pekeris-Alterman / Chapman-Cowling:
D[inf]/D[1] = 1.01896). Each measurement has the policy's run length and 20 blocks, so
its z-score (value - truth)/error follows Student's t with 19 degrees of freedom: mean 0,
standard deviation sqrt(19/17) = 1.057. Error bars off by a factor 1.5, or an estimator
biased by one error bar, fail the test.
"""

import math

import numpy as np
import pytest
from scipy import stats

from granmix.dsmc import measure
from granmix.dsmc.parallel import run_replicas
from granmix.dsmc.policy import plan_run
from granmix.mixture import Mixture

TRUTH = 0.764215  # elastic hard spheres, d = 3 (converged Sonine sequence)
MEASUREMENTS = 48
BLOCKS = 20


@pytest.fixture(scope="module")
def z_scores():
    """z of the MSD and Green-Kubo estimates of MEASUREMENTS independent replicas (one
    measurement each: 20 blocks of the policy's length, 2000 tagged particles)."""
    mix = Mixture.create(3, 0.5, alpha=1.0)
    plan = plan_run(mix, "mixture", (0, 1), particles=2000, replicas=1, seed=31,
                    blocks=BLOCKS)
    results = run_replicas(plan.config, range(MEASUREMENTS), workers=2)
    z = {"msd": [], "gk": []}
    for r in results:
        est = measure.diffusion([r], (0, 1))
        for key in z:
            assert est[key].n == BLOCKS
            z[key].append((est[key].value - TRUTH) / est[key].error)
    return {k: np.array(v) for k, v in z.items()}, plan


@pytest.mark.parametrize("estimator", ["msd", "gk"])
def test_z_scores_have_mean_zero_and_unit_spread(z_scores, estimator):
    z, plan = z_scores
    z = z[estimator]
    dof = BLOCKS - 1
    sd_expected = math.sqrt(dof / (dof - 2))
    n = z.size
    assert abs(z.mean()) < 3 * sd_expected / math.sqrt(n), z.mean()
    # the sample standard deviation of n draws of t_19 (kurtosis 6/(dof - 4) = 0.4)
    sd_of_sd = sd_expected * math.sqrt((1 + 0.5 * 6 / (dof - 4)) / (2 * (n - 1)))
    assert abs(z.std(ddof=1) - sd_expected) < 3 * sd_of_sd, z.std(ddof=1)
    # and the whole distribution: Kolmogorov-Smirnov against t_19
    assert stats.kstest(z, stats.t(dof).cdf).pvalue > 1e-3
    # the run length was the policy's: the window starts >= 10 correlation times in
    assert plan.choices["window"]["start_correlation_times"] >= 12 - 1e-9


def test_the_test_can_fail(z_scores):
    """Halving the error bars (or shifting the truth by one error bar) is detected."""
    z, _ = z_scores
    z = z["msd"]
    dof = BLOCKS - 1
    sd_expected = math.sqrt(dof / (dof - 2))
    n = z.size
    sd_of_sd = sd_expected * math.sqrt((1 + 0.5 * 6 / (dof - 4)) / (2 * (n - 1)))
    assert abs((2 * z).std(ddof=1) - sd_expected) > 3 * sd_of_sd
    assert abs((z + 1.0).mean()) > 3 * sd_expected / math.sqrt(n)
