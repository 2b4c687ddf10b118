"""
Convergence of the Sonine orders
================================

The paper stops at the second Sonine approximation. granmix solves the same integral
equations to any order N (exact quadrature of the collision brackets), so one can watch
D*, D_p*, D'* and Λ converge, or fail to, as N grows, around the paper's Maxwellian reference
and around the HCS distributions with their fourth cumulants.
"""

# %%
# One point, six orders
# ---------------------
# :func:`granmix.convergence.convergence_table` evaluates one mixture point at the orders
# asked for; N = 1, 2 come from the closed forms, N ≥ 3 from the order-N Galerkin system.
import warnings

import matplotlib.pyplot as plt
import numpy as np

from granmix import Mixture, diffusion_coefficients
from granmix.convergence import convergence_table

orders = np.arange(1, 7)
self_diffusion = Mixture.create(3, 0.5, 1.0, 1.0, alpha=0.5)
table = convergence_table(self_diffusion, orders)
for row in table.to_rows():
    print(f"N = {row['order']}: D* = {row['D_star']:.6f}  D*/D*[1] = {row['D_ratio']:.4f}  "
          f"condition = {row['condition']:.3g}")

# %%
# Self-diffusion and a mixture, both references
# ---------------------------------------------
# The self-diffusion sequence oscillates and converges slowly under strong dissipation; the
# mixture x₁ = 0.2, m₁/m₂ = 0.5 (light species 1) converges to four digits. The DSMC value of
# the paper-scale check (docs/dsmc.md) is marked for the self-diffusion case. The cumulant
# reference is drawn to N = 5 here: its N = 6 tables take some 20 s to build the first time.
cases = {
    r"self-diffusion, $\alpha = 0.5$": (self_diffusion, 1.2856),
    r"$x_1 = 0.2$, $m_1/m_2 = 0.5$, $\alpha = 0.5$": (
        Mixture.create(3, 0.2, 0.5, 1.0, alpha=0.5), None),
}
fig, axes = plt.subplots(1, 2, figsize=(9, 3.8), layout="constrained")
for ax, (title, (mix, dsmc)) in zip(axes, cases.items()):
    for reference, marker, n_max in (("maxwellian", "o-", 6), ("hcs_cumulants", "s--", 5)):
        t = convergence_table(mix, orders[orders <= n_max], reference=reference)
        ax.plot(t.orders, t.D_star, marker, label=f"reference: {reference}")
    if dsmc is not None:
        ax.axhline(dsmc, color="k", lw=0.8, label="DSMC (paper scale)")
    ax.set_xlabel("Sonine order $N$")
    ax.set_ylabel("$D^*[N]$")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
axes[0].legend(fontsize=8)

# %%
# All four coefficients of the mixture
# ------------------------------------
# The ratios to the first Sonine value show how much each order changes; D_p* and D'* are
# the ones the second Sonine correction moves most.
mixture = cases[r"$x_1 = 0.2$, $m_1/m_2 = 0.5$, $\alpha = 0.5$"][0]
t = convergence_table(mixture, orders)
fig, ax = plt.subplots(figsize=(6, 3.8), layout="constrained")
for name, label in (("D_star", "$D^*$"), ("D_p_star", "$D_p^*$"),
                    ("D_prime_star", "$D'^*$"), ("thermal_diffusion_factor", r"$\Lambda$")):
    ax.plot(t.orders, t.ratio(name), "o-", label=label)
ax.set_xlabel("Sonine order $N$")
ax.set_ylabel("value / first Sonine value")
ax.legend()
ax.grid(alpha=0.3)
print("flags per order:", t.flags.tolist())

# %%
# Where the series diverges: the converged solution
# --------------------------------------------------
# At strong dissipation and disparate sizes the orders do not converge at all. For the
# equimolar mixture of Fig. 13 with σ₁/σ₂ = 5, m₁/m₂ = 2 and α = 0.5, Λ alternates in sign
# with growing amplitude; the second Sonine value (the paper's) is negative, a reverse
# Brazil-nut effect. The converged solution (``order="converged"``, docs/converged.md), which
# solves the same equations on a speed grid whose answer converges with its resolution,
# gives a clearly positive Λ: the sign change of Fig. 13 is an artefact of the truncation
# (docs/figures.md, "What the converged solution changes"). It takes a few seconds.
fig13 = Mixture.create(3, 0.5, 2.0, 5.0, alpha=0.5)
with warnings.catch_warnings():
    warnings.simplefilter("ignore", RuntimeWarning)  # orders >= 5 are flagged (unstable)
    t = convergence_table(fig13, np.arange(1, 5))
    converged = float(diffusion_coefficients(fig13, order="converged").Lambda)
print("Lambda[N], N = 1..4:", np.round(t.thermal_diffusion_factor, 4).tolist())
print(f"converged Lambda: {converged:.4f}")
fig, ax = plt.subplots(figsize=(6, 3.8), layout="constrained")
ax.plot(t.orders, t.thermal_diffusion_factor, "o-", label="Sonine order $N$")
ax.axhline(converged, color="k", lw=1.2, ls="-.", label="converged")
ax.axhline(0, color="0.6", lw=0.6)
ax.set_xlabel("Sonine order $N$")
ax.set_ylabel(r"$\Lambda$")
ax.set_title(r"$x_1 = 0.5$, $m_1/m_2 = 2$, $\sigma_1/\sigma_2 = 5$, $\alpha = 0.5$", fontsize=10)
ax.legend()
ax.grid(alpha=0.3)

# %%
# The same table from the command line::
#
#     granmix convergence --mole-fraction 0.2 --mass-ratio 0.5 --alpha 0.5 --max-order 6
