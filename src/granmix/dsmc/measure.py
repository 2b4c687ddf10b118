r"""Estimates with statistical error bars, and the diagnostics that decide whether they are results.

Error bars: every measurement block (of every replica) gives one estimate of each quantity.
The run-length policy (:mod:`granmix.dsmc.policy`) makes blocks 20 velocity-correlation
times long and the fitting window starts 10 correlation times after the block start, so the
block estimates are independent to exp(-10) and the error is the standard error of their
mean, ``std(ddof=1)/sqrt(n_blocks)`` with ``n_blocks - 1`` degrees of freedom (at least 10
blocks; :func:`assess` flags fewer). :func:`lag1_correlation` reports the correlation of
consecutive blocks as a check of independence; with two or more replicas
:func:`replica_spread` gives the error from the scatter of replica means alone.

Diffusion (self-diffusion with mechanically equivalent particles, or a tracer), in the reduced
units of :mod:`granmix.dsmc.run` (rho: displacement times nu_0/v_th, c: velocity over v_th),
over the window [L/2, L] of a block of length L:

* MSD, eq. (4.1): D*_MSD = [<rho^2>(L) - <rho^2>(L/2)] / (d L/2), and the same over the two
  halves of the window, [L/2, 3L/4] ("early") and [3L/4, L] ("late"); their paired
  difference is the window-dependence test;
* Green-Kubo, D*_GK = (2/d) int_0^S <c(0).c(s)> ds = (2/d)<c(0).rho(S)>, averaged over
  S in [L/2, L] (the time integral of the VACF is done exactly along each trajectory,
  because d rho/ds = c);
* real time, eq. (4.1) in physical time with the measured temperature:
  D* = [<rho^2>(t_L) - <rho^2>(t_{L/2})] / (d int nu_0(T(t)) dt), the integral done by
  quadrature of the sampled T(t) (1/sqrt(T) linear in t between samples, exact for Haff's
  law). It uses the physical clock and the particles' temperature only, not the reduced
  time of the kernel, so in ``time="real"`` runs it checks the time map.

HCS: gamma = T_1/T_2 and a_2,i = d<V^4>/((d+2)<V^2>^2) - 1 per species averaged over the
samples of a block; zeta* = -ln(T(L)/T(0))/L per block (eq. 2.8 with no gradients,
dT/ds = -zeta* T).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

from .run import ReplicaResult

__all__ = ["Estimate", "block_estimate", "diffusion", "diffusion_blocks", "hcs",
           "lag1_correlation", "replica_spread", "time_series", "correlation_time",
           "trend", "assess", "MIN_BLOCKS", "WINDOW_START", "SIGNIFICANCE",
           "VACF_RESOLVED", "weighted_mean"]

#: fewest blocks whose standard error is trusted (9 degrees of freedom)
MIN_BLOCKS = 10
#: the fitting window must start this many velocity-correlation times after the block start
WINDOW_START = 10.0
#: two-sided p-value below which a window dependence or a trend is significant
SIGNIFICANCE = 1e-3
#: the VACF is resolved once it has decayed below this fraction of its initial value
VACF_RESOLVED = 0.05


@dataclass(frozen=True)
class Estimate:
    """A measured value with its standard error over ``n`` independent blocks."""

    value: float
    error: float
    n: int

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def p_value(self) -> float:
        """Two-sided p-value of ``value == 0`` (Student t with n - 1 degrees of freedom)."""
        if self.n < 2 or not (self.error > 0):
            return math.nan if not (self.error == 0 and self.value == 0) else 1.0
        return float(2 * stats.t.sf(abs(self.value / self.error), self.n - 1))

    def __format__(self, spec: str) -> str:
        spec = spec or ".4g"
        return f"{self.value:{spec}} ± {self.error:.2g}"


def block_estimate(values: ArrayLike) -> Estimate:
    """Mean and standard error of independent block values (NaN error for fewer than 2)."""
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    if v.size == 0:
        return Estimate(math.nan, math.nan, 0)
    err = float(np.std(v, ddof=1) / math.sqrt(v.size)) if v.size > 1 else math.nan
    return Estimate(float(np.mean(v)), err, int(v.size))


def weighted_mean(values: ArrayLike, errors: ArrayLike) -> tuple[float, float, float]:
    """Inverse-variance weighted mean of independent measurements with standard errors:
    ``(mean, its error 1/sqrt(sum w), chi^2 of the values about it)``, w = 1/error^2 (chi^2
    has len - 1 degrees of freedom). Raises ValueError for no values, unequal lengths or an
    error that is not a finite number > 0."""
    v = np.asarray(values, dtype=float).ravel()
    e = np.asarray(errors, dtype=float).ravel()
    if v.size == 0 or v.size != e.size:
        raise ValueError(f"weighted_mean needs as many errors as values, at least one; got "
                         f"{v.size} values and {e.size} errors")
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(e)) and np.all(e > 0)):
        raise ValueError("weighted_mean needs finite values and finite errors > 0")
    w = 1.0 / e ** 2
    mean = float(np.sum(w * v) / np.sum(w))
    return mean, float(1.0 / math.sqrt(np.sum(w))), float(np.sum(w * (v - mean) ** 2))


def lag1_correlation(per_replica_blocks: Sequence[np.ndarray]) -> float:
    """Correlation coefficient of consecutive block values (pooled over replicas)."""
    x: list[float] = []
    y: list[float] = []
    for v in per_replica_blocks:
        v = np.asarray(v, dtype=float)
        x.extend(v[:-1])
        y.extend(v[1:])
    if len(x) < 3 or np.std(x) == 0 or np.std(y) == 0:
        return math.nan
    return float(np.corrcoef(x, y)[0, 1])


def replica_spread(per_replica_blocks: Sequence[np.ndarray]) -> Estimate:
    """Error from the scatter of the replica means (independent of the block assumption)."""
    return block_estimate([np.mean(v) for v in per_replica_blocks])


def trend(per_replica_blocks: Sequence[np.ndarray]) -> Estimate:
    """Slope of the block values against the block index (per block), pooled over replicas
    after removing each replica's mean: a drift left by a too short transient shows here.
    ``n`` is the number of blocks; the error has n - 1 - replicas degrees of freedom."""
    xs, ys = [], []
    for v in per_replica_blocks:
        v = np.asarray(v, dtype=float)
        if v.size < 2:
            continue
        k = np.arange(v.size, dtype=float)
        xs.append(k - k.mean())
        ys.append(v - v.mean())
    if not xs:
        return Estimate(math.nan, math.nan, 0)
    x, y = np.concatenate(xs), np.concatenate(ys)
    dof = x.size - 1 - len(xs)
    sxx = float(x @ x)
    if dof < 1 or sxx == 0:
        return Estimate(math.nan, math.nan, int(x.size))
    slope = float(x @ y) / sxx
    resid = y - slope * x
    return Estimate(slope, math.sqrt(float(resid @ resid) / dof / sxx), int(x.size))


def _trend_p(est: Estimate, replicas: int) -> float:
    dof = est.n - 1 - replicas
    if dof < 1 or not (est.error > 0):
        return math.nan
    return float(2 * stats.t.sf(abs(est.value / est.error), dof))


def correlation_time(s: np.ndarray, C: np.ndarray) -> dict:
    r"""Velocity correlation time of a normalized VACF C(s) = <c(0).c(s)>/<c(0).c(0)>.

    ``integral``: int_0^inf C ds over the samples (C(0) = 1) up to the first sample below
    ``VACF_RESOLVED`` (C interpolated exponentially between samples where both are positive,
    so an exponential VACF is integrated exactly; linearly otherwise) plus the exponential
    tail beyond it;
    ``exponential``: -1/slope of ln C fitted where VACF_RESOLVED < C < 0.5 (the decay rate
    of the slowest mode, which sets the bias of a fitting window); ``value``: the larger
    of the two; ``resolved``: whether C fell below VACF_RESOLVED within the data (if not,
    ``value`` is only a lower bound). For an exponential VACF, D* = gamma_1 tau
    (docs/dsmc.md).
    """
    s = np.concatenate([[0.0], np.asarray(s, dtype=float)])
    C = np.concatenate([[1.0], np.asarray(C, dtype=float)])
    below = np.nonzero(C < VACF_RESOLVED)[0]
    resolved = below.size > 0
    k = int(below[0]) if resolved else C.size - 1
    fit = (C > VACF_RESOLVED) & (C < 0.5) & (np.arange(C.size) <= k)
    if np.count_nonzero(fit) < 2:  # decays within a sample or two: use the points around
        fit = np.zeros(C.size, dtype=bool)
        fit[max(k - 1, 0):k + 1] = True
        fit &= C > 0
    tau_exp = math.nan
    if np.count_nonzero(fit) >= 2:
        slope = np.polyfit(s[fit], np.log(C[fit]), 1)[0]
        if slope < 0:
            tau_exp = -1.0 / slope
    tail = C[k] * tau_exp if (math.isfinite(tau_exp) and C[k] > 0) else 0.0
    ca, cb, ds = C[:k], C[1:k + 1], np.diff(s[:k + 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        logmean = np.where((ca > 0) & (cb > 0) & (np.abs(ca - cb) > 1e-12 * np.abs(ca)),
                           (ca - cb) / np.log(ca / cb), 0.5 * (ca + cb))
    tau_int = float(np.sum(ds * logmean) + tail)
    value = max(tau_int, tau_exp) if math.isfinite(tau_exp) else tau_int
    return {"value": float(value), "integral": tau_int, "exponential": float(tau_exp),
            "resolved": bool(resolved)}


def _species_weights(result: ReplicaResult, species: Sequence[int]) -> np.ndarray:
    n = np.array(result.species_counts, dtype=float)
    w = np.zeros(2)
    w[list(species)] = n[list(species)]
    return w / w.sum()


def _dimension(result: ReplicaResult) -> int:
    return int(result.config["mixture"]["dimension"])


def windows(result: ReplicaResult) -> tuple[int, int, int]:
    """Sample indices of S = L/2, 3L/4 and L: the fitting window [L/2, L] and its halves."""
    K = result.sample_s.size
    return K // 2 - 1, (3 * K) // 4 - 1, K - 1


def _haff_integral(t: np.ndarray, log_T: np.ndarray) -> np.ndarray:
    """int sqrt(T(t)/T(0)) dt between consecutive samples, with 1/sqrt(T) linear in t
    (exact for Haff's law T = T0/(1 + t/t0)^2); t, log_T are [block, sample]."""
    u = np.exp(-0.5 * log_T)
    dt = np.diff(t, axis=-1)
    du = np.diff(u, axis=-1)
    ua = u[..., :-1]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        ratio = np.where(np.abs(du) > 1e-12 * ua, np.log1p(du / ua) / du, 1.0 / ua)
    return dt * ratio


def diffusion_blocks(result: ReplicaResult, species: Sequence[int]) -> dict[str, np.ndarray]:
    """Per-block D* estimates of one replica for the particles of ``species`` together:
    ``msd`` ([L/2, L]), ``msd_early`` ([L/2, 3L/4]), ``msd_late`` ([3L/4, L]), ``gk``,
    ``gk_plateau_drift`` and ``real_time`` (module docstring)."""
    d = _dimension(result)
    w = _species_weights(result, species)
    msd = result.msd @ w  # [block, sample]
    gk = result.gk @ w
    h, q, e = windows(result)
    S = result.sample_s

    def slope(i, j):
        return (msd[:, j] - msd[:, i]) / (d * (S[j] - S[i])) if j > i else \
            np.full(msd.shape[0], np.nan)

    # real time: the samples from L/2 to L, physical time and measured temperature only
    seg = _haff_integral(result.time[:, h:e + 1], result.log_temperature[:, h:e + 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        real = (msd[:, e] - msd[:, h]) / (d * seg.sum(axis=1))
    return {"msd": slope(h, e), "msd_early": slope(h, q), "msd_late": slope(q, e),
            "gk": 2.0 / d * gk[:, h:].mean(axis=1),
            "gk_plateau_drift": 2.0 / d * (gk[:, e] - gk[:, h]),
            "real_time": np.where(np.isfinite(real), real, np.nan)}


def vacf_curve(results: Sequence[ReplicaResult], species: Sequence[int]) -> np.ndarray:
    """The normalized VACF C(S_k) = <c(0).c(S_k)>/<c(0).c(0)> averaged over all blocks."""
    num = np.concatenate([r.vacf @ _species_weights(r, species) for r in results])
    den = np.concatenate([r.vacf0 @ _species_weights(r, species) for r in results])
    return num.mean(axis=0) / den.mean()


def diffusion(results: Sequence[ReplicaResult], species: Sequence[int]) -> dict:
    """D* from the MSD, Green-Kubo and real time, with error bars, and their diagnostics:
    ``window_dependence`` (late minus early half of the window, paired by block),
    ``msd_minus_gk`` (paired), ``correlation_time`` (of the measured VACF, in 1/nu_0) and
    ``window_start_correlation_times`` (L/2 over it), ``trend`` (drift over the blocks)."""
    per = [diffusion_blocks(r, species) for r in results]
    out: dict = {}
    for key in ("msd", "gk", "real_time", "msd_early", "msd_late"):
        vals = [p[key] for p in per]
        out[key] = block_estimate(np.concatenate(vals))
        if key in ("msd", "gk"):
            out[key + "_lag1_correlation"] = lag1_correlation(vals)
            out[key + "_replica_spread"] = replica_spread(vals) if len(vals) > 1 else None
    out["window_dependence"] = block_estimate(np.concatenate(
        [p["msd_late"] - p["msd_early"] for p in per]))
    out["msd_minus_gk"] = block_estimate(np.concatenate([p["msd"] - p["gk"] for p in per]))
    out["gk_plateau_drift"] = block_estimate(np.concatenate([p["gk_plateau_drift"] for p in per]))
    out["trend"] = trend([p["msd"] for p in per])
    tau = correlation_time(results[0].sample_s, vacf_curve(results, species))
    out["correlation_time"] = tau
    h, _, _ = windows(results[0])
    out["window_start_correlation_times"] = float(results[0].sample_s[h] / tau["value"])
    return out


def hcs(results: Sequence[ReplicaResult]) -> dict:
    """Temperature ratio T_1/T_2, a_2 of each species and zeta*, with error bars, and the
    drift of T_1/T_2 over the blocks (``temperature_ratio_trend``)."""
    L = results[0].sample_s[-1]
    gam, a2_1, a2_2, zeta = [], [], [], []
    with np.errstate(invalid="ignore", divide="ignore"):
        for r in results:
            T = r.temperature  # [block, sample, species]
            gam.append((T[..., 0] / T[..., 1]).mean(axis=1))
            a2_1.append(r.a2[..., 0].mean(axis=1))
            a2_2.append(r.a2[..., 1].mean(axis=1))
            zeta.append(-r.log_temperature[:, -1] / L)
    return {
        "temperature_ratio": block_estimate(np.concatenate(gam)),
        "a2_1": block_estimate(np.concatenate(a2_1)),
        "a2_2": block_estimate(np.concatenate(a2_2)),
        "zeta_star": block_estimate(np.concatenate(zeta)),
        "zeta_star_lag1_correlation": lag1_correlation(zeta),
        "temperature_ratio_trend": trend(gam),
        "zeta_star_trend": trend(zeta),
    }


def assess(results: Sequence[ReplicaResult], estimates: dict) -> dict:
    """Whether the estimates are results: ``{"converged": bool, "reasons": [...]}``.

    A run is *not converged* (and its numbers are not results) if

    * it has fewer than ``MIN_BLOCKS`` blocks (the error bar is not reliable),
    * the HCS drifts over the blocks (a trend of T_1/T_2 or zeta* with p < SIGNIFICANCE:
      the transient was too short),
    * for diffusion: the window starts less than ``WINDOW_START`` correlation times (of the
      measured VACF) into the block, or the VACF has not decayed within the block, or the
      two halves of the window give significantly different D* (p < SIGNIFICANCE), or D*
      drifts over the blocks.

    ``estimates`` is ``{"hcs": hcs(results), "diffusion": diffusion(...)}`` (the latter
    optional).
    """
    reasons = []
    nblocks = sum(r.msd.shape[0] for r in results)
    replicas = len(results)
    if nblocks < MIN_BLOCKS:
        reasons.append(f"only {nblocks} blocks (at least {MIN_BLOCKS} are needed for a "
                       "reliable error bar)")
    h = estimates["hcs"]
    for key, name in (("temperature_ratio_trend", "T1/T2"), ("zeta_star_trend", "zeta*")):
        p = _trend_p(h[key], replicas)
        if p < SIGNIFICANCE:
            reasons.append(f"{name} drifts over the blocks ({h[key]:.3g} per block, "
                           f"p = {p:.1g}): the transient was too short")
    D = estimates.get("diffusion")
    if D is not None:
        tau = D["correlation_time"]
        start = D["window_start_correlation_times"]
        if not tau["resolved"]:
            reasons.append("the velocity autocorrelation has not decayed within a block "
                           f"(correlation time > {tau['value']:.3g}/nu_0): blocks too short")
        elif start < WINDOW_START:
            reasons.append(f"the fitting window starts {start:.3g} correlation times into "
                           f"the block (tau = {tau['value']:.3g}/nu_0; at least "
                           f"{WINDOW_START:g} are needed): blocks too short")
        wd = D["window_dependence"]
        if wd.p_value < SIGNIFICANCE:
            reasons.append(f"D* depends on the fitting window: late - early half = "
                           f"{wd:.3g} (p = {wd.p_value:.1g})")
        p = _trend_p(D["trend"], replicas)
        if p < SIGNIFICANCE:
            reasons.append(f"D* drifts over the blocks ({D['trend']:.3g} per block, "
                           f"p = {p:.1g})")
    return {"converged": not reasons, "reasons": reasons}


def time_series(results: Sequence[ReplicaResult], species: Sequence[int]) -> dict[str, np.ndarray]:
    """Block-averaged curves: MSD, D*(S) of eq. (4.1), Green-Kubo running integral, VACF."""
    d = _dimension(results[0])
    S = results[0].sample_s
    msd = np.concatenate([r.msd @ _species_weights(r, species) for r in results])
    gk = np.concatenate([r.gk @ _species_weights(r, species) for r in results])
    vacf = np.concatenate([r.vacf @ _species_weights(r, species) for r in results])
    vacf0 = np.concatenate([r.vacf0 @ _species_weights(r, species) for r in results])
    Sfull = np.concatenate([[0.0], S])
    msd_full = np.concatenate([np.zeros((msd.shape[0], 1)), msd], axis=1)
    d_of_s = np.diff(msd_full, axis=1) / (d * np.diff(Sfull))  # eq. (4.1), per block
    nb = msd.shape[0]

    def mean_err(a):
        return a.mean(axis=0), (a.std(axis=0, ddof=1) / math.sqrt(nb) if nb > 1
                                else np.full(a.shape[1], np.nan))

    out = {"s": S}
    for name, arr in (("msd", msd), ("D_star_eq_4_1", d_of_s), ("D_star_green_kubo", 2.0 / d * gk),
                      ("vacf", vacf)):
        out[name], out[name + "_error"] = mean_err(arr)
    out["vacf_0"] = vacf0.mean()
    tr = results[0]
    out["transient_s"] = tr.transient_s
    out["transient_temperature"] = np.mean([r.transient_temperature for r in results], axis=0)
    out["transient_a2"] = np.mean([r.transient_a2 for r in results], axis=0)
    return out
