"""Modified first Sonine approximation (paper Sec. 5, ref. GFM09): a test oracle.

:func:`modified_first_sonine` is eqs. (3.25)-(3.27) with the collision frequency and the HCS of
the reference distributions with fourth cumulants; it equals
``diffusion_coefficients(mixture, order=1, reference="hcs_cumulants")`` (tested), which is the
entry point to use. The HCS with cumulants is
:func:`granmix.theory.hcs_cumulants.hcs_with_cumulants`, the exact pair tables are
:mod:`granmix.quadrature.pair_tables`.

Derivation and choices: docs/modified_sonine.md.
"""

from .coefficients import ModifiedFirstSonine, modified_collision_frequency, modified_first_sonine

__all__ = ["ModifiedFirstSonine", "modified_first_sonine", "modified_collision_frequency"]
