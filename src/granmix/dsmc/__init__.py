"""Direct simulation Monte Carlo of the homogeneous inelastic Boltzmann equation (paper, Sec. 4).

* :mod:`granmix.dsmc.run` — one replica as a pure function (exact Poisson-clock DSMC),
* :mod:`granmix.dsmc.measure` — estimates with error bars (D* from MSD and Green-Kubo,
  T_1/T_2, a_2, zeta*),
* :mod:`granmix.dsmc.parallel` — replicas on a process pool or a Dask cluster,
* :mod:`granmix.dsmc.slab`, :mod:`granmix.dsmc.segregation` — the slab between two plates
  (thermal-diffusion segregation, Sec. 6: profiles and Lambda; docs/segregation_dsmc.md),
* :mod:`granmix.cli.dsmc` — the ``dsmc`` command group (``granmix dsmc ...``).

See docs/dsmc.md for the algorithm and the units.
"""

from .run import ReplicaResult, RunConfig, run_replica

__all__ = ["RunConfig", "ReplicaResult", "run_replica"]
