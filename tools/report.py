# SPDX-License-Identifier: Apache-2.0
"""acal-report's plots and page: residuals.tsv and the result JSON in DIR -> PNGs and report.md."""
import json, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d, session, result = sys.argv[1], sys.argv[2], sys.argv[3]
res = json.load(open(result))
rows = [l.split() for l in open(f"{d}/residuals.tsv") if l.strip() and not l.startswith("#")]
j = [int(r[0]) for r in rows]; u = [float(r[2]) for r in rows]; v = [float(r[3]) for r in rows]
eu = [float(r[4]) for r in rows]; ev = [float(r[5]) for r in rows]
rejected = set(tuple(x) for x in res.get("rejected", []))
rej = [1 if (int(r[0]), int(r[1])) in rejected else 0 for r in rows]
w, h = res.get("image", [max(u) + 1, max(v) + 1])
good = [k for k in range(len(rej)) if not rej[k]]
mags = sorted((eu[k] ** 2 + ev[k] ** 2) ** 0.5 for k in good) or [1.0]
p95 = mags[int(0.95 * (len(mags) - 1))] or 1.0
scale = float(f"{0.025 * w / p95:.2g}")  # the 95th-percentile residual drawn at 2.5% of the width
plt.figure(figsize=(7, 7 * h / w))
plt.quiver([u[k] for k in good], [v[k] for k in good], [scale * eu[k] for k in good], [scale * ev[k] for k in good],
           angles="xy", scale_units="xy", scale=1, width=0.002, color="tab:blue")
bad = [k for k in range(len(rej)) if rej[k]]
if bad:
    plt.plot([u[k] for k in bad], [v[k] for k in bad], "rx", ms=4, label="rejected")
    plt.legend()
plt.xlim(0, w); plt.ylim(h, 0); plt.gca().set_aspect("equal")
plt.title(f"residual vectors x{scale:g} over the image"); plt.xlabel("u (px)"); plt.ylabel("v (px)")
plt.tight_layout(); plt.savefig(f"{d}/residuals.png", dpi=100); plt.close()

stations = sorted(set(j))
rms = []
for s in stations:
    e = [eu[k] ** 2 + ev[k] ** 2 for k in range(len(j)) if j[k] == s and not rej[k]]
    rms.append((sum(e) / max(len(e), 1)) ** 0.5)
plt.figure(figsize=(8, 3)); plt.bar(stations, rms, color="tab:blue")
plt.xlabel("station"); plt.ylabel("rms |residual| (px)"); plt.title("per-station rms")
plt.tight_layout(); plt.savefig(f"{d}/stations.png", dpi=100); plt.close()

plt.figure(figsize=(7, 7 * h / w)); plt.plot(u, v, ".", ms=2)
plt.xlim(0, w); plt.ylim(h, 0); plt.gca().set_aspect("equal"); plt.title(f"image coverage: {len(u)} observations")
plt.tight_layout(); plt.savefig(f"{d}/coverage.png", dpi=100); plt.close()

sig = res.get("sigma", {})
names = ["fx", "fy", "u0", "v0"]
vals = [res["camera"][n] for n in names]; errs = [sig.get(n, 0) for n in names]
fig, ax = plt.subplots(1, 3, figsize=(10, 3))
for k, n in enumerate(names):
    ax[0].errorbar([k], [vals[k] - round(vals[k])], yerr=[errs[k]], fmt="o", capsize=4)
ax[0].set_xticks(range(4)); ax[0].set_xticklabels([f"{n}\n{vals[i]:.1f}" for i, n in enumerate(names)]); ax[0].set_title("camera (px, +-1 sigma)")
rpy, srpy = res["hand_eye"]["rpy_deg"], sig.get("rpy_deg", [0, 0, 0])
ax[1].errorbar(range(3), [a - round(a) for a in rpy], yerr=srpy, fmt="o", capsize=4)
ax[1].set_xticks(range(3)); ax[1].set_xticklabels([f"{n}\n{a:.2f}" for n, a in zip(("alpha", "beta", "gamma"), rpy)]); ax[1].set_title("hand-eye rotation (deg)")
t, st = res["hand_eye"]["t"], sig.get("t", [0, 0, 0])
ax[2].errorbar(range(3), [a - round(a) for a in t], yerr=st, fmt="o", capsize=4)
ax[2].set_xticks(range(3)); ax[2].set_xticklabels([f"{n}\n{a:.2f}" for n, a in zip(("t_x", "t_y", "t_z"), t)]); ax[2].set_title("hand-eye translation (mm)")
plt.tight_layout(); plt.savefig(f"{d}/parameters.png", dpi=100); plt.close()

idf = res.get("identification")
test = "station-clustered Wald test" if idf and idf.get("test") == "station-clustered Wald" else "F-test"
if idf:
    plt.figure(figsize=(5, 3))
    plt.bar([0, 1], [idf["F1"], idf["F2"]], color="tab:blue", label="statistic")
    plt.plot([-0.4, 0.4], [idf["F1_crit"]] * 2, "r-", [0.6, 1.4], [idf["F2_crit"]] * 2, "r-")
    plt.xticks([0, 1], ["F1 (any distortion)", "F2 (tangential)"]); plt.yscale("log")
    plt.title(f"{test}, alpha {idf['alpha']}: {idf['chosen']}"); plt.tight_layout(); plt.savefig(f"{d}/ftest.png", dpi=100); plt.close()

md = [f"# Calibration report\n", f"Session `{session}`, result `{result}`.\n",
      f"Model **{res['model']}**; rms {res.get('rms_px', 0):.3f} px, sigma0 {res.get('sigma0_px', 0):.3f} px, "
      f"{res.get('iterations', '?')} iterations, {res.get('stations', '?')} stations, {res.get('observations', '?')} observations, "
      f"{sum(rej)} rejected as outliers.\n",
      "| parameter | value | sigma |", "| --- | ---: | ---: |"]
lens, slens = res["camera"].get("lens"), sig.get("lens", {})  # OpenCV's lens: its coefficients there
for n in ("fx", "fy", "u0", "v0"):
    md.append(f"| {n} | {res['camera'][n]:.6g} | {sig.get(n, 0):.3g} |")
for n in (("k1", "k2", "p1", "p2", "k3") if lens else ("k1", "p1", "p2")):
    md.append(f"| {n} | {(lens or res['camera'])[n]:.6g} | {(slens if lens else sig).get(n, 0):.3g} |")
for n, a, s in zip(("alpha", "beta", "gamma"), rpy, srpy): md.append(f"| {n} (deg) | {a:.5f} | {s:.3g} |")
for n, a, s in zip(("t_x", "t_y", "t_z"), t, st): md.append(f"| {n} (mm) | {a:.4f} | {s:.3g} |")
md.append("")
for wng in res.get("warnings", []):
    md.append(f"- warning: **{wng['parameter']}** is weakly determined ({wng['sigma_effect_px']:.2f} px at the corner); add {wng['add']}")
md += ["", "![residuals](residuals.png)", "", "![per-station rms](stations.png)", "", "![coverage](coverage.png)", "", "![parameters](parameters.png)", ""]
if idf:
    md += [f"{test}: F1 {idf['F1']:.3g} (critical {idf['F1_crit']:.3g}), F2 {idf['F2']:.3g} (critical {idf['F2_crit']:.3g}) -> {idf['chosen']}", "", f"![{test}](ftest.png)", ""]
open(f"{d}/report.md", "w").write("\n".join(md) + "\n")
print(f"acal-report: wrote {d}/report.md and its plots")
