#!/usr/bin/env python3
"""Table (Markdown) and figure (SVG) of a fixed-wave sweep's finished points, read from
DIR/points/*/summary.json (what `peristalsis sweep` writes per point, so a sweep still
running can be tabulated). Standard library only.

    python3 scripts/sweep_table.py target/sweep-paper10 docs/figures/sweep-paper-10s.svg
"""
import json
import pathlib
import re
import sys


def points(root):
    out = []
    for f in sorted(pathlib.Path(root, "points").glob("*/summary.json")):
        m = re.match(r"mu([0-9.e+-]+)_v([0-9.]+)cm", f.parent.name)
        d = json.loads(f.read_text())
        p = d["plateau"]
        out.append(dict(mu=float(m.group(1)), v=float(m.group(2)), v_com=100 * p["v_com"], v_rel=100 * p["v_com_relative"],
                        eps=100 * p["strain"], eps_s=100 * p["strain_settled"], leak=100 * d.get("leaked_fraction_max", float("nan")),
                        done=d.get("error") is None, seconds=d["simulated_seconds"], wall=d["wall_seconds"],
                        wrapped=d.get("receiving_reached_closed", False)))
    return sorted(out, key=lambda q: (q["mu"], q["v"]))


def table(pts):
    rows = ["| μ [Pa·s] | v_WAVE [cm/s] | v_COM [cm/s] | v_COM rel. wall [cm/s] | ε [%] | ε vs settled [%] | leaked max [%] | finished | wave met its wake |",
            "|---|---|---|---|---|---|---|---|---|"]
    for q in pts:
        rows.append(f"| {q['mu']:.2e} | {q['v']:.0f} | {q['v_com']:.3f} | {q['v_rel']:.3f} | {q['eps']:.1f} | {q['eps_s']:.1f} | {q['leak']:.1f} | "
                    f"{'yes' if q['done'] else 'no'} ({q['seconds']:.0f} s) | {'yes' if q['wrapped'] else 'no'} |")
    return "\n".join(rows)


def svg(pts, path):
    mus = sorted({q["mu"] for q in pts})
    colours = ["#1f77b4", "#d62728", "#2ca02c"]
    w, h, pad = 900, 380, 60
    panels = [("v_com", "plateau v_COM [cm/s]"), ("eps", "plateau ε [%]")]
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
             f'<rect width="{w}" height="{h}" fill="white"/>']
    pw = (w - 3 * pad) / 2
    for k, (key, label) in enumerate(panels):
        x0 = pad + k * (pw + pad)
        ys = [q[key] for q in pts] or [0.0]
        lo, hi = min(ys + [0.0]), max(ys + [0.0])
        hi = hi if hi > lo else lo + 1
        sx = lambda v: x0 + (v - 0.5) / 10.0 * pw
        sy = lambda y: h - pad - (y - lo) / (hi - lo) * (h - 2 * pad)
        parts.append(f'<rect x="{x0}" y="{pad}" width="{pw}" height="{h - 2 * pad}" fill="none" stroke="black"/>')
        parts.append(f'<line x1="{x0}" x2="{x0 + pw}" y1="{sy(0):.1f}" y2="{sy(0):.1f}" stroke="#aaa" stroke-dasharray="4"/>')
        for v in range(1, 11):
            parts.append(f'<text x="{sx(v):.1f}" y="{h - pad + 16}" text-anchor="middle">{v}</text>')
        for t in range(5):
            y = lo + t * (hi - lo) / 4
            parts.append(f'<text x="{x0 - 6}" y="{sy(y) + 4:.1f}" text-anchor="end">{y:.2f}</text>')
        parts.append(f'<text x="{x0 + pw / 2}" y="{h - 18}" text-anchor="middle">v_WAVE [cm/s]</text>')
        parts.append(f'<text x="{x0 + pw / 2}" y="{pad - 10}" text-anchor="middle">{label}</text>')
        for c, mu in enumerate(mus):
            line = [(sx(q["v"]), sy(q[key])) for q in pts if q["mu"] == mu]
            parts.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>' % (colours[c % 3], " ".join(f"{a:.1f},{b:.1f}" for a, b in line)))
            for a, b in line:
                parts.append(f'<circle cx="{a:.1f}" cy="{b:.1f}" r="3" fill="{colours[c % 3]}"/>')
            if k == 0:
                parts.append(f'<text x="{x0 + 8}" y="{pad + 16 + 14 * c}" fill="{colours[c % 3]}">μ = {mu:.2e} Pa·s</text>')
    parts.append("</svg>")
    tmp = pathlib.Path(str(path) + ".tmp")
    tmp.write_text("\n".join(parts))
    tmp.replace(path)


if __name__ == "__main__":
    pts = points(sys.argv[1])
    print(table(pts))
    print(f"\n{len(pts)} points finished")
    if len(sys.argv) > 2:
        svg(pts, sys.argv[2])
