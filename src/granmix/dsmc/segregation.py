r"""Thermal-diffusion segregation from the slab DSMC: profiles, Lambda, verdict, files.

From the block sums of :func:`granmix.dsmc.slab.run_slab`:

* **profiles** per sampling bin (:func:`profiles`): n_1, n_2 (units of the mean density n_0),
  x_1, T_1, T_2 and T (eq. 2.5: T = sum n_i T_i / n, peculiar velocities relative to the
  local mass-averaged velocity u_z), the kinetic P_zz, the scalar p = nT, the heat flux q_z
  (sum (m_i/2) V^2 V_z) and u_z; the values from the pooled sums, the errors the standard
  error over the blocks;
* **Lambda** (eq. 6.1, -Lambda d ln T/dz = d ln(n_1/n_2)/dz): minus the least-squares slope
  of ln(n_1/n_2) against ln T over the bins of the bulk window (away from the Knudsen layers
  at the plates), computed on the pooled profiles; its error is the delete-one-block
  jackknife (so the nonlinear ln of noisy counts adds no bias of its own), widened for the
  correlation of consecutive blocks (:func:`correlation_factor`);
* **diagnostics** (:func:`steady_state`, :func:`knudsen`): the net flux of each species and
  the energy balance (heat given by the walls minus the collisional loss) are zero within
  their block errors, the block values do not drift (trend), the kinetic P_zz is uniform
  (or hydrostatic, with gravity), the local Knudsen numbers lambda_local abs(d ln T/dz) and
  lambda_local abs(d ln x_1/dz) are small along the window;
* the **theory** at the bulk mole fraction: Lambda in the first and second Sonine
  approximations and the converged order-N value (:func:`granmix.diffusion_coefficients`);
* with **gravity** (:func:`gravity_segregation`): the slope of ln(n_1/n_2) against z, which
  species rises, and the Navier-Stokes prediction of that slope, -Lambda d ln T/dz -
  Lambda_p d ln p/dz (Lambda_p = D_p*/(x_1 x_2 D*), :func:`predicted_slope`), from the
  measured gradients. The fit of Lambda is then not the thermal diffusion factor (it holds
  the pressure-diffusion term too); ``result.json`` says so.

:func:`run_segregation` runs (or resumes) a slab and writes ``profiles.csv`` and
``result.json`` atomically (:mod:`granmix.io`).
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy import stats

from .. import __version__
from ..io import atomic_write_json, atomic_write_text, make_folder
from ..mixture import Mixture
from ..theory.diffusion import diffusion_coefficients
from . import _slab_kernels as SK
from .measure import SIGNIFICANCE, Estimate, block_estimate, lag1_correlation, trend
from .slab import (
    SLAB_KERNEL_VERSION,
    SlabConfig,
    SlabResult,
    diffusion_time_estimate,
    run_slab,
)

__all__ = ["profiles", "fit_lambda", "bulk_window", "knudsen", "steady_state", "summarize",
           "run_segregation", "profile_rows", "KNUDSEN_LAYER", "KNUDSEN_MAX",
           "SONINE_ORDER", "PROFILE_FIELDS", "ESTIMATOR", "correlation_factor",
           "CORRELATION_CLIP", "gravity_segregation", "predicted_slope", "RISES_ERRORS",
           "ou_block_correlation", "correlation_floor"]

#: mean free paths (local, at each wall) left out of the fit window on each side
KNUDSEN_LAYER = 3.0
#: largest local Knudsen number along the window for a Navier-Stokes state
KNUDSEN_MAX = 0.1
#: the highest Sonine order quoted next to the converged solution (docs/theory.md); the
#: DSMC is compared with the converged solution (docs/converged.md)
SONINE_ORDER = 6
#: fewest bins in a fit window
MIN_WINDOW_BINS = 4
#: with gravity, a species "rises" when the slope of ln(n_1/n_2) is this many errors from 0
RISES_ERRORS = 3.0
ESTIMATOR = ("least-squares slope of ln(n1/n2) against ln T over the bins of the bulk "
             "window of the time-averaged profiles, Lambda = -slope (eq. 6.1); error: "
             "delete-one-block jackknife widened by sqrt((1 + r)/(1 - r)), r the "
             "bias-corrected lag-1 correlation of the jackknife pseudo-values, at least "
             "that of the slowest concentration mode's block means, clipped to [0, 0.9]")

PROFILE_FIELDS = ("n_1", "n_2", "x_1", "ln_n1_over_n2", "T_1", "T_2", "T", "p_zz", "p",
                  "q_z", "u_z", "flux_1", "flux_2")


def profiles(bins: np.ndarray, samples, config: SlabConfig) -> dict[str, np.ndarray]:
    """Profiles from sample sums ``bins[..., k, i, :]`` (any leading axes, e.g. blocks) taken
    over ``samples`` samples (shaped as the leading axes), in the units of
    :mod:`granmix.dsmc.slab`. Keys: :data:`PROFILE_FIELDS` (flux_i = n_i u_{i,z})."""
    b = np.asarray(bins, dtype=float)
    s = np.asarray(samples, dtype=float)[..., None]  # against [..., bin]
    m = config.masses
    d = config.dimension
    scale = config.nbins / float(config.particles)  # (particles in a bin per sample) -> n/n_0
    cnt = b[..., SK.COUNT]
    vz, vz2, v2, v2vz = (b[..., k] for k in (SK.VZ, SK.VZ2, SK.V2, SK.V2VZ))
    with np.errstate(invalid="ignore", divide="ignore"):
        mass = (m * cnt).sum(-1)
        u = (m * vz).sum(-1) / mass
        uu = u[..., None]
        s2 = v2 - 2.0 * uu * vz + uu * uu * cnt  # sum |V|^2 per species
        sz = vz2 - 2.0 * uu * vz + uu * uu * cnt  # sum V_z^2
        heat = v2vz - uu * v2 - 2.0 * uu * vz2 + 3.0 * uu * uu * vz - uu ** 3 * cnt
        n = cnt * scale / s[..., None]  # [..., bin, species]
        ti = m * s2 / (d * cnt)
        t = (m * s2).sum(-1) / (d * cnt.sum(-1))
        ntot = n.sum(-1)
        out = {
            "n_1": n[..., 0], "n_2": n[..., 1], "x_1": n[..., 0] / ntot,
            "ln_n1_over_n2": np.log(n[..., 0] / n[..., 1]),
            "T_1": ti[..., 0], "T_2": ti[..., 1], "T": t,
            "p_zz": (m * sz).sum(-1) * scale / s, "p": ntot * t,
            "q_z": 0.5 * (m * heat).sum(-1) * scale / s, "u_z": u,
            "flux_1": vz[..., 0] * scale / s, "flux_2": vz[..., 1] * scale / s,
        }
    return out


def _pooled(result: SlabResult, config: SlabConfig, drop: int | None = None):
    keep = np.ones(result.bins.shape[0], dtype=bool)
    if drop is not None:
        keep[drop] = False
    return profiles(result.bins[keep].sum(0), result.samples[keep].sum(), config)


def bin_centres(config: SlabConfig) -> np.ndarray:
    """Heights of the sampling-bin centres."""
    h = float(config.height)
    return (np.arange(config.nbins) + 0.5) * h / config.nbins


def bulk_window(prof: dict, config: SlabConfig, window=None) -> tuple[float, float]:
    """The fit window [z_lo, z_hi]: ``window`` if given, else the slab without
    :data:`KNUDSEN_LAYER` local mean free paths at each plate (the local mean free path
    lambda n_0/n of the bin next to the plate)."""
    h = float(config.height)
    if window is not None:
        return float(window[0]), float(window[1])
    n = prof["n_1"] + prof["n_2"]
    lam_bottom = 1.0 / n[0] if n[0] > 0 else h
    lam_top = 1.0 / n[-1] if n[-1] > 0 else h
    return KNUDSEN_LAYER * lam_bottom, h - KNUDSEN_LAYER * lam_top


def _window_mask(config: SlabConfig, window: tuple[float, float]) -> np.ndarray:
    z = bin_centres(config)
    return (z >= window[0]) & (z <= window[1])


def _slope(x: np.ndarray, y: np.ndarray) -> float:
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 2 or np.ptp(x) == 0:
        return math.nan
    xc = x - x.mean()
    return float(xc @ (y - y.mean()) / (xc @ xc))


#: the lag-1 correlation used to widen block errors is clipped to [0, CORRELATION_CLIP]
CORRELATION_CLIP = 0.9


def ou_block_correlation(blocks_per_time) -> float:
    """Lag-1 correlation of consecutive block means of an Ornstein-Uhlenbeck mode (correlation
    exp(-abs(t)/tau)) for blocks of x = L/tau correlation times:
    (1 - e^{-x})^2 / (2 (x - 1 + e^{-x})) (0.33 at x = 2, the default blocks of 2 tau_D;
    1 as x -> 0, 0 as x -> inf)."""
    x = float(blocks_per_time)
    if not x > 0:
        return 1.0
    e = math.exp(-x)
    return (1.0 - e) ** 2 / (2.0 * (x - 1.0 + e)) if x > 1e-4 else 1.0 - x / 3.0


def correlation_floor(config: SlabConfig) -> float:
    """The lag-1 block correlation that the slowest concentration mode alone gives this run's
    blocks, :func:`ou_block_correlation` of L/tau_D with tau_D of
    :func:`granmix.dsmc.slab.diffusion_time_estimate`: the floor of the correlation used to
    widen the run's block errors (:func:`correlation_factor`)."""
    block = config.block_steps * config.dt
    return ou_block_correlation(block / diffusion_time_estimate(config))


def correlation_factor(values, floor: float = 0.0) -> dict:
    r"""Widening of the standard error of the mean of a block series for correlation between
    consecutive blocks (docs/segregation_dsmc.md, "Error bars").

    The slowest concentration mode of the slab relaxes in about the diffusion time tau_D,
    and the default blocks are 2 tau_D long, so consecutive blocks are not independent. For
    an AR(1) series of lag-1 correlation r the variance of the mean of n values is
    (1 + r)/(1 - r) times the naive s^2/n (large n); for block means of an Ornstein-Uhlenbeck
    mode (lag-k correlation r e^{-(k-1) L/tau}) the true factor 1 + 2r/(1 - e^{-L/tau}) is
    smaller, so the AR(1) factor is on the safe side. r is the sample lag-1 correlation
    r_hat (:func:`granmix.dsmc.measure.lag1_correlation`) corrected for its bias
    E[r_hat] ~ r - (1 + 4r)/n: r_c = (n r_hat + 1)/(n - 4), raised to ``floor`` (a slab run
    passes :func:`correlation_floor`, the correlation its slowest mode alone gives its
    blocks) and clipped to [0, :data:`CORRELATION_CLIP`]. The floor matters: r_hat of 20
    blocks has a standard error of about 0.25, and the 94 runs of the Delta t study
    (docs/segregation_dsmc.md) whose r_c came out below 0.05 had pulls of rms 2.2 against
    1.0 for the others; with the floor the rms of all is 1.05. A Monte Carlo of
    Ornstein-Uhlenbeck block means (n = 20, L/tau = 1, 2, 4, independent; no floor) gives
    chi^2/dof of the widened errors 1.14, 1.09, 1.07, 0.93 (the naive errors: 3.4, 2.0, 1.5,
    1.1).

    Returns ``{"lag1_correlation": r_hat, "lag1_correlation_corrected": r_c,
    "lag1_correlation_floor": floor, "factor": sqrt((1 + r)/(1 - r)) with r the value used,
    "clipped": r_c or the floor reached the upper clip}``."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    n = v.size
    floor = float(floor)
    r_hat = lag1_correlation([v]) if n >= 6 else math.nan
    r_c = (n * r_hat + 1.0) / (n - 4.0) if math.isfinite(r_hat) else math.nan
    clipped = (math.isfinite(r_c) and r_c >= CORRELATION_CLIP) or floor >= CORRELATION_CLIP
    r_use = min(max(r_c if math.isfinite(r_c) else 0.0, floor, 0.0), CORRELATION_CLIP)
    return {"lag1_correlation": r_hat, "lag1_correlation_corrected": r_c,
            "lag1_correlation_floor": floor,
            "factor": math.sqrt((1.0 + r_use) / (1.0 - r_use)), "clipped": bool(clipped)}


def _jackknife(result: SlabResult, config: SlabConfig, statistic) -> tuple[Estimate, dict]:
    """``statistic(pooled profiles)`` with its delete-one-block jackknife error, widened by
    :func:`correlation_factor` of the jackknife pseudo-values n S - (n - 1) S_{-b} (whose
    standard error of the mean is the jackknife error). Returns (estimate, error record:
    the uncorrected error, the correlations and the factor)."""
    full = statistic(_pooled(result, config))
    nb = result.bins.shape[0]
    if nb < 2:
        return Estimate(full, math.nan, nb), {"error_independent_blocks": math.nan,
                                              **correlation_factor([])}
    loo = np.array([statistic(_pooled(result, config, drop=b)) for b in range(nb)])
    err = math.sqrt((nb - 1) / nb * float(np.sum((loo - loo.mean()) ** 2)))
    corr = correlation_factor(nb * full - (nb - 1) * loo, correlation_floor(config))
    return (Estimate(float(full), err * corr["factor"], nb),
            {"error_independent_blocks": err, **corr})


def fit_lambda(result: SlabResult, config: SlabConfig, window) -> tuple[Estimate, dict]:
    """Lambda = -d ln(n_1/n_2)/d ln T over the window (module docstring): the estimate with
    its correlation-corrected jackknife error, and the error record of :func:`_jackknife`."""
    mask = _window_mask(config, window)
    return _jackknife(result, config,
                      lambda p: -_slope(np.log(p["T"][mask]), p["ln_n1_over_n2"][mask]))


def _local_gradient(z: np.ndarray, y: np.ndarray) -> np.ndarray:
    """dy/dz of the quadratic least-squares fit of y(z) (noise-robust local gradient)."""
    ok = np.isfinite(y)
    if ok.sum() < 3:
        return np.full_like(z, np.nan)
    c = np.polyfit(z[ok], y[ok], 2)
    return 2.0 * c[0] * z + c[1]


def knudsen(prof: dict, config: SlabConfig, window) -> dict:
    """Local Knudsen numbers along the window: Kn_T = lambda_local abs(d ln T/dz) and
    Kn_x = lambda_local abs(d ln x_1/dz), lambda_local = lambda n_0/n (lambda of the mean
    density, :mod:`granmix.dsmc.slab`), gradients from quadratic fits over the window."""
    mask = _window_mask(config, window)
    z = bin_centres(config)[mask]
    n = (prof["n_1"] + prof["n_2"])[mask]
    lam = 1.0 / n
    with np.errstate(invalid="ignore", divide="ignore"):
        kn_t = lam * np.abs(_local_gradient(z, np.log(prof["T"][mask])))
        kn_x = lam * np.abs(_local_gradient(z, np.log(prof["x_1"][mask])))
    return {"temperature_max": float(np.nanmax(kn_t)) if kn_t.size else math.nan,
            "temperature_mean": float(np.nanmean(kn_t)) if kn_t.size else math.nan,
            "mole_fraction_max": float(np.nanmax(kn_x)) if kn_x.size else math.nan,
            "mole_fraction_mean": float(np.nanmean(kn_x)) if kn_x.size else math.nan,
            "mean_free_path_range": [float(lam.min()), float(lam.max())] if lam.size
            else [math.nan, math.nan],
            "limit": KNUDSEN_MAX}


def _trend_p(values: np.ndarray, floor: float) -> tuple[Estimate, float, float]:
    """Slope of a block series against the block index, its error widened for the
    correlation of consecutive blocks, and the two-sided p-value of a zero slope:
    ``(estimate, p, factor)``.

    The least-squares slope's error assumes independent blocks; consecutive blocks of a
    slab are correlated (section "Error bars" of docs/segregation_dsmc.md), and for AR(1)
    residuals of lag-1 correlation r the variance of the slope of a smooth regressor is
    about (1 + r)/(1 - r) times the naive one, as for the mean. The factor is
    :func:`correlation_factor` of the residuals about the fitted line (a real drift does not
    raise it) with the run's ``floor``. Without it the trend tests of 415 slab runs flagged
    5 runs at p < 10^-3 against 0.8 expected (lag-1 correlations about 0.3)."""
    est = trend([values])
    dof = est.n - 2
    if dof < 1 or not (est.error > 0):
        return est, math.nan, math.nan
    v = np.asarray(values, dtype=float)
    k = np.arange(v.size, dtype=float)
    ok = np.isfinite(v)
    resid = v[ok] - np.mean(v[ok]) - est.value * (k[ok] - np.mean(k[ok]))
    factor = float(correlation_factor(resid, floor)["factor"])
    est = Estimate(est.value, est.error * factor, est.n)
    return est, float(2 * stats.t.sf(abs(est.value / est.error), dof)), factor


def steady_state(result: SlabResult, config: SlabConfig) -> dict:
    """Stationarity diagnostics over the blocks, each with its p-value (a p below
    :data:`granmix.dsmc.measure.SIGNIFICANCE` is a reason in ``reasons``):

    * ``flux_i``: the net flux of species i, n_i u_{i,z} averaged over the slab (the drift of
      its centre of mass), block estimate, zero in a steady state;
    * ``energy_balance``: (heat given by both walls and by the thermostat - collisional
      loss) per unit time and area, block estimate, zero in a steady state (gravity
      exchanges no energy with the walls), with the wall heat fluxes;
    * ``trend_height_difference``, ``trend_temperature``: slopes against the block index of
      the mean height of species 1 minus that of species 2 and of the mean temperature, their
      errors widened for the correlation of consecutive blocks (``correlation_factor``, as
      the error of Lambda, with the run's :func:`correlation_floor`; :func:`_trend_p`);
    * ``lag1_correlation`` of the height difference, reported: the correlation of the
      blocks is accounted for in the error of Lambda (:func:`correlation_factor`), which
      :func:`summarize` checks.
    """
    nb = result.bins.shape[0]
    block = profiles(result.bins, result.samples, config)
    per_block = result.bins.sum(1)  # [block, species, column]
    z = bin_centres(config)
    area_time = float(config.particles) / float(config.height) * result.block_time
    reasons: list[str] = []
    out: dict = {"blocks": nb}
    for i in range(2):
        est = block_estimate(np.nanmean(block[f"flux_{i + 1}"], axis=1))
        out[f"flux_{i + 1}"] = {**est.as_dict(), "p_value": est.p_value}
        if est.p_value < SIGNIFICANCE:
            reasons.append(f"the net flux of species {i + 1} is not zero "
                           f"({est.value:.3g} ± {est.error:.2g}, p = {est.p_value:.1g})")
    q_bottom = result.walls[:, SK.BOTTOM, :, SK.ENERGY].sum(-1) / area_time
    q_top = result.walls[:, SK.TOP, :, SK.ENERGY].sum(-1) / area_time
    loss = result.loss.sum(-1) / area_time
    bulk = result.thermostat.sum(-1) / area_time
    bal = block_estimate(q_bottom + q_top + bulk - loss)
    scale = float(np.mean(np.abs(q_bottom)) + np.mean(np.abs(q_top)) + np.mean(loss)
                  + np.mean(bulk))
    out["energy_balance"] = {
        **bal.as_dict(), "p_value": bal.p_value,
        "relative": bal.value / scale if scale > 0 else math.nan,
        "wall_heat_flux_bottom": block_estimate(q_bottom).as_dict(),
        "wall_heat_flux_top": block_estimate(q_top).as_dict(),
        "collisional_loss": block_estimate(loss).as_dict(),
        "thermostat_heat": block_estimate(bulk).as_dict()}
    if bal.p_value < SIGNIFICANCE:
        reasons.append(f"the energy balance (wall + thermostat heat - collisional loss) is "
                       "not zero "
                       f"({bal.value:.3g} ± {bal.error:.2g}, p = {bal.p_value:.1g})")
    with np.errstate(invalid="ignore", divide="ignore"):
        cnt = per_block[:, :, SK.COUNT]
        heights = (result.bins[..., SK.COUNT] * z[None, :, None]).sum(1) / cnt
        hdiff = heights[:, 0] - heights[:, 1]
        temp = np.nansum(block["T"] * (block["n_1"] + block["n_2"]), 1) / np.nansum(
            block["n_1"] + block["n_2"], 1)
    floor = correlation_floor(config)
    for key, series, what in (("trend_height_difference", hdiff,
                               "the mean height of species 1 relative to species 2"),
                              ("trend_temperature", temp, "the mean temperature")):
        est, p, factor = _trend_p(series, floor)
        out[key] = {**est.as_dict(), "p_value": p, "correlation_factor": factor}
        if p < SIGNIFICANCE:
            reasons.append(f"{what} drifts over the blocks ({est.value:.3g} ± "
                           f"{est.error:.2g} per block, p = {p:.1g}): not yet steady, use "
                           "a longer --transient")
    r1 = lag1_correlation([hdiff])
    p_corr = float(2 * stats.norm.sf(abs(r1) * math.sqrt(nb))) if math.isfinite(r1) \
        else math.nan
    out["lag1_correlation"] = {"value": r1, "p_value": p_corr}
    if nb < 10:
        reasons.append(f"{nb} blocks: at least 10 are needed for block error bars")
    out["steady"] = not reasons
    out["reasons"] = reasons
    return out


def _theory(mixture: Mixture, x1: float, x1_range, pressure: bool = False) -> dict:
    """Lambda of the theory at the bulk mole fraction: first and second Sonine, order
    SONINE_ORDER (the paper's Maxwellian reference) and the converged solution
    (``order="converged"``, docs/converged.md), which the DSMC is compared with; the
    converged Lambda also at the ends of the window's x_1 range. NaN where undefined.
    ``pressure`` (runs with gravity): also the pressure-diffusion factor
    Lambda_p = D_p*/(x_1 x_2 D*) of the same solutions, under ``pressure_diffusion_factor``."""
    def coefficients(x, order):
        m = Mixture.create(int(mixture.dimension), x, float(mixture.mass_ratio),
                           float(mixture.diameter_ratio), alpha_11=float(mixture.alpha_11),
                           alpha_22=float(mixture.alpha_22), alpha_12=float(mixture.alpha_12))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            r = diffusion_coefficients(m, order=order)
            lam_p = float(r.D_p_star) / (x * (1.0 - x) * float(r.D_star)) if pressure \
                else math.nan
            return float(r.Lambda), lam_p

    keys = (("first_sonine", 1), ("second_sonine", 2), (f"order_{SONINE_ORDER}", SONINE_ORDER),
            ("converged", "converged"))
    at_bulk = {key: coefficients(x1, order) for key, order in keys}
    over = [coefficients(float(x), "converged") for x in x1_range]
    out = {"mole_fraction": x1, "first_sonine": at_bulk["first_sonine"][0],
           "second_sonine": at_bulk["second_sonine"][0],
           f"order_{SONINE_ORDER}": at_bulk[f"order_{SONINE_ORDER}"][0],
           "sonine_order": SONINE_ORDER,
           "reference": "maxwellian", "converged": at_bulk["converged"][0]}
    out["converged_over_window_mole_fractions"] = [v[0] for v in over]
    if pressure:
        out["pressure_diffusion_factor"] = {
            "definition": "Lambda_p = D_p*/(x_1 x_2 D*) (eq. 1.1 with j_1 = 0: d ln(n_1/n_2)/dz "
                          "= -Lambda d ln T/dz - Lambda_p d ln p/dz); elastic limit "
                          "(m_2 - m_1)/(x_1 m_1 + x_2 m_2), the barometric result",
            **{key: v[1] for key, v in at_bulk.items()},
            "converged_over_window_mole_fractions": [v[1] for v in over]}
    return out


def _regime(value: float, error: float, valid: bool) -> str:
    if not valid or not (math.isfinite(value) and math.isfinite(error)):
        return "undecided"
    if abs(value) < 2.0 * error:
        return "undecided"
    return "BNE" if value > 0 else "RBNE"


def predicted_slope(lam, lam_p, grad_ln_t, grad_ln_p):
    """The Navier-Stokes slope d ln(n_1/n_2)/dz of a steady slab with no mass flux:
    -Lambda d ln T/dz - Lambda_p d ln p/dz (eq. 1.1 with j_1 = 0, the reduced coefficients of
    eq. 3.23; Lambda = D'*/(x_1 x_2 D*), Lambda_p = D_p*/(x_1 x_2 D*)). Without gravity
    d ln p/dz = 0 and this is eq. (6.1); with gravity the momentum balance gives
    d ln p/dz = -rho g/p. Least-squares slopes over a window obey the same linear relation
    when Lambda and Lambda_p are constant over it. Any array shapes (broadcast)."""
    return -np.asarray(lam) * np.asarray(grad_ln_t) - np.asarray(lam_p) * np.asarray(grad_ln_p)


def _rises(value: float, error: float, valid: bool = True) -> str:
    """Which species rises relative to the other, from the slope of ln(n_1/n_2) against z:
    "species 1" (slope > RISES_ERRORS errors), "species 2" (< -RISES_ERRORS errors), else
    (or for an invalid run, or a NaN) "undecided"."""
    if not valid or not (math.isfinite(value) and math.isfinite(error)):
        return "undecided"
    if abs(value) <= RISES_ERRORS * error:
        return "undecided"
    return "species 1" if value > 0 else "species 2"


#: the solutions whose prediction of the slope with gravity is reported
GRAVITY_ORDERS = ("converged", "second_sonine")


def gravity_segregation(result: SlabResult, config: SlabConfig, window, theory: dict,
                        valid: bool = True) -> dict:
    """The segregation of a run with gravity (docs/segregation_dsmc.md, "Gravity").

    Over the bins of ``window``, on the pooled profiles, each with the correlation-widened
    delete-one-block jackknife error of :func:`_jackknife`:

    * ``slope_ln_n1_over_n2``: the least-squares slope s of ln(n_1/n_2) against z, and
      ``rises``: species 1 rises relative to species 2 when s > RISES_ERRORS errors
      (:func:`_rises`; "undecided" for a run that is not a result);
    * ``gradients``: the window-mean (least-squares) slopes of ln T, ln P_zz (the kinetic
      normal stress, which carries the weight exactly: d P_zz/dz = -rho g) and of the scalar
      ln p = ln(nT) (reported only), and the hydrostatic -<rho g/P_zz>;
    * ``predicted_slope[order]``: :func:`predicted_slope` with Lambda and Lambda_p of
      ``theory`` (at the bulk x_1) and the measured gradients of ln T and ln P_zz, for the
      converged solution and the second Sonine approximation, with the predicted
      ``rises`` and the deviation (s - prediction)/error (the jackknife of the difference);
    * ``zero_gravity_criterion``: the paper's criterion, the sign of Lambda alone (the
      thermal term -Lambda d ln T/dz only, converged Lambda), and whether the pressure term
      reverses it (``reversed_by_gravity``);
    * ``barometric_number`` m_bar g H/T_bar (m_bar = x_1 m_1 + x_2 m_2 of the overall
      composition, T_bar the mean wall temperature) and ``knudsen_pressure_max``, the
      largest lambda_local abs(d ln P_zz/dz) = lambda_local rho g/P_zz along the window."""
    mask = _window_mask(config, window)
    z = bin_centres(config)[mask]
    g = float(config.gravity)
    m1, m2 = config.masses

    def slope_of(key, log=True):
        return lambda p: _slope(z, np.log(p[key][mask]) if log else p[key][mask])

    def estimate(statistic):
        est, err = _jackknife(result, config, statistic)
        return {"value": est.value, "error": est.error, "factor": err["factor"]}

    s_stat = slope_of("ln_n1_over_n2", log=False)
    t_stat, p_stat = slope_of("T"), slope_of("p_zz")
    slope = estimate(s_stat)
    pooled = _pooled(result, config)
    rho = (m1 * pooled["n_1"] + m2 * pooled["n_2"])[mask]
    with np.errstate(invalid="ignore", divide="ignore"):
        hydro = -g * rho / pooled["p_zz"][mask]
        kn_p = np.abs(hydro) / (pooled["n_1"] + pooled["n_2"])[mask]
    out: dict = {
        "gravity": g,
        "barometric_number": (g * float(config.height)
                              * (float(config.mixture.x_1) * m1 + float(config.mixture.x_2) * m2)
                              / (0.5 * sum(config.wall_temperatures))),
        "slope_ln_n1_over_n2": slope,
        "rises": _rises(slope["value"], slope["error"], valid),
        "rises_rule": f"species 1 rises relative to species 2 if the slope of ln(n1/n2) "
                      f"against z is > {RISES_ERRORS:g} errors, species 2 if < "
                      f"-{RISES_ERRORS:g} errors, else (or not a result) undecided",
        "gradients": {"ln_T": estimate(t_stat), "ln_p_zz": estimate(p_stat),
                      "ln_p_scalar": estimate(slope_of("p")),
                      "hydrostatic_mean": float(np.mean(hydro)) if hydro.size else math.nan},
        "knudsen_pressure_max": float(np.nanmax(kn_p)) if kn_p.size else math.nan,
        "pressure_in_prediction": "P_zz (kinetic normal stress)",
        "predicted_slope": {},
    }
    lam_p = theory.get("pressure_diffusion_factor", {})
    for key in GRAVITY_ORDERS:
        lam, lp = theory.get(key, math.nan), lam_p.get(key, math.nan)
        if not (math.isfinite(lam) and math.isfinite(lp)):
            out["predicted_slope"][key] = None
            continue

        def pred(p, lam=lam, lp=lp):
            return float(predicted_slope(lam, lp, t_stat(p), p_stat(p)))

        est = estimate(pred)
        diff = estimate(lambda p, f=pred: s_stat(p) - f(p))
        out["predicted_slope"][key] = {
            "value": est["value"], "error": est["error"], "Lambda": lam, "Lambda_p": lp,
            "thermal_term": float(-lam * t_stat(pooled)),
            "pressure_term": float(-lp * p_stat(pooled)),
            "rises": _rises(est["value"], est["error"]),
            "deviation_in_errors": (diff["value"] / diff["error"] if diff["error"] > 0
                                    else math.nan)}
    lam0 = theory.get("converged", math.nan)
    if math.isfinite(lam0):
        g0 = estimate(lambda p: float(predicted_slope(lam0, 0.0, t_stat(p), 0.0)))
        full = out["predicted_slope"].get("converged")
        out["zero_gravity_criterion"] = {
            "Lambda": lam0, "paper_regime": "BNE" if lam0 > 0 else "RBNE",
            "predicted_slope": g0, "rises": _rises(g0["value"], g0["error"]),
            "reversed_by_gravity": (bool(np.sign(full["value"]) != np.sign(g0["value"]))
                                    if full else None),
            "note": "the sign of Lambda alone (eq. 6.1, d p/dz = 0): the criterion of the "
                    "paper, which has no gravity"}
    else:
        out["zero_gravity_criterion"] = None
    return out


def summarize(result: SlabResult, config: SlabConfig, window=None,
              gravity_block: bool | None = None) -> dict:
    """Lambda, diagnostics, theory and run information of a slab run (pure, no I/O).
    With gravity (g > 0) also the ``gravity`` block of :func:`gravity_segregation`, and the
    fit of Lambda is labelled as not the thermal diffusion factor; ``gravity_block=True``
    adds the block to a run without gravity too (the g = 0 row of a gravity table: the
    prediction is then the thermal term alone), without relabelling anything."""
    pooled = _pooled(result, config)
    win = bulk_window(pooled, config, window)
    mask = _window_mask(config, win)
    reasons: list[str] = []
    if mask.sum() < MIN_WINDOW_BINS:
        reasons.append(f"the fit window [{win[0]:.3g}, {win[1]:.3g}] holds {int(mask.sum())} "
                       f"bins (at least {MIN_WINDOW_BINS}): the slab is too thin for its "
                       "Knudsen layers, use a larger --height")
    lam, lam_err = (fit_lambda(result, config, win) if mask.sum() >= 2 else
                    (Estimate(math.nan, math.nan, 0), {"error_independent_blocks": math.nan,
                                                       **correlation_factor([])}))
    if lam_err["clipped"]:
        r_max = max(r for r in (lam_err["lag1_correlation_corrected"],
                                lam_err["lag1_correlation_floor"]) if math.isfinite(r))
        reasons.append("consecutive blocks are too strongly correlated for the error bar of "
                       "Lambda (lag-1 correlation, bias-corrected or that of the slowest "
                       f"mode, {r_max:.2f} >= {CORRELATION_CLIP}): use longer blocks "
                       "(--block-length)")
    steady = steady_state(result, config)
    reasons.extend(steady["reasons"])
    kn = knudsen(pooled, config, win) if mask.sum() >= 3 else {"temperature_max": math.nan,
                                                              "mole_fraction_max": math.nan}
    for key, what in (("temperature_max", "temperature"), ("mole_fraction_max",
                                                           "mole fraction")):
        if not (kn[key] <= KNUDSEN_MAX):
            reasons.append(f"the local Knudsen number of the {what} reaches {kn[key]:.3g} "
                           f"in the window (> {KNUDSEN_MAX}): not a Navier-Stokes state")
    x1 = pooled["x_1"][mask]
    t = pooled["T"][mask]
    z = bin_centres(config)[mask]
    # momentum balance: d P_zz/dz = -rho g (uniform P_zz without gravity)
    rho = (config.masses[0] * pooled["n_1"] + config.masses[1] * pooled["n_2"])[mask]
    pz, _ = _jackknife(result, config, lambda p: _slope(z, p["p_zz"][mask]))
    expected = -float(config.gravity) * float(np.mean(rho)) if rho.size else math.nan
    p_mean = float(np.mean(pooled["p_zz"][mask])) if mask.any() else math.nan
    width = float(win[1] - win[0])
    relative_change = (pz.value - expected) * width / p_mean
    momentum = {"slope": pz.as_dict(), "expected_slope": expected,
                "relative_change_over_window": relative_change,
                "relative_change_error": pz.error * width / p_mean,
                "anisotropy_mean": float(np.mean((pooled["p_zz"] - pooled["p"])[mask]
                                                 / pooled["p"][mask])) if mask.any()
                else math.nan}
    if pz.error > 0 and abs(pz.value - expected) > 4.0 * pz.error and \
            abs(relative_change) > 0.01:
        reasons.append("P_zz is not uniform (hydrostatic) along the window: "
                       f"relative change {momentum['relative_change_over_window']:.3g} ± "
                       f"{momentum['relative_change_error']:.2g}")
    gravity = float(config.gravity) > 0
    block = gravity if gravity_block is None else bool(gravity_block)
    if gravity and mask.any():
        n_win = (pooled["n_1"] + pooled["n_2"])[mask]
        with np.errstate(invalid="ignore", divide="ignore"):
            kn_p = float(np.nanmax(float(config.gravity) * rho / pooled["p_zz"][mask] / n_win))
        if not (kn_p <= KNUDSEN_MAX):
            reasons.append(f"the local Knudsen number of the pressure (lambda rho g/P_zz) "
                           f"reaches {kn_p:.3g} in the window (> {KNUDSEN_MAX}): not a "
                           "Navier-Stokes state")
    valid = not reasons
    x1_bulk = float(np.mean(x1)) if x1.size else math.nan
    theory = (_theory(config.mixture, x1_bulk, [float(x1.min()), float(x1.max())],
                      pressure=block)
              if x1.size and 0 < x1_bulk < 1 else {})
    conv = theory.get("converged", math.nan)
    cfg = result.config
    n_total = float(sum(result.species_counts))
    out = {
        "granmix_version": __version__,
        "slab_kernel_version": SLAB_KERNEL_VERSION,
        "command": "segregation",
        "status": "steady" if valid else "not a result",
        "reasons": reasons,
        "thermal_diffusion_factor": {"value": lam.value, "error": lam.error,
                                     "blocks": lam.n, "valid": valid, **lam_err},
        "regime": _regime(lam.value, lam.error, valid),
        "regime_convention": "Lambda > 0: BNE (species 1 rises to the cold plate relative "
                             "to species 2); labels as in the paper for sigma_1 >= sigma_2",
        "mole_fraction_bulk": x1_bulk,
        "mole_fraction_range_bulk": [float(x1.min()), float(x1.max())] if x1.size else None,
        "temperature_range_bulk": [float(t.min()), float(t.max())] if t.size else None,
        "window": {"z": [float(win[0]), float(win[1])], "bins": int(mask.sum()),
                   "rule": (f"{KNUDSEN_LAYER:g} local mean free paths from each plate left out"
                            if window is None else "given")},
        "knudsen": kn,
        "momentum_balance": momentum,
        "steady_state": steady,
        "theory": theory,
        "deviation_from_converged_in_errors": ((lam.value - conv) / lam.error
                                               if lam.error > 0 else math.nan),
        "estimator": ESTIMATOR,
        "thermostat": ({"temperature": cfg["thermostat_temperature"],
                        "diffusivities": cfg["resolved"]["thermostat_diffusivities"],
                        "theory_has_thermostat": False,
                        "note": "white-noise kicks balancing the homogeneous cooling at the "
                                "mean density; the paper's transport coefficients are those "
                                "of the undriven gas"}
                       if cfg.get("thermostat_temperature") is not None else None),
        "run_length": {"blocks": int(result.bins.shape[0]), "block_time": result.block_time,
                       "transient_time": cfg["resolved"]["transient_time"],
                       "time_step": cfg["resolved"]["time_step"], "steps": result.steps,
                       "samples": float(result.samples.sum()),
                       "diffusion_time_estimate": cfg["resolved"]["diffusion_time_estimate"],
                       "collisions_per_particle": 2.0 * result.collisions / n_total},
        "collisions": result.collisions,
        "candidates": result.candidates,
        "acceptance": result.collisions / result.candidates if result.candidates else None,
        "species_counts": list(result.species_counts),
        "particles_per_cell": n_total / cfg["resolved"]["cells"],
        "config": cfg,
        "units": "length: mean free path at the mean density, lambda = 1/(sqrt(2) beta_d n "
                 "sigma_12^(d-1)); mass m_2 = 1; temperature: that of the wall temperatures; "
                 "density n_0; time lambda sqrt(m_2/T_unit)",
    }
    if block:
        _with_gravity(out, result, config, win, mask, theory, valid)
    return out


def _with_gravity(out: dict, result: SlabResult, config: SlabConfig, win, mask,
                  theory: dict, valid: bool) -> None:
    """The summary of a run with gravity: the ``gravity`` block (:func:`gravity_segregation`)
    after ``regime``; for g > 0 the fit of Lambda labelled as what it is then (it holds the
    pressure term of eq. 1.1), ``regime`` and the deviation from the converged Lambda
    withdrawn."""
    if float(config.gravity) > 0:
        lam = out["thermal_diffusion_factor"]
        lam["is_thermal_diffusion_factor"] = False
        lam["note"] = ("with gravity this fit, -d ln(n1/n2)/d ln T, is not the thermal "
                       "diffusion factor: eq. (6.1) assumes d p/dz = 0, and the pressure "
                       "gradient -rho g adds -Lambda_p d ln p/dz to the slope; compare "
                       "gravity.slope_ln_n1_over_n2 with gravity.predicted_slope")
        out["regime"] = "not applicable (gravity): see gravity.rises"
        out["deviation_from_converged_in_errors"] = math.nan
    block = (gravity_segregation(result, config, win, theory, valid)
             if mask.sum() >= 2 and theory else None)
    items = list(out.items())
    at = [k for k, _ in items].index("regime_convention") + 1
    out.clear()
    out.update(items[:at] + [("gravity", block)] + items[at:])


def profile_rows(result: SlabResult, config: SlabConfig) -> list[dict]:
    """One row per sampling bin: z, then every profile value and its block standard error."""
    pooled = _pooled(result, config)
    block = profiles(result.bins, result.samples, config)
    nb = result.bins.shape[0]
    rows = []
    for k, zk in enumerate(bin_centres(config)):
        row = {"z": float(zk)}
        for key in PROFILE_FIELDS:
            row[key] = float(pooled[key][k])
            vals = block[key][:, k]
            vals = vals[np.isfinite(vals)]
            row[key + "_error"] = (float(np.std(vals, ddof=1) / math.sqrt(vals.size))
                                   if vals.size > 1 and nb > 1 else math.nan)
        rows.append(row)
    return rows


def _csv(rows: list[dict]) -> str:
    names = list(rows[0])
    lines = [",".join(names)]
    for r in rows:
        lines.append(",".join("" if not math.isfinite(r[n]) else f"{r[n]:.10g}" for n in names))
    return "\n".join(lines) + "\n"


def run_segregation(config: SlabConfig, out: str | Path, resume: bool = False,
                    window=None, progress: Callable[[int, int], None] | None = None) -> dict:
    """Run (or resume, from ``out/checkpoint.npz``) the slab of ``config``; write
    ``out/profiles.csv`` and ``out/result.json`` atomically; return the summary."""
    out = Path(out)
    make_folder(out)
    cp = out / "checkpoint.npz"
    if not resume and cp.exists():
        cp.unlink()
    t0 = time.perf_counter()
    result = run_slab(config, checkpoint=str(cp), resume=resume, progress=progress)
    summary = summarize(result, config, window)
    summary["wall_time_s_this_invocation"] = time.perf_counter() - t0
    atomic_write_text(out / "profiles.csv", _csv(profile_rows(result, config)))
    atomic_write_json(out / "result.json", summary)
    return summary
