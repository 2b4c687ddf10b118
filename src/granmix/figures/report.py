"""The HTML report: every figure with its caption and a table of headline numbers.

A single static ``index.html`` next to the PNG files, with relative links only, so it opens
from the file system (``file://``) in any browser, without a server or scripts.
"""

from __future__ import annotations

import html
import time
from pathlib import Path

from ..io import atomic_write_text

__all__ = ["write_report"]

_CSS = """
body{font-family:Georgia,serif;max-width:1180px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.5em}h2{font-size:1.15em;margin:0 0 .3em}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(520px,1fr));gap:1.4em}
figure{margin:0;border:1px solid #ddd;padding:.8em;background:#fff}
figure img{width:100%;height:auto}
figcaption{font-size:.9em;line-height:1.35}
table{border-collapse:collapse;font-size:.85em;margin:1em 0}
td,th{border:1px solid #ccc;padding:.25em .5em;vertical-align:top}th{background:#f3f3f3}
.note{color:#8a4b00}.small{font-size:.8em;color:#555}
"""


def write_report(out_dir, specs, headline_rows, *, notes=None, quick=False, timings=None) -> Path:
    """Write ``out_dir/index.html`` for ``specs`` (their PNGs must exist in ``out_dir``)."""
    out = Path(out_dir)
    notes = notes or {}
    e = html.escape
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             "<title>granmix: figures of Garzó, Murray &amp; Vega Reyes</title>",
             f"<style>{_CSS}</style></head><body>",
             "<h1>Diffusion and thermal-diffusion segregation in dilute granular binary "
             "mixtures &mdash; the paper's figures, recomputed by granmix</h1>",
             f"<p class='small'>Generated {e(time.strftime('%Y-%m-%d %H:%M'))}; mode: "
             f"{'quick' if quick else 'full'}"
             + (f"; total wall time {timings['total_s']:.1f} s" if timings else "")
             + ". Line styles: dashed first Sonine, dotted modified first Sonine, solid second "
             "Sonine; open symbols DSMC with one-standard-error bars. The data of every curve "
             "are in <code>data/&lt;figure&gt;/*.csv</code>.</p>",
             "<h2>Headline numbers</h2>",
             "<table><tr><th>Fig.</th><th>quantity</th><th>granmix</th>"
             "<th>paper's statement</th></tr>"]
    for num, quantity, value, paper in headline_rows:
        parts.append(f"<tr><td>{num}</td><td>{e(quantity)}</td><td>{e(value)}</td>"
                     f"<td>{e(paper)}</td></tr>")
    parts.append("</table><div class='grid'>")
    for spec in specs:
        png = f"{spec.name}.png"
        pdf = f"{spec.name}.pdf"
        note = notes.get(spec.name, "")
        note_html = (f"<br><span class='note'>{e(note)}</span>"
                     if note and not note.startswith("DSMC points included") else "")
        parts.append(
            f"<figure id='{e(spec.name)}'><h2>Fig. {spec.number}. {e(spec.title)}</h2>"
            f"<img src='{e(png)}' alt='Figure {spec.number}: {e(spec.title)}'>"
            f"<figcaption>{e(spec.caption)}{note_html}<br><span class='small'>"
            f"<a href='{e(pdf)}'>PDF</a> &middot; data: <a href='data/{e(spec.name)}/'>"
            f"data/{e(spec.name)}/</a></span></figcaption></figure>")
    parts.append("</div></body></html>")
    path = out / "index.html"
    return atomic_write_text(path, "\n".join(parts))
