"""
Coefficients of a mixture and a BNE/RBNE phase diagram
======================================================

The diffusion coefficients D*, D_p*, D'* (eq. 3.23) and the thermal diffusion factor
Λ = D'*/(x₁x₂D*) (eq. 6.3) of a granular binary mixture, in the first and second Sonine
approximations, as functions of the coefficient of restitution; then the phase diagram of
the segregation: where in the (σ₁/σ₂, m₁/m₂) plane the large particles rise (Brazil-nut
effect, Λ > 0) or sink (reverse Brazil-nut effect, Λ < 0).
"""

# %%
# A mixture, and a grid of them
# -----------------------------
# :class:`granmix.Mixture` holds the six reduced parameters; every field may be an array and
# they broadcast, so one call evaluates a whole grid. Here: spheres (d = 3), 20 % of species
# 1, four times heavier than species 2 and of the same size, with a common coefficient of
# restitution α from 0.5 to 1.
import matplotlib.pyplot as plt
import numpy as np

from granmix import Mixture, evaluate_both

alpha = np.linspace(0.5, 1.0, 51)
mix = Mixture.create(dimension=3, mole_fraction=0.2, mass_ratio=4.0, alpha=alpha)
first, second = evaluate_both(mix)  # first and second Sonine, one HCS solve
print(f"alpha = 0.5: D* = {first.D_star[0]:.4f} (first), {second.D_star[0]:.4f} (second)")
print(f"alpha = 0.5: Lambda = {first.Lambda[0]:.4f} (first), {second.Lambda[0]:.4f} (second)")
print("temperature ratio T1/T2 of the HCS at alpha = 0.5:",
      round(float(second.hcs.temperature_ratio[0]), 4))

# %%
# The four coefficients against α
# -------------------------------
# The results are arrays of the mixture's shape; ``flags`` is 0 where the theory has a
# stable normal solution (it is here, everywhere).
assert not first.flags.any() and not second.flags.any()
fig, axes = plt.subplots(2, 2, figsize=(8, 6), sharex=True, layout="constrained")
for ax, name, label in zip(axes.flat, ("D_star", "D_p_star", "D_prime_star", "Lambda"),
                           ("$D^*$", "$D_p^*$", "$D'^*$", r"$\Lambda$")):
    ax.plot(alpha, getattr(first, name), "--", label="first Sonine")
    ax.plot(alpha, getattr(second, name), "-", label="second Sonine")
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
for ax in axes[1]:
    ax.set_xlabel(r"coefficient of restitution $\alpha$")
axes[0, 0].legend()
fig.suptitle(r"$d = 3$, $x_1 = 0.2$, $m_1/m_2 = 4$, $\sigma_1 = \sigma_2$")

# %%
# The phase diagram of the segregation
# ------------------------------------
# :func:`granmix.segregation_diagram.phase_diagram` evaluates Λ on a grid of diameter ratio
# (linear) and mass ratio (logarithmic) in one vectorized call and traces Λ = 0 by marching
# squares. A coarse grid of 120 × 120 points is enough to see the boundary (the paper's
# Fig. 14 uses x₁ = 0.1 and 0.5, α = 0.8).
from granmix.segregation_diagram import phase_diagram  # noqa: E402

diagrams = phase_diagram(mole_fraction=0.1, alpha_11=0.8, alpha_22=0.8, alpha_12=0.8,
                         diameter_ratio_range=(1.0, 5.0), mass_ratio_range=(0.05, 10.0),
                         resolution=120)
second_diagram = diagrams[2]
print("grid:", second_diagram.Lambda.shape, "| BNE points:",
      int((second_diagram.regime == 1).sum()), "| RBNE points:",
      int((second_diagram.regime == -1).sum()))

fig, ax = plt.subplots(figsize=(6, 4.5), layout="constrained")
omega, mu = second_diagram.diameter_ratio, second_diagram.mass_ratio
ax.pcolormesh(omega, mu, second_diagram.regime, cmap="coolwarm", vmin=-1.5, vmax=1.5,
              shading="nearest", alpha=0.35)
for order, style in ((1, "--"), (2, "-")):
    for k, piece in enumerate(diagrams[order].boundaries):
        ax.plot(piece[:, 0], piece[:, 1], style, color="k",
                label=("first" if order == 1 else "second") + " Sonine" if k == 0 else None)
ax.set_yscale("log")
ax.set_xlabel(r"$\sigma_1/\sigma_2$")
ax.set_ylabel(r"$m_1/m_2$")
ax.text(4.0, 5.0, "BNE", ha="center")
ax.text(1.6, 0.1, "RBNE", ha="center")
ax.legend(loc="lower right")
ax.set_title(r"$\Lambda = 0$: $x_1 = 0.1$, $\alpha = 0.8$, $d = 3$")

# %%
# The same from the command line::
#
#     granmix coefficients --mole-fraction 0.2 --mass-ratio 4 --alpha 0.5:1:6
#     granmix segregation --alpha 0.8 --mole-fraction 0.1 --phase-diagram phase.png
