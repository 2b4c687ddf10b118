"""Derive the closed form of D*[2]/D*[1] for self-diffusion (corrected eq. 3.30).

Development tool (needs sympy, not a runtime dependency). For mechanically equivalent
particles D* does not depend on x_1, so the tracer solution (3.32) applies at any x_1:

    D*[2]/D*[1] = 1 / (1 - omega_12* tau_11* / ((nu* - zeta*/2)(nu_11* - 3 zeta*/2)))

with every frequency from the closed forms of granmix.theory.collision (verified against
quadrature) at x_1 = 0, m_1 = m_2, sigma_1 = sigma_2, gamma = 1. The common prefactor
c = pi^{d/2-1}/Gamma(d/2) cancels. Run:  python tools/derive_self_diffusion.py
"""

import sympy as sp

from granmix.theory.collision import SpeciesView, auxiliary_polynomials

a, d = sp.symbols("alpha d", positive=True)
half = sp.Rational(1, 2)
# species view at x_1 = 0 (tracer 1 in gas 2), equal masses and sizes: theta = 2, mu = 1/2
s = SpeciesView(d=d, x_i=0, x_j=1, mu_ij=half, mu_ji=half, theta_i=2, theta_j=2, gamma_i=1,
             gamma_ij=1, s_i=1, alpha_ii=a, alpha_ij=a)
A, B, E, F = (sp.simplify(v) for v in auxiliary_polynomials(s))
t1 = t2 = sp.Integer(2)
ts = t1 + t2
one_a = 1 + a
# (each of the following is divided by c = pi^{d/2-1}/Gamma(d/2))
nu = 2 / d * one_a * sp.sqrt(ts / (t1 * t2)) * half                         # (b1), x_1 = 0
# (b13)/sqrt(pi)
zeta = 4 / d * half * sp.sqrt(ts / (t1 * t2)) * one_a * (1 - half * half * one_a * ts / t2)
tau11 = 1 / d * one_a * sp.sqrt(t2 / ts) / t1 ** sp.Rational(3, 2)           # (b2)
# (b4)
Delta12 = 2 / (d * (d + 2)) / half * one_a / sp.sqrt(ts) / (t1 * t2) ** sp.Rational(3, 2) * A
ratio = (t1 / (t2 * ts)) ** sp.Rational(3, 2)
nu11 = 1 / (d * (d + 2)) * half * one_a * ratio * (E - (d + 2) * ts / t1 * A)  # (b5), corrected
omega12 = Delta12 - zeta                                                     # (a32), gamma_1 = 1
r = sp.factor(sp.nsimplify(sp.simplify(
    1 / (1 - omega12 * tau11 / ((nu - zeta / 2) * (nu11 - 3 * zeta / 2))))))
print("D*[2]/D*[1] =", r)
num, den = sp.fraction(sp.together(r))
print("numerator   :", sp.expand(num))
print("denominator :", sp.expand(den))
for dd in (2, 3):
    print(f"d={dd}, alpha=1:", sp.nsimplify(r.subs({d: dd, a: 1})))
