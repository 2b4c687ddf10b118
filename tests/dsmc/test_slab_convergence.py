"""Time-step and cell-size convergence of the slab DSMC (docs/segregation_dsmc.md,
"Convergence").

The observable is the heat flux q through an elastic one-component slab (d = 2, H = 5 mean
free paths, diffuse walls at T = 4 and 1), measured from the energy the walls exchange. The
converged value Q0 comes from the long runs of the docs (extrapolation of Delta z -> 0 and
Delta t -> 0). A scheme of order p has errors e(h)/e(h/2) = 2^p: the tests ask for a ratio
well above 2, the value of a first-order scheme.

The wall heat is accumulated over the streaming, which in the Strang step is centred on the
step boundary; it is the same for "stream dt, collide dt" repeated (the same sequence of
operations shifted by half a stream), so it tests the transport error of the collision and
streaming steps, not where the state is sampled. The sampled profiles must be taken at the
symmetric point (step boundary): the heat flux sampled from the particles in the bulk equals
the wall heat flux there to O(Delta t^2), while a sample taken right after the collision step
is low by about nu Delta t/2 (measured: -22 % at Delta t = 0.5, -11 % at 0.25, -5.7 % at
0.125, first order; docs).
"""

import numpy as np
import pytest

from granmix.dsmc.segregation import profiles
from granmix.dsmc.slab import SlabConfig, run_slab
from granmix.mixture import Mixture

#: q(Delta t, Delta z -> 0) of the set-up, from the docs' runs (about +-0.0007)
Q0 = 1.2666


def _heat_flux(time_step, cell_width, particles=2000, time=2000.0):
    """(wall heat flux, its block error, bulk heat flux sampled from the particles over
    1 < z < 4 relative to the wall heat flux minus 1)."""
    mix = Mixture.create(2, 0.5, 1.0, 1.0, alpha=1.0)
    cfg = SlabConfig(mix, (4.0, 1.0), height=5.0, particles=particles, time_step=time_step,
                     cell_width=cell_width, transient=20.0, block_length=time / 10, blocks=10,
                     bins=10, seed=11)
    res = run_slab(cfg)
    area_time = cfg.particles / cfg.height * res.block_time
    q = 0.5 * (res.walls[:, 0, :, 1].sum(-1) - res.walls[:, 1, :, 1].sum(-1)) / area_time
    q_bulk = float(profiles(res.bins.sum(0), res.samples.sum(), cfg)["q_z"][2:8].mean())
    return float(q.mean()), float(q.std(ddof=1) / np.sqrt(q.size)), q_bulk / q.mean() - 1.0


@pytest.mark.parametrize("kind, coarse, fine, fixed, min_ratio, time", [
    ("cell", 1.25, 0.625, 0.05, 2.5, 2000.0),
    # the step errors (0.023 and 0.008 of q) need the longer runs: at 2000 time units the
    # error of each q (0.0035) makes their ratio uncertain by about +-1.5
    ("step", 0.5, 0.25, 0.15625, 2.3, 16000.0),
])
def test_errors_fall_faster_than_first_order(kind, coarse, fine, fixed, min_ratio, time):
    if kind == "cell":
        (q1, e1, _), (q2, e2, _) = (_heat_flux(fixed, coarse, time=time),
                                    _heat_flux(fixed, fine, time=time))
    else:
        (q1, e1, rel1), (q2, e2, rel2) = (_heat_flux(coarse, fixed, time=time),
                                          _heat_flux(fine, fixed, time=time))
        # samples at the symmetric point: the bulk heat flux of the particles is the wall
        # heat flux (statistical error of rel about 0.0025 here; a sample after the
        # collision step would give rel = -0.22 and -0.11)
        assert abs(rel1) < 0.02 and abs(rel2) < 0.02, (rel1, rel2)
    err1, err2 = q1 - Q0, q2 - Q0
    assert err1 > 5 * e1  # the coarse error is resolved
    assert err2 > 0 and err1 / err2 > min_ratio, (q1, e1, q2, e2)
