"""Markdown tables of a `granmix dsmc segregation-map` folder for docs/segregation_dsmc.md.

    python tools/segregation_map_table.py MAP_DIR [MAP_DIR ...]

For each map.json: a grid with the mass ratio down and the diameter ratio across, each cell
the DSMC Lambda with its error and the regime (B = BNE, R = RBNE, u = undecided, n = not a
result), followed by the signs of the first and second Sonine and the converged Lambda at the
run's bulk x_1 (+/-), and the sign-agreement line of each approximation.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

_LETTER = {"BNE": "B", "RBNE": "R", "undecided": "u"}


def _sign(v: float) -> str:
    return "?" if not math.isfinite(v) else ("+" if v > 0 else "−")


def table(path: Path) -> str:
    data = json.loads((path / "map.json").read_text())
    rows = data["points"]
    sigmas = sorted({r["diameter_ratio"] for r in rows})
    masses = sorted({r["mass_ratio"] for r in rows})
    cell = {(r["mass_ratio"], r["diameter_ratio"]): r for r in rows}
    lines = ["| m₁/m₂ \\ σ₁/σ₂ | " + " | ".join(f"{s:g}" for s in sigmas) + " |",
             "|---|" + "---|" * len(sigmas)]
    for m in masses:
        out = []
        for s in sigmas:
            r = cell.get((m, s))
            if r is None:
                out.append("")
                continue
            letter = "n" if r["status"] != "steady" else _LETTER.get(r["regime"], "u")
            out.append(f"{r['Lambda']:.3f} ± {r['Lambda_error']:.3f} **{letter}** "
                       f"({_sign(r['Lambda_first_sonine'])}"
                       f"{_sign(r['Lambda_second_sonine'])}{_sign(r['Lambda_converged'])})")
        lines.append(f"| {m:g} | " + " | ".join(out) + " |")
    a = data["sign_agreement"]
    lines.append("")
    lines.append(f"{a['decided_points']} of {a['points']} points decided. Sign agreement with "
                 "the DSMC on the decided points: " + "; ".join(
                     f"{name} {a[key]['agree']} of {a[key]['decided']}"
                     + (f" (undefined at {a[key]['undefined']})" if a[key]["undefined"] else "")
                     for key, name in (("first_sonine", "first Sonine"),
                                       ("second_sonine", "second Sonine"),
                                       ("order_6", "order 6"), ("converged", "converged"))) + ".")
    return "\n".join(lines)


def main() -> None:
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    for arg in sys.argv[1:]:
        print(table(Path(arg)))
        print()


if __name__ == "__main__":
    main()
