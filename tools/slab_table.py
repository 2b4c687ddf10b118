"""Markdown rows of slab DSMC runs (`granmix dsmc segregation`) for docs/segregation_dsmc.md.

Usage:
    .venv/bin/python tools/slab_table.py RUN_DIR [RUN_DIR ...] [--format granular|elastic]
        [--window-margin M] [--no-converged] [--mean]
    .venv/bin/python tools/slab_table.py RUN_DIR [RUN_DIR ...] --format gravity

Each RUN_DIR holds the result.json (and, for --window-margin, the checkpoint.npz) of one run.
A row (columns of the docs' "Elastic validation" or "Granular slabs" table, :data:`FORMATS`):
the run's parameters, the window, bulk x_1, the bulk T range, Lambda DSMC with its
(correlation-widened) error and the widening factor, Lambda[1], Lambda[2], Lambda[6]
(Maxwellian reference) and the converged Lambda (the numerically exact solution,
granmix.diffusion_coefficients(order="converged"), seconds a point) at the bulk x_1,
(Lambda - converged)/error, the largest Kn_T and Kn_x along the window, the status, the
collisions per particle and the wall time of the run.

``--format gravity`` (runs with ``--gravity``, docs "Gravity"): every run re-evaluated from
its stored block sums by the current code (a run without gravity gets the same columns, its
prediction the thermal term alone); the slope s = d ln(n_1/n_2)/dz (in 10^-3 per mean
free path) with its error, which species rises (1, 2 or undecided), the converged
prediction -Lambda d ln T/dz - Lambda_p d ln P_zz/dz with its thermal and pressure terms and
the species it lifts, (s - prediction)/error, the second-Sonine prediction with its
deviation, the paper's g = 0 criterion (sign of Lambda: BNE/RBNE and the species it lifts,
"reversed" where gravity reverses it), the largest Kn_T, Kn_x, Kn_p = lambda rho g/P_zz.

``--no-converged``: no converged column (and (Lambda - Lambda[6])/error in the deviation
column), for speed: the converged solution takes seconds a point on an idle core.
``--window-margin M``: re-evaluate every run from its stored block sums (a complete
checkpoint is read back by ``run_slab(resume=True)`` without further steps) with the window
[M, H - M] in mean free paths at the mean density instead of the run's own window; the row
then says so. ``--mean``: after the rows, the weighted mean of Lambda over the steady runs
(1/err^2 weights) with its error and the chi^2 of the runs about it; the runs left out (not
results) are named. In the elastic format, which has no status column, a run that is not
steady says so next to its Lambda.
"""

from __future__ import annotations

import argparse
import json
import math
import warnings
from pathlib import Path

from granmix import Mixture, diffusion_coefficients
from granmix.dsmc.measure import weighted_mean

#: the columns of the two table formats of docs/segregation_dsmc.md (elastic validation and
#: granular slabs), each extended by the wall temperatures, the seed and the converged Lambda
FORMATS = {
    "elastic": ("mixture", "H (λ)", "N", "walls", "Δt, Δz", "seed", "window z (bins)",
                "bulk x₁", "bulk T", "Λ DSMC", "Λ[1]", "Λ[2]", "Λ[6]", "Λ converged",
                "(Λ − Λ_conv)/err", "Kn_T, Kn_x max", "r̂ → factor", "coll./particle",
                "wall time"),
    "granular": ("mixture", "α (11, 22, 12)", "walls", "thermostat", "seed", "bulk x₁",
                 "bulk T", "Λ DSMC (error factor)", "Λ[1]", "Λ[2]", "Λ[6]", "Λ converged",
                 "(Λ − Λ_conv)/err", "Kn_T, Kn_x max", "status", "wall time"),
    # runs with gravity (docs "Gravity"): the slope s = d ln(n1/n2)/dz against its prediction
    "gravity": ("mixture", "α", "walls", "thermostat", "g", "m̄gH/T̄", "seed", "bulk x₁",
                "bulk T", "s DSMC (error factor)", "rises", "s conv (thermal + pressure)",
                "(s − s_conv)/err", "s[2]", "g = 0 criterion", "Kn_T, Kn_x, Kn_p max",
                "status", "wall time"),
}


def _mixture(cfg: dict, x1: float) -> Mixture:
    m = cfg["mixture"]
    return Mixture.create(int(m["dimension"]), x1, float(m["mass_ratio"]),
                          float(m["diameter_ratio"]), alpha_11=float(m["alpha_11"]),
                          alpha_22=float(m["alpha_22"]), alpha_12=float(m["alpha_12"]))


def theory(cfg: dict, x1: float, converged: bool = True) -> dict:
    """Lambda at the bulk x_1: orders 1, 2, 6 (Maxwellian reference) and the converged one."""
    mix = _mixture(cfg, x1)
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for key, order in (("1", 1), ("2", 2), ("6", 6)) + ((("conv", "converged"),)
                                                            if converged else ()):
            out[key] = float(diffusion_coefficients(mix, order=order).Lambda)
    return out


def resummarize(run_dir: Path, margin: float | None, gravity_block: bool | None = None) -> dict:
    """The summary of a finished run with the window [margin, H - margin] (None: the run's
    own rule), by the current code (a run with gravity then gets its ``gravity`` block;
    ``gravity_block=True``: a run without gravity too, :func:`summarize`)."""
    from granmix.dsmc.segregation import summarize
    from granmix.dsmc.slab import SlabConfig, run_slab

    cfg = json.loads((run_dir / "result.json").read_text())["config"]
    m = cfg["mixture"]
    mix = Mixture.create(int(m["dimension"]), float(m["mole_fraction"]), float(m["mass_ratio"]),
                         float(m["diameter_ratio"]), alpha_11=float(m["alpha_11"]),
                         alpha_22=float(m["alpha_22"]), alpha_12=float(m["alpha_12"]))
    keys = ("height", "particles", "gravity", "walls", "time_step", "cell_width", "bins",
            "transient", "blocks", "block_length", "sample_every", "seed",
            "thermostat_temperature")
    config = SlabConfig(mix, tuple(cfg["wall_temperatures"]),
                        **{k: cfg[k] for k in keys if k in cfg})
    result = run_slab(config, checkpoint=str(run_dir / "checkpoint.npz"), resume=True)
    h = float(config.height)
    return summarize(result, config, None if margin is None else (margin, h - margin),
                     gravity_block=gravity_block)


def _g(v: float, digits: int = 3) -> str:
    return f"{v:.{digits}g}" if math.isfinite(v) else "—"


def cells(run_dir: Path, summary: dict, converged: bool = True) -> dict:
    """Every column of :data:`FORMATS` for one run, as text."""
    cfg = summary["config"]
    m = cfg["mixture"]
    lam = summary["thermal_diffusion_factor"]
    x1 = float(summary["mole_fraction_bulk"])
    th = theory(cfg, x1, converged)
    conv = th.get("conv", th["6"])
    tr = summary["temperature_range_bulk"]
    win = summary["window"]
    kn = summary["knudsen"]
    res = cfg["resolved"]
    thermo = cfg.get("thermostat_temperature")
    wall = json.loads((run_dir / "result.json").read_text()).get(
        "wall_time_s_this_invocation", math.nan)
    dev = (lam["value"] - conv) / lam["error"] if lam["error"] > 0 else math.nan
    value = f"**{lam['value']:.3f} ± {lam['error']:.3f}**"
    # the elastic format has no status column: a run that is not steady says so here
    flagged = value + ("" if summary["status"] == "steady" else f" ({summary['status']})")
    return {
        "mixture": (f"x₁ = {m['mole_fraction']:g}, m₁/m₂ = {m['mass_ratio']:g}, "
                    f"σ₁/σ₂ = {m['diameter_ratio']:g}"
                    + ("" if m["alpha_11"] == m["alpha_22"] == m["alpha_12"] else
                       ", α₁₁, α₂₂, α₁₂ = "
                       f"{m['alpha_11']:g}, {m['alpha_22']:g}, {m['alpha_12']:g}")),
        "H (λ)": f"{cfg['height']:g}", "N": f"{cfg['particles']}",
        "α (11, 22, 12)": f"{m['alpha_11']:g}, {m['alpha_22']:g}, {m['alpha_12']:g}",
        "walls": f"{cfg['wall_temperatures'][0]:g}/{cfg['wall_temperatures'][1]:g}",
        "thermostat": _g(thermo) if thermo else "none",
        "Δt, Δz": f"{res['time_step']:.3g}, {res['cell_width']:.3g}",
        "seed": f"{cfg['seed']}",
        "window z (bins)": (f"{win['z'][0]:.1f}–{win['z'][1]:.1f} ({win['bins']})"
                            + ("" if win["rule"].startswith("3 local") else ", given")),
        "bulk x₁": f"{x1:.3f}", "bulk T": f"{tr[0]:.3f}–{tr[1]:.3f}",
        "Λ DSMC": flagged,
        "Λ DSMC (error factor)": f"{value} (×{lam['factor']:.2f})",
        "Λ[1]": f"{th['1']:.3f}", "Λ[2]": f"{th['2']:.3f}", "Λ[6]": f"{th['6']:.3f}",
        "Λ converged": f"{th['conv']:.3f}" if "conv" in th else "—",
        "(Λ − Λ_conv)/err": f"{dev:+.1f}",
        "Kn_T, Kn_x max": f"{kn['temperature_max']:.3f}, {kn['mole_fraction_max']:.4f}",
        "r̂ → factor": f"{lam['lag1_correlation']:.2f} → {lam['factor']:.2f}",
        "coll./particle": f"{summary['run_length']['collisions_per_particle']:.0f}",
        "status": summary["status"],
        "wall time": f"{_g(wall, 3)} s",
        **_gravity_cells(summary),
    }


def _gravity_cells(summary: dict) -> dict:
    """The columns of the gravity format (empty for a run without a ``gravity`` block)."""
    grav = summary.get("gravity")
    if not grav:
        return {}
    cfg = summary["config"]
    m = cfg["mixture"]
    kn = summary["knudsen"]
    s = grav["slope_ln_n1_over_n2"]
    conv = grav["predicted_slope"].get("converged") or {}
    second = grav["predicted_slope"].get("second_sonine") or {}
    g0 = grav.get("zero_gravity_criterion") or {}
    short = {"species 1": "1", "species 2": "2", "undecided": "undecided"}

    def e(v):  # slopes in units of 1e-3 per mean free path
        return f"{1e3 * v:+.2f}"

    return {
        "α": (f"{m['alpha_11']:g}" if m["alpha_11"] == m["alpha_22"] == m["alpha_12"] else
              f"{m['alpha_11']:g}, {m['alpha_22']:g}, {m['alpha_12']:g}"),
        "g": f"{grav['gravity']:g}", "m̄gH/T̄": f"{grav['barometric_number']:.2f}",
        "s DSMC (error factor)": (f"**{e(s['value'])} ± {1e3 * s['error']:.2f}** "
                                  f"(×{s['factor']:.2f})"),
        "rises": short.get(grav["rises"], grav["rises"]),
        "s conv (thermal + pressure)": (f"{e(conv['value'])} ({e(conv['thermal_term'])} "
                                        f"{e(conv['pressure_term'])}) → "
                                        f"{short[conv['rises']]}" if conv else "—"),
        "(s − s_conv)/err": f"{conv['deviation_in_errors']:+.1f}" if conv else "—",
        "s[2]": (f"{e(second['value'])} ({second['deviation_in_errors']:+.1f})"
                 if second else "—"),
        "g = 0 criterion": (f"{g0['paper_regime']} → {short[g0['rises']]}"
                            + (" (reversed)" if g0["reversed_by_gravity"] else "")
                            if g0 else "—"),
        "Kn_T, Kn_x, Kn_p max": (f"{kn['temperature_max']:.3f}, "
                                 f"{kn['mole_fraction_max']:.4f}, "
                                 f"{grav['knudsen_pressure_max']:.3f}"),
    }


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--window-margin", type=float, default=None)
    ap.add_argument("--no-converged", action="store_true")
    ap.add_argument("--mean", action="store_true")
    ap.add_argument("--format", choices=sorted(FORMATS), default="granular")
    args = ap.parse_args(argv)
    columns = tuple(c for c in FORMATS[args.format]
                    if not (args.no_converged and c == "Λ converged"))
    print("| " + " | ".join("(Λ − Λ[6])/err" if args.no_converged and c.startswith("(Λ")
                            else c for c in columns) + " |")
    print("|" + "---|" * len(columns))
    values, left_out = [], []
    for d in args.runs:
        summary = (resummarize(d, args.window_margin, args.format == "gravity" or None)
                   if args.window_margin is not None or args.format == "gravity"
                   else json.loads((d / "result.json").read_text()))
        row = cells(d, summary, not args.no_converged)
        print("| " + " | ".join(row[c] for c in columns) + " |", flush=True)
        lam = summary["thermal_diffusion_factor"]
        if summary["status"] == "steady":
            values.append((float(lam["value"]), float(lam["error"])))
        else:
            left_out.append(f"seed {summary['config']['seed']} ({summary['status']})")
    if args.mean and values:
        mean, err, chi2 = weighted_mean(*zip(*values))
        print(f"\nweighted mean {mean:.4f} ± {err:.4f}, chi^2 = {chi2:.2f} for "
              f"{len(values) - 1} degrees of freedom"
              + (f"; left out: {', '.join(left_out)}" if left_out else ""))


if __name__ == "__main__":
    main()
