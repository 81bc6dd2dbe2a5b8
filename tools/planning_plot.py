# SPDX-License-Identifier: Apache-2.0
"""Sigma against stations for both planners of the active procedure:
docs/img/planning.png (docs/planning.md).  Reads the lines of
`acal-mc --active --tsv` (tools/planning.sh makes them).
usage: planning_plot.py IN.tsv OUT.png"""
import sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def load(path):
    rows = []
    for line in open(path):
        f = line.rstrip("\n").split("\t")
        if len(f) < 10 or f[0] != "active":
            continue
        sig = {f[k]: float(f[k + 1]) for k in range(9, len(f) - 2, 3)}
        rows.append((f[1], float(f[6]), sig))
    return rows


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = load(sys.argv[1])
    if not rows:
        sys.exit("planning_plot.py: no acal-mc --active lines in " + sys.argv[1])
    params = [("fx", "px"), ("u0", "px"), ("v0", "px"), ("t_z", "mm")]
    fig, axes = plt.subplots(1, len(params), figsize=(13, 3.4))
    for ax, (p, unit) in zip(axes, params):
        for planner, style in (("grid", "s--"), ("optimal", "o-")):
            pts = sorted((n, s[p]) for pl, n, s in rows if pl == planner and p in s)
            if pts:
                ax.plot([n for n, _ in pts], [s for _, s in pts], style, label=planner)
        ref = [s[p] for pl, n, s in rows if pl == "grid" and n == max(m for q, m, _ in rows if q == "grid")]
        if ref:
            ax.axhline(1.1 * ref[0], color="grey", lw=0.8, ls=":")
            ax.text(ax.get_xlim()[1], 1.1 * ref[0], "grid 270 +10% ", ha="right", va="bottom", fontsize=7, color="grey")
        ax.axvline(90, color="tab:red", lw=0.8, ls=":")
        ax.set_yscale("log")
        ax.set_xlabel("stations (initial + planned)")
        ax.set_title("sigma %s (%s)" % (p, unit), fontsize=10)
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    fig.suptitle("acal-mc --active: M1 lens, 2 points, 0.5 px, rms of the reported station-clustered sigmas", fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


main()
