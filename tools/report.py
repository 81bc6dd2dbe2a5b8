# SPDX-License-Identifier: Apache-2.0
"""acal-report's plots and page: residuals.tsv and the result JSON in DIR -> PNGs and report.md."""
import json, math, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d, session, result = sys.argv[1], sys.argv[2], sys.argv[3]
res = json.load(open(result))
# the names the library prints (lib/lens.c: acal_model_name, acal_mount_name, acal_sigma_kind_test)
MODELS = ("none", "radial", "radial+tangential", "opencv-k1", "opencv-k1k2", "opencv-k1k2p1p2", "opencv")
MOUNTS, TESTS = ("eye-in-hand", "eye-to-hand"), ("F", "station-clustered Wald", "robot-noise Wald")
def bad(what): print(f"{result}: {what}", file=sys.stderr); sys.exit(2)
for key, known in (("model", MODELS), ("mount", MOUNTS)):
    if key in res and res[key] not in known: bad(f"{key} '{res[key]}' is none of {', '.join(known)}")
rows = [l.split() for l in open(f"{d}/residuals.tsv") if l.strip() and not l.startswith("#")]
j = [int(r[0]) for r in rows]; u = [float(r[2]) for r in rows]; v = [float(r[3]) for r in rows]
eu = [float(r[4]) for r in rows]; ev = [float(r[5]) for r in rows]
rejected = set(tuple(x) for x in res.get("rejected", []))
rej = [1 if (int(r[0]), int(r[1])) in rejected else 0 for r in rows]
w, h = res.get("image", [max(u) + 1, max(v) + 1])
good = [k for k in range(len(rej)) if not rej[k]]
mags = sorted((eu[k] ** 2 + ev[k] ** 2) ** 0.5 for k in good) or [1.0]
p95 = mags[int(0.95 * (len(mags) - 1))] or 1.0
ARROWS_MAX = 2000  # beyond this many observations single arrows cover each other: the binned field instead


def binned_field(ax, nx=16):
    """Mean residual vector per image cell (nx across, square cells), drawn from the
    cell's centre and coloured by the cell's observation count; returns the scale."""
    ny = max(1, round(nx * h / w))
    cw, ch = w / nx, h / ny
    su, sv, n = {}, {}, {}
    for k in good:
        c = (min(int(u[k] / cw), nx - 1), min(int(v[k] / ch), ny - 1))
        su[c] = su.get(c, 0) + eu[k]; sv[c] = sv.get(c, 0) + ev[k]; n[c] = n.get(c, 0) + 1
    cells = sorted(n)
    mu = [su[c] / n[c] for c in cells]; mv = [sv[c] / n[c] for c in cells]
    big = sorted((a * a + b * b) ** 0.5 for a, b in zip(mu, mv)) or [1.0]
    sc = float(f"{0.4 * cw / (big[int(0.95 * (len(big) - 1))] or 1.0):.2g}")  # 95th-percentile mean at 40% of a cell
    q = ax.quiver([(c[0] + 0.5) * cw for c in cells], [(c[1] + 0.5) * ch for c in cells], [sc * a for a in mu],
                  [sc * b for b in mv], [n[c] for c in cells], angles="xy", scale_units="xy", scale=1, width=0.004,
                  cmap="viridis")
    plt.colorbar(q, ax=ax, label="observations in the cell", shrink=0.8)
    ax.set_xlim(0, w); ax.set_ylim(h, 0); ax.set_aspect("equal")
    ax.set_title(f"mean residual per {cw:.0f} x {ch:.0f} px cell, x{sc:g}"); ax.set_xlabel("u (px)"); ax.set_ylabel("v (px)")
    return sc


large = len(good) > ARROWS_MAX
fig, ax = plt.subplots(figsize=(7.5, 7 * h / w))
if large:
    binned_field(ax)
else:
    scale = float(f"{0.025 * w / p95:.2g}")  # the 95th-percentile residual drawn at 2.5% of the width
    ax.quiver([u[k] for k in good], [v[k] for k in good], [scale * eu[k] for k in good], [scale * ev[k] for k in good],
              angles="xy", scale_units="xy", scale=1, width=0.002, color="tab:blue")
    ax.set_xlim(0, w); ax.set_ylim(h, 0); ax.set_aspect("equal")
    ax.set_title(f"residual vectors x{scale:g} over the image"); ax.set_xlabel("u (px)"); ax.set_ylabel("v (px)")
bad = [k for k in range(len(rej)) if rej[k]]
if bad:
    ax.plot([u[k] for k in bad], [v[k] for k in bad], "rx", ms=4, label="rejected")
    ax.legend()
plt.tight_layout(); plt.savefig(f"{d}/residuals.png", dpi=100); plt.close()

fig, ax = plt.subplots(figsize=(7.5, 7 * h / w)); binned_field(ax)
plt.tight_layout(); plt.savefig(f"{d}/residual_field.png", dpi=100); plt.close()

# histogram of the residual components against the normal of sigma0 (what the model expects)
comp = [eu[k] for k in good] + [ev[k] for k in good]
s0 = res.get("sigma0_px") or (sum(c * c for c in comp) / max(len(comp), 1)) ** 0.5
lim = max(4 * s0, max((abs(c) for c in comp), default=1.0))
fig, ax = plt.subplots(1, 2, figsize=(10, 3.2))
ax[0].hist(comp, bins=60, range=(-lim, lim), density=True, color="tab:blue", label="u and v components")
xs = [-lim + 2 * lim * i / 200 for i in range(201)]
ax[0].plot(xs, [math.exp(-0.5 * (x / s0) ** 2) / (s0 * (2 * math.pi) ** 0.5) for x in xs], "r-", label=f"normal, sigma0 {s0:.3g} px")
ax[0].set_xlabel("residual component (px)"); ax[0].set_ylabel("density"); ax[0].legend(fontsize=8)
ax[0].set_title(f"{len(good)} observations")
ax[1].hist(mags, bins=60, color="tab:blue")
ax[1].axvline(p95, color="k", ls="--", label=f"95th percentile {p95:.3g} px"); ax[1].legend(fontsize=8)
ax[1].set_xlabel("|residual| (px)"); ax[1].set_ylabel("observations"); ax[1].set_title("residual lengths")
plt.tight_layout(); plt.savefig(f"{d}/histogram.png", dpi=100); plt.close()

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
to_hand = res.get("mount") == "eye-to-hand"
tr = res["camera_base" if to_hand else "hand_eye"]
what = "camera -> base" if to_hand else "hand-eye"
rpy, srpy = tr["rpy_deg"], sig.get("rpy_deg", [0, 0, 0])
ax[1].errorbar(range(3), [a - round(a) for a in rpy], yerr=srpy, fmt="o", capsize=4)
ax[1].set_xticks(range(3)); ax[1].set_xticklabels([f"{n}\n{a:.2f}" for n, a in zip(("alpha", "beta", "gamma"), rpy)]); ax[1].set_title(f"{what} rotation (deg)")
t, st = tr["t"], sig.get("t", [0, 0, 0])
ax[2].errorbar(range(3), [a - round(a) for a in t], yerr=st, fmt="o", capsize=4)
ax[2].set_xticks(range(3)); ax[2].set_xticklabels([f"{n}\n{a:.2f}" for n, a in zip(("t_x", "t_y", "t_z"), t)]); ax[2].set_title(f"{what} translation (mm)")
plt.tight_layout(); plt.savefig(f"{d}/parameters.png", dpi=100); plt.close()

idf = res.get("identification")
if idf and idf.get("test", "F") not in TESTS: bad(f"identification.test '{idf['test']}' is none of {', '.join(TESTS)}")
test = idf["test"] + " test" if idf and idf.get("test", "F") != "F" else "F-test"
if idf:
    plt.figure(figsize=(5, 3))
    plt.bar([0, 1], [idf["F1"], idf["F2"]], color="tab:blue", label="statistic")
    plt.plot([-0.4, 0.4], [idf["F1_crit"]] * 2, "r-", [0.6, 1.4], [idf["F2_crit"]] * 2, "r-")
    plt.xticks([0, 1], ["F1 (any distortion)", "F2 (tangential)"]); plt.yscale("log")
    plt.title(f"{test}, alpha {idf['alpha']}: {idf['chosen']}"); plt.tight_layout(); plt.savefig(f"{d}/ftest.png", dpi=100); plt.close()

md = [f"# Calibration report\n", f"Session `{session}`, result `{result}`.\n",
      f"Model **{res['model']}**; rms {res.get('rms_px', 0):.3f} px per coordinate "
      f"({res.get('rms_px_2d', res.get('rms_px', 0) * 2 ** 0.5):.3f} px per point, 2-D), sigma0 {res.get('sigma0_px', 0):.3f} px, "
      f"{res.get('iterations', '?')} iterations, {res.get('stations', '?')} stations, {res.get('observations', '?')} observations, "
      f"{sum(rej)} rejected as outliers.\n",
      ("Mount **eye-to-hand**: a camera fixed in the cell. The transform is camera -> base "
       "(`X_base = R X_camera + t`, the ROS static transform `base_link -> camera_optical_frame`); "
       "the points are in the flange frame (`tool0`).\n") if to_hand else
      ("Mount **eye-in-hand**: the camera on the flange. The transform is camera -> gripper "
       "(`X_gripper = R X_camera + t`, the ROS static transform `tool0 -> camera_optical_frame`).\n"),
      "The camera frame is the optical frame: z forward, x right, y down in the image.\n",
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
md += ["", (f"{len(good)} observations: the residuals are shown as the mean vector per image cell "
             f"(more than {ARROWS_MAX} arrows cover each other)." if large else "Residual vectors:"),
       "", "![residuals](residuals.png)", "", "Mean residual per image cell: a systematic pattern (a swirl, "
       "vectors growing outwards) is lens or model error; noise averages out.", "", "![residual field](residual_field.png)", "",
       f"Residual histogram: the components should follow the normal of sigma0; heavy tails are outliers "
       f"(95th percentile of the lengths {p95:.3g} px).", "", "![histogram](histogram.png)", "", "![per-station rms](stations.png)", "", "![coverage](coverage.png)", "", "![parameters](parameters.png)", ""]
if idf:
    md += [f"{test}: F1 {idf['F1']:.3g} (critical {idf['F1_crit']:.3g}), F2 {idf['F2']:.3g} (critical {idf['F2_crit']:.3g}) -> {idf['chosen']}", "", f"![{test}](ftest.png)", ""]
if res.get("targets"):  # sessions with target/tpoint lines
    md += ["## Targets", "", "Each target's pose where it is fixed (X = scale R x + t), with its sigmas.", "",
           "| target | frame | points | t (mm) | sigma t (mm) | sigma rotation (deg) | scale |", "| --- | --- | ---: | --- | --- | --- | --- |"]
    for g in res["targets"]:
        sg = g.get("sigma", {})
        fmt = lambda v, f: "-" if v is None else " ".join(format(x, f) for x in v)
        sc = f"{g['scale']:.6f}" + (f" +- {sg['scale']:.6f}" if g.get("scale_estimated") and "scale" in sg else "")
        md.append(f"| {g['id']} {g['name']} | {g['frame']} | {g['points']} | {fmt(g['t'], '.3f')} | {fmt(sg.get('t'), '.3g')} | "
                  f"{fmt(sg.get('rotation_deg'), '.3g')} | {sc} |")
    md.append("")
xv = res.get("cross_validation")  # acal-calibrate --cross-validate K
if xv:
    fig = lambda v, f=".3f": "-" if v is None else format(v, f)
    md += ["## Cross-validation", "", f"{xv['folds']} folds (station j in fold j mod {xv['folds']}): each fold's stations "
           "predicted from their robot poses by a calibration on the other folds. Held out, over "
           f"{xv['obs']} observations: rms {fig(xv['rms_px'])} px (95th percentile {fig(xv['p95_px'])} px) 2-D, "
           f"{fig(xv['rms_mm'])} mm (95th percentile {fig(xv['p95_mm'])} mm) at the points' depth; the fit's own rms is "
           f"{res.get('rms_px_2d', 0):.3f} px.", "", "| station | fold | obs | rms px | p95 px | rms mm |",
           "| ---: | ---: | ---: | ---: | ---: | ---: |"]
    md += [f"| {s['station']} | {s['fold']} | {s['obs']} | {s['rms_px']:.3f} | {s['p95_px']:.3f} | {s['rms_mm']:.3f} |" for s in xv["per_station"]]
    md += [""] + [f"- fold {f['fold']} failed: {f['error']}" for f in xv["failed_folds"]]
    if xv["unpredicted_obs"]:
        md.append(f"- not predicted: {xv['unpredicted_obs']} observations of points {', '.join(map(str, xv['unpredicted_points']))} (not in their fold's training)")
    md.append("")
open(f"{d}/report.md", "w").write("\n".join(md) + "\n")
print(f"acal-report: wrote {d}/report.md and its plots")
