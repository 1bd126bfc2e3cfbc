"""The margins' Pareto figure and table (issue 27): for each factor of the envelope rule's
margins, the plan's final time against the campaign's success per controller, from the
folders scripts/margins-campaign.sh writes (OUT/x<FACTOR>/plan/plan.json and
OUT/x<FACTOR>/sweep/results.csv).

    python3 scripts/margins-pareto.py OUT ENVELOPE FACTOR...

Writes OUT/pareto.csv, OUT/pareto.md (every cell: controller x estimation x gust x noise)
and OUT/pareto.svg (plain SVG, no plotting library needed)."""
import csv, json, os, sys
from collections import defaultdict

out, envelope, factors = sys.argv[1], sys.argv[2], sys.argv[3:]
rows, cells, base_time = [], {}, None
for factor in factors:
    d = os.path.join(out, f"x{factor}")
    plan = os.path.join(d, "plan", "plan.json")
    if not os.path.exists(plan):
        continue
    summary = json.load(open(plan))
    final_time = summary["final_time"] if summary.get("optimal") else None
    margins = summary.get("margins", {})
    results = os.path.join(d, "sweep", "results.csv")
    if final_time is None or not os.path.exists(results):
        rows.append(dict(factor=factor, final_time=final_time, margins=margins, loops={}))
        continue
    if float(factor) == 0:
        base_time = final_time
    loops = defaultdict(lambda: [0, 0])
    per_cell = defaultdict(lambda: [0, 0])
    least = defaultdict(lambda: float("inf"))
    for r in csv.DictReader(open(results)):
        loop = r["controller"] + (f" on the {r['estimation']}" if r.get("estimation") else "")
        ok = r["success"] in ("true", "1", "True")
        loops[loop][0] += ok
        loops[loop][1] += 1
        key = (loop, r.get("gust_amplitude", "0"), r.get("noise_level", "0"))
        per_cell[key][0] += ok
        per_cell[key][1] += 1
        try:
            least[loop] = min(least[loop], float(r["min_clearance"]))
        except (KeyError, ValueError):
            pass
    cells[factor] = per_cell
    rows.append(dict(factor=factor, final_time=final_time, margins=margins, loops=dict(loops),
                     least=dict(least)))

loops = sorted({l for r in rows for l in r["loops"]})
with open(os.path.join(out, "pareto.csv"), "w") as f:
    w = csv.writer(f)
    w.writerow(["factor", "final_time", "price_percent", "load_margin", "quadrotor_margin",
                "tension_margin"] + [f"{l} success" for l in loops])
    for r in rows:
        m = r["margins"]
        price = (100 * (r["final_time"] / base_time - 1)) if (r["final_time"] and base_time) else ""
        w.writerow([r["factor"], r["final_time"] or "refused", price,
                    m.get("load", m.get("clearance", "")), m.get("quadrotor", m.get("clearance", "")),
                    m.get("tension", "")]
                   + [f"{r['loops'][l][0]}/{r['loops'][l][1]}" if l in r["loops"] else "" for l in loops])

md = [f"# Margins from the envelope `{envelope}`: final time against campaign success", ""]
md.append("| factor | load / link margin (m) | quadrotor margin (m) | tension margin (N) | final time (s) | price | "
          + " | ".join(loops) + " | least clearance |")
md.append("|---" * (6 + len(loops) + 1) + "|")
for r in rows:
    m = r["margins"]
    ft = r["final_time"]
    price = f"{100 * (ft / base_time - 1):+.1f} %" if (ft and base_time) else ""
    md.append(f"| {r['factor']} | {m.get('load', m.get('clearance', 0)):.3f} | "
              f"{m.get('quadrotor', m.get('clearance', 0)):.3f} | {m.get('tension', 0):.3f} | "
              f"{ft:.4f} | {price} | " if ft else f"| {r['factor']} | | | | refused | | ")
    if ft:
        md[-1] += " | ".join(f"{r['loops'][l][0]}/{r['loops'][l][1]}" if l in r["loops"] else "-"
                             for l in loops)
        md[-1] += " | " + ", ".join(f"{v:.3f}" for v in r.get("least", {}).values()) + " |"
md += ["", "Every cell (successes / runs), per factor:", ""]
for factor, per_cell in cells.items():
    md.append(f"## factor {factor}")
    md.append("")
    gusts = sorted({k[1] for k in per_cell}, key=float)
    noises = sorted({k[2] for k in per_cell}, key=float)
    md.append("| loop | noise | " + " | ".join(f"gust {g} N" for g in gusts) + " |")
    md.append("|---" * (2 + len(gusts)) + "|")
    for loop in loops:
        for n in noises:
            md.append(f"| {loop} | {n} | " + " | ".join(
                "{}/{}".format(*per_cell[(loop, g, n)]) if (loop, g, n) in per_cell else "-"
                for g in gusts) + " |")
    md.append("")
open(os.path.join(out, "pareto.md"), "w").write("\n".join(md) + "\n")

# The figure: final time (x) against success rate (y), one polyline per loop.
W, H, L, B = 640, 420, 70, 50
done = [r for r in rows if r["final_time"] and r["loops"]]
if done:
    t0 = min(r["final_time"] for r in done)
    t1 = max(r["final_time"] for r in done)
    span = (t1 - t0) or 1.0
    x = lambda t: L + (W - L - 20) * (t - t0 + 0.05 * span) / (1.1 * span)
    rates = [r["loops"][l][0] / r["loops"][l][1] for r in done for l in r["loops"]]
    low = max(0.0, int(min(rates) * 10) / 10 - 0.1)
    y = lambda s: H - B - (H - B - 30) * (s - low) / (1 - low)
    colors = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="DejaVu Sans, sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="{W / 2}" y="18" text-anchor="middle" font-size="14">Margins from {envelope}: final time against campaign success</text>',
           f'<line x1="{L}" y1="{H - B}" x2="{W - 20}" y2="{H - B}" stroke="black"/>',
           f'<line x1="{L}" y1="{H - B}" x2="{L}" y2="30" stroke="black"/>',
           f'<text x="{(L + W) / 2}" y="{H - 12}" text-anchor="middle">plan final time (s)</text>',
           f'<text x="16" y="{H / 2}" transform="rotate(-90 16 {H / 2})" text-anchor="middle">campaign success</text>']
    for s in [low + (1 - low) * i / 4 for i in range(5)]:
        svg.append(f'<line x1="{L - 4}" y1="{y(s)}" x2="{W - 20}" y2="{y(s)}" stroke="#ddd"/>')
        svg.append(f'<text x="{L - 8}" y="{y(s) + 4}" text-anchor="end">{100 * s:.0f} %</text>')
    for r in done:
        svg.append(f'<text x="{x(r["final_time"])}" y="{H - B + 16}" text-anchor="middle">{r["final_time"]:.2f}</text>')
        svg.append(f'<text x="{x(r["final_time"])}" y="{H - B + 30}" text-anchor="middle" fill="#555">{r["factor"]}x</text>')
    for i, loop in enumerate(loops):
        c = colors[i % len(colors)]
        pts = [(x(r["final_time"]), y(r["loops"][loop][0] / r["loops"][loop][1])) for r in done if loop in r["loops"]]
        svg.append('<polyline fill="none" stroke="{}" stroke-width="2" points="{}"/>'.format(
            c, " ".join(f"{a:.1f},{b:.1f}" for a, b in pts)))
        for a, b in pts:
            svg.append(f'<circle cx="{a:.1f}" cy="{b:.1f}" r="4" fill="{c}"/>')
        svg.append(f'<text x="{W - 170}" y="{H - B - 20 - 16 * i}" fill="{c}">{loop}</text>')
    svg.append("</svg>")
    open(os.path.join(out, "pareto.svg"), "w").write("\n".join(svg) + "\n")
print(open(os.path.join(out, "pareto.md")).read())
