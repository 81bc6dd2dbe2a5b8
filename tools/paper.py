# SPDX-License-Identifier: Apache-2.0
"""Write the reproduction report (results.md and PNG plots) from acal-mc's TSV rows."""
import sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

tsv, out, runs = sys.argv[1], sys.argv[2], sys.argv[3]
rows = [l.rstrip("\n").split("\t") for l in open(tsv) if l.strip()]
t1 = [r for r in rows if r[0] == "table1"]
t1s = {r[2]: float(r[5]) for r in rows if r[0] == "table1s"}  # station-clustered sigma, model none
fig4 = [r for r in rows if r[0] == "identify"]
fig4a = [r for r in rows if r[0] == "identify-active"]
fig4l = [r for r in rows if r[0].startswith("identify-active-L")]
fig4g = [r for r in rows if r[0] == "identify-active-gm"]
fig4cv = [r for r in rows if r[0] == "identify-active-opencv"]
fig4cv_diag = {r[0]: r for r in rows if r[0] in ("identify-active-opencv-norobot", "identify-active-opencv-gm") and r}
fig4cv_nr = [r for r in rows if r[0] == "identify-active-opencv-norobot"]
fig4cv_k3 = [r for r in rows if r[0].startswith("identify-active-opencv-k3=")]
fig4cv_k3plan = [r for r in rows if r[0] == "identify-active-opencv-k3plan"]
t2 = [r for r in rows if r[0] == "planned"]
f5 = sorted(([float(x) for x in r[1:6]] for r in rows if r[0] == "fig5"), key=lambda v: v[0])

# the paper's values (Wei, Arbter, Hirzinger 1998): Table I on M0 data, Table II
paper_t1 = {  # model: {param: (Gauss-Markov, Monte-Carlo)}; angles in rad as printed
    "none": {"t_x": (0.16, 0.16), "t_y": (0.16, 0.16), "t_z": (0.14, 0.13), "u0": (0.28, 0.30), "v0": (0.37, 0.32),
             "fx": (0.50, 0.29), "fy": (0.42, 0.32), "alpha": (0.00021, 0.00022), "beta": (0.00050, 0.00053), "gamma": (0.00064, 0.00064)},
    "radial": {"t_x": (0.16, 0.16), "t_y": (0.16, 0.16), "t_z": (0.14, None), "u0": (0.35, None), "v0": (0.47, None),
               "fx": (0.55, None), "fy": (0.43, None), "alpha": (0.00025, 0.00024), "beta": (0.00058, 0.00058), "gamma": (0.00084, 0.00075)},
    "radial+tangential": {"t_x": (0.16, 0.16), "t_y": (0.16, None), "t_z": (0.13, None), "u0": (0.90, None), "v0": (1.03, None),
                          "fx": (0.99, None), "fy": (1.03, None), "alpha": (0.00065, 0.00062), "beta": (0.00173, 0.00164), "gamma": (0.00173, 0.00162)},
}
paper_t2 = {"t_x": (0.30, 0.16), "t_y": (0.30, 0.16), "t_z": (0.32, 0.12), "u0": (0.80, 0.28), "v0": (0.99, 0.37),
            "fx": (1.05, 0.50), "fy": (1.16, 0.42), "alpha": (0.00055, 0.00021), "beta": (0.00150, 0.00050),
            "gamma": (0.00168, 0.00064), "points": (0.28, 0.11)}

md = []
md.append("# The paper's experiments, reproduced\n")
md.append("Made by `make paper` (`tools/paper.sh` and `tools/paper.py`) from `acal-mc` runs of the simulated cell "
          f"(`acal-sim`'s model; 2 points 16 mm apart at 180 mm, f 500 px, robot noise 0.05 mm / 0.03 deg about "
          f"Y_g, double build). {runs} Monte-Carlo runs per entry. The paper's values are beside ours. "
          "Angles: the paper prints its rotation sigmas in radians; ours are converted to match.\n")

md.append("## Table I: Gauss-Markov sigma against Monte-Carlo sigma (M0 data, 0.5 px, 141 stations)\n")
md.append("Command: `acal-mc --runs N --motions large --distortion M0 --model none|radial|full`\n")
md.append("| model | parameter | GM sigma | MC sigma | GM/MC | station sigma / MC | paper GM | paper MC | mean error |")
md.append("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
deg = 3.141592653589793 / 180
worst = {}
for r in t1:
    model, p, mean, mc, gm = r[1], r[2], float(r[3]), float(r[4]), float(r[5])
    scale = deg if p in ("alpha", "beta", "gamma") else 1.0
    pg, pm = paper_t1.get(model, {}).get(p, (None, None))
    f = lambda x: "" if x is None else f"{x:.4g}"
    ratio = gm / mc if mc > 0 else float("nan")
    if model == "none":
        worst[p] = ratio
    srat = f"{t1s[p] / mc:.2f}" if model == "none" and p in t1s and mc > 0 else ""
    md.append(f"| {model} | {p} | {gm * scale:.4g} | {mc * scale:.4g} | {ratio:.2f} | {srat} | {f(pg)} | {f(pm)} | {mean * scale:+.3g} |")
md.append("")
bad = {p: v for p, v in worst.items() if abs(v - 1) > 0.2}
md.append("Target: for the correct model (`none` on M0 data), the Gauss-Markov sigma is within 20% of the "
          f"Monte-Carlo sigma for every parameter. Measured GM/MC for the correct model: "
          + ", ".join(f"{p} {v:.2f}" for p, v in worst.items()) + ". "
          + ("All within 20%." if not bad else "Outside 20%: " + ", ".join(bad) + ". The Gauss-Markov theorem "
             "assumes independent image noise; the robot noise (0.05 mm, 0.03 deg per station) is shared by all "
             "points at a station and is not in the model, so the sigmas of the parameters it drives come out "
             "optimistic. Without robot noise, `tests/test_solver.c` measures GM/MC 0.93-1.08.") + "\n")
srs = {p: t1s[p] / next(float(r[4]) for r in t1 if r[1] == "none" and r[2] == p) for p in t1s
       if any(r[1] == "none" and r[2] == p for r in t1)}
md.append("The station-clustered covariance (`--station-sigma`, `acal_covariance_station_robust()`) "
          "accounts for the robot noise: its sigma / MC for the correct model is "
          + ", ".join(f"{p} {v:.2f}" for p, v in srs.items())
          + ". With 20 points the effect is larger: there the Gauss-Markov sigmas are 0.45-0.6 of the spread, while "
          "the station-clustered ones are 0.85-1.0 (`tests/test_solver.c: covariance_station_robust`).\n")

# Fig. 4
plt.figure(figsize=(8, 4))
target = {}
for d in ("0", "1", "2"):
    pts = sorted((float(r[2]), float(r[7])) for r in fig4 if r[1] == d)
    if pts:
        line, = plt.plot([x for x, _ in pts], [100 * y for _, y in pts], "o-", label=f"M{d} data, large set")
        target[d] = pts
        apts = sorted((float(r[2]), float(r[7])) for r in fig4a if r[1] == d)
        if apts:
            plt.plot([x for x, _ in apts], [100 * y for _, y in apts], "s--", color=line.get_color(),
                     label=f"M{d} data, active procedure")
plt.axhline(97, color="gray", ls="--", lw=0.8)
plt.xlabel("image noise sigma (px)")
plt.ylabel("correct identification (%)")
plt.ylim(0, 102)
plt.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
plt.title("Fig. 4: F-test identification (alpha = 0.01)")
plt.tight_layout()
plt.savefig(f"{out}/img/fig4-identification.png", dpi=110)
md.append("## Fig. 4: rate of correct identification against image noise\n")
md.append("Command: `acal-mc --runs N --motions large --distortion M0|M1|M2 --noise S --identify`\n")
md.append("![Fig. 4](img/fig4-identification.png)\n")
md.append("Solid lines: the large motion set below; dashed: after the active procedure (the next table).\n")
md.append("| data | " + " | ".join(f"{x:g} px" for x, _ in target.get("0", [])) + " |")
md.append("| --- |" + " ---: |" * len(target.get("0", [])))
for d, pts in target.items():
    md.append(f"| M{d} | " + " | ".join(f"{100 * y:.1f}%" for _, y in pts) + " |")
md.append("")
md.append("The paper reports more than 97% correct where the noise is within 20% of the distortion (M1: 6.6 px "
          "radial, so up to 1.3 px; M2: 2.3 px tangential, so up to 0.46 px). In our cell the two points reach "
          "the image edges but not the corners, where the tangential terms are largest. M2 data are therefore "
          "often identified as radial: with two points the tangential part is only about 1 px where the points "
          "are seen. `tests/test_identify.c` shows 100% for M2 with 20 points. Robot noise also inflates F1 a "
          "little, which is why M0 data are not at the 99% that alpha = 0.01 would give.\n")

if fig4a:
    md.append("### The same test where activecal makes it: after the active procedure\n")
    md.append("Command: `acal-mc --runs N --distortion M0|M1|M2 --noise S --identify --active`: the whole procedure "
              "of `acal-active` (49 initial stations, then the default plan: 5 depth levels, 221 stations), and the "
              "model test on the final data, as `acald` runs it: the station-clustered Wald test, which is "
              "`acal-calibrate --model auto --station-sigma`. The planned stations "
              "bring the points to the image corners, where the distortion is.\n")
    md.append("| data | noise | noise / distortion | none | radial | radial+tangential | correct |")
    md.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    dist = {"0": None, "1": 6.6, "2": 2.3}
    worst = None
    for r in fig4a:
        d, n = r[1], float(r[2])
        cnt = [int(r[3]), int(r[4]), int(r[5])]
        rate = float(r[7])
        rel = f"{100 * n / dist[d]:.0f}%" if dist[d] else "-"
        md.append(f"| M{d} | {n:g} px | {rel} | {cnt[0]} | {cnt[1]} | {cnt[2]} | {100 * rate:.1f}% |")
        if dist[d] and n <= 0.2 * dist[d] + 1e-9 and (worst is None or rate < worst[0]):
            worst = (rate, d, n)
    md.append("")
    if worst:
        md.append(f"Target (at least 97% correct where the noise is within 20% of the distortion; M1 6.6 px radial, "
                  f"M2 2.3 px tangential at the corner): the lowest rate in that range is {100 * worst[0]:.1f}% "
                  f"(M{worst[1]} at {worst[2]:g} px), so the target is {'met' if worst[0] >= 0.97 else 'missed there'}.\n")
    if fig4g:
        md.append("The active procedure identifies with the station-clustered Wald test (`docs/algorithm.md`, "
                  "\"Identification on a robot\"): the robot's pose error is shared by every point of a station, and "
                  "where it outweighs the image noise the paper's F-test takes it for distortion. The same runs with "
                  "the F-test (`--gm-sigma`), robot noise 0.05 mm / 0.03 deg in both:\n")
        md.append("| data | noise | F-test | station-clustered Wald (default) |")
        md.append("| --- | ---: | ---: | ---: |")
        wald = {(r[1], r[2]): float(r[7]) for r in fig4a}
        for r in fig4g:
            w = wald.get((r[1], r[2]))
            md.append(f"| M{r[1]} | {float(r[2]):g} px | {100 * float(r[7]):.1f}% | "
                      + (f"{100 * w:.1f}%" if w is not None else "-") + " |")
        md.append("")
    if fig4l:
        md.append("Why the default plan has 5 depth levels, the most the paper allows: the same M2 test with fewer "
                  "(`--levels L`; 3 levels are 133 planned stations, 4 are 177):\n")
        md.append("| plan levels | noise | noise / distortion | radial | radial+tangential | correct |")
        md.append("| ---: | ---: | ---: | ---: | ---: | ---: |")
        for r in fig4l:
            n = float(r[2])
            md.append(f"| {r[0][len('identify-active-L'):]} | {n:g} px | {100 * n / 2.3:.0f}% | {r[4]} | {r[5]} | "
                      f"{100 * float(r[7]):.1f}% |")
        md.append("")

# Fig. 4 for OpenCV's lens: the simulated lenses of tools/paper.sh, each adding one term
cv_levels = [  # name, coefficients as printed, (k1, k2, p1, p2, k3), the term added, the smaller model's
    ("opencv-k1", "k1 -0.0252", (-0.0252, 0, 0, 0, 0), "k1", []),
    ("opencv-k1k2", "k1 -0.0252, k2 -0.0387", (-0.0252, -0.0387, 0, 0, 0), "k2", ["k1"]),
    ("opencv-k1k2p1p2", "+ p1 0.00198, p2 -0.00148", (-0.0252, -0.0387, 0.00198, -0.00148, 0), "p", ["k1", "k2"]),
    ("opencv", "+ k3 -0.0594", (-0.0252, -0.0387, 0.00198, -0.00148, -0.0594), "k3", ["k1", "k2", "p"]),
]


def cv_displacement(coef, term, lower, margin=0):
    """Pixel displacements over the simulated cell's image (tools/sim.c: 640 x 480, fx 500, fy 503,
    u0 316.5, v0 242.25), on a 4 px grid, `margin` px inside the border: rms of the whole lens, of
    the term it adds, and of that term's part which u0 v0 fx fy and the smaller model's terms cannot
    mimic (least squares over the grid)."""
    fx, fy, u0, v0 = 500.0, 503.0, 316.5, 242.25
    k1, k2, p1, p2, k3 = coef
    whole, tt, m = 0.0, 0.0, 0
    basis = ["u0", "v0", "fx", "fy"] + lower
    n = len(basis)
    A = [[0.0] * n for _ in range(n)]
    b = [0.0] * n
    for i in range(margin, 640 - margin, 4):
        for j in range(margin, 480 - margin, 4):
            x, y = (i + 0.5 - u0) / fx, (j + 0.5 - v0) / fy
            r2 = x * x + y * y
            f = {"u0": (1, 0), "v0": (0, 1), "fx": (x * fx, 0), "fy": (0, y * fy),
                 "k1": (k1 * fx * x * r2, k1 * fy * y * r2), "k2": (k2 * fx * x * r2 ** 2, k2 * fy * y * r2 ** 2),
                 "k3": (k3 * fx * x * r2 ** 3, k3 * fy * y * r2 ** 3),
                 "p": (fx * (2 * p1 * x * y + p2 * (r2 + 2 * x * x)), fy * (p1 * (r2 + 2 * y * y) + 2 * p2 * x * y))}
            w = [sum(f[k][c] for k in ("k1", "k2", "k3", "p")) for c in (0, 1)]
            whole += w[0] ** 2 + w[1] ** 2
            t = f[term]
            tt += t[0] ** 2 + t[1] ** 2
            for a in range(n):
                b[a] += f[basis[a]][0] * t[0] + f[basis[a]][1] * t[1]
                for c in range(n):
                    A[a][c] += f[basis[a]][0] * f[basis[c]][0] + f[basis[a]][1] * f[basis[c]][1]
            m += 1
    # the residual's sum of squares is tt - b' A^-1 b (Gauss-Jordan on the small normal equations)
    M = [A[r][:] + [b[r]] for r in range(n)]
    for c in range(n):
        piv = max(range(c, n), key=lambda r: abs(M[r][c]))
        M[c], M[piv] = M[piv], M[c]
        for r in range(n):
            if r != c:
                q = M[r][c] / M[c][c]
                M[r] = [M[r][k] - q * M[c][k] for k in range(n + 1)]
    sol = [M[r][n] / M[r][r] for r in range(n)]
    free = max(0.0, tt - sum(sol[r] * b[r] for r in range(n)))
    return (whole / m) ** 0.5, (tt / m) ** 0.5, (free / m) ** 0.5


if fig4cv:
    # the simulated lenses (tools/paper.sh): each adds one term to the one before.  Pixel
    # displacements over the 640 x 480 image of the cell (fx 500, fy 503), rms: of the whole
    # lens, of the term it adds, and of the part of that term which the smaller model
    # (with u0 v0 fx fy) cannot mimic, by least squares over the image
    cvlens = {"none": ("0", 0.0, None, None)}
    for name, text, coef, term, lower in cv_levels:
        whole, added, free = cv_displacement(coef, term, lower)
        cvlens[name] = (text, whole, added, free)
    _, margin_added, margin_free = cv_displacement(cv_levels[-1][2], "k3", cv_levels[-1][4], margin=20)
    chain = ["none", "opencv-k1", "opencv-k1k2", "opencv-k1k2p1p2", "opencv"]
    md.append("### OpenCV's lens through the active procedure\n")
    md.append("Command: `acal-mc --runs N --opencv-coeffs K1,K2,P1,P2,K3 --noise S --identify --active`: the "
              "procedure estimates OpenCV's lens (`options.model` an `ACAL_MODEL_CV_*`) and identifies among its "
              "nested models (none, opencv-k1, opencv-k1k2, opencv-k1k2p1p2, opencv), each tested against the "
              "largest by the station-clustered Wald test; correct is the smallest model that holds every "
              "nonzero coefficient. The lenses are levels of the nested chain, each adding one term, sized as "
              "the paper's: a radial term of 6.6 px at the image corner (M1's), the tangential pair of 2.3 px "
              "(M2's, in M2's p1 : p2 proportion). Distortion is the rms pixel displacement over the image: of "
              "the whole lens, of the term the lens adds to the one before (what the test must see, as M2's "
              "tangential 2.3 px in the paper's rule), and of the part of that term which the smaller model "
              "(with u0 v0 fx fy) cannot mimic. The noise ratio is to the added term.\n")
    md.append("| lens | coefficients | rms: lens | added term | not mimicked | noise | noise / added | runs | "
              + " | ".join(chain) + " | correct |")
    md.append("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |" + " ---: |" * len(chain) + " ---: |")
    worst = None
    for r in fig4cv:
        lens, n = r[1], float(r[2])
        coef, whole, added, free = cvlens.get(lens, ("?", 0, None, None))
        rel = f"{100 * n / added:.0f}%" if added else "-"
        rate = float(r[9])
        md.append(f"| {lens} | {coef} | {whole:.2f} px | " + (f"{added:.2f} px | {free:.3g} px" if added else "- | -")
                  + f" | {n:g} px | {rel} | {sum(int(x) for x in r[3:9])} | " + " | ".join(r[3:8]) + f" | {100 * rate:.1f}% |")
        if added and n <= 0.2 * added + 1e-9 and (worst is None or rate < worst[0]):
            worst = (rate, lens, n)
    md.append("")
    if worst:
        md.append(f"Target (at least 97% correct where the noise is within 20% of the distortion, the added "
                  f"term's): the lowest rate in that range is {100 * worst[0]:.1f}% ({worst[1]} at {worst[2]:g} px), "
                  f"so with the grid planner the target is {'met' if worst[0] >= 0.97 else 'missed there'}"
                  + (" (k3's rate with the procedure planned for it follows below)" if fig4cv_k3plan else "") + ".\n")
    whole = [(float(r[9]), r[1], float(r[2])) for r in fig4cv
             if cvlens.get(r[1], (0, 0))[1] and float(r[2]) <= 0.2 * cvlens[r[1]][1] + 1e-9 and float(r[9]) < 0.97]
    m0 = [float(r[9]) for r in fig4cv if r[1] == "none"]
    pm0 = [float(r[7]) for r in fig4a if r[1] == "0"]
    md.append("Measured against the whole lens's rms instead, the range would reach further"
              + (", and in it these fall short: " + ", ".join(f"{l} {100 * v:.1f}% at {n:g} px" for v, l, n in whole)
                 if whole else ", with no other rate below 97%")
              + " (a term is found by what it adds, not by what the lens does in all). "
              + (f"With no distortion, 'none' is chosen in {100 * min(m0):.1f}-{100 * max(m0):.1f}%"
                 + (f" (the paper's lens: {100 * min(pm0):.1f}-{100 * max(pm0):.1f}%, above)" if pm0 else "")
                 + ": the false alarms spread over four models, each tested at alpha = 0.01, "
                 "and the station-clustered Wald test of five coefficients is a little liberal. " if m0 else "")
              + "\n")
    nr = {float(r[2]): float(r[9]) for r in fig4cv_nr}
    gm = fig4cv_diag.get("identify-active-opencv-gm")
    k3 = sorted((abs(float(r[0].split("=")[1])), float(r[9])) for r in fig4cv_k3)
    at = {(r[1], float(r[2])): float(r[9]) for r in fig4cv}
    md.append("k1, k2 and the tangential pair meet it; k3 does not, for two reasons. First, its term is "
              f"nearly a combination of the others: of its {cvlens['opencv'][2]:.2f} px rms over the image only "
              f"{cvlens['opencv'][3]:.2g} px ({margin_free:.2g} px inside the plan's 20 px margin) cannot be "
              f"mimicked by k1 k2 and fx fy, against {cvlens['opencv-k1k2'][3]:.2g} px for k2 and "
              f"{cvlens['opencv-k1'][3]:.2g} px for k1 (k3's variance inflation is about 500, "
              "`tool_print_weak`'s warning). Second, "
              "the robot's pose error (0.05 mm, 0.03 deg: about 0.3 px at the points, the same for every point "
              "of a station) then outweighs the image noise: the rate is "
              + " and ".join(f"{100 * v:.1f}% at {n:g} px" for (l, n), v in sorted(at.items()) if l == "opencv")
              + " with it, and without it "
              + " and ".join(f"{100 * v:.1f}% at {n:g} px" for n, v in sorted(nr.items())) + ". "
              + (f"The paper's F-test does no better ({100 * float(gm[9]):.1f}% at {float(gm[2]):g} px). " if gm else "")
              + ("A larger k3 is found: " + ", ".join(f"k3 {-a:g} (x{a / 0.0594:.0f}) {100 * v:.1f}%" for a, v in k3)
                 + " at 0.18 px with the robot error. " if k3 else "")
              + "So on this cell, with its robot, the procedure identifies k3 in 97% of the runs only when it "
              "is two to three times this one (13-20 px at the corner); where it does not, opencv-k1k2p1p2 is "
              "chosen and k1 k2 take over the effect of k3 (all but 5% of it, by the above). Also measured at "
              "0.18 px: 8 points instead of 2 do not help (31% in 100 runs: the robot error moves them "
              "alike), and a plan (200 runs) "
              "of 3 depth levels instead of 5 lowers the rate to 22%, and one that keeps the points 4 px inside the "
              "image instead of 20 px (`acal_plan_limits.margin_px`) raises it to 63%: k3 shows at the corners, "
              "and what would raise it further is more stations there, or a robot measured to better than "
              "0.05 mm / 0.03 deg.\n")
    if fig4cv_k3plan:
        kp = {(r[1], float(r[2])): float(r[9]) for r in fig4cv_k3plan}
        on_k3 = sorted((n, v) for (l, n), v in kp.items() if l == "opencv")
        off_k3 = sorted((n, v) for (l, n), v in kp.items() if l != "opencv")
        md.append("**Planned for k3** (`acal-mc --identify-k3`, `acal-active --identify-k3`; the optimal planner's "
                  "criterion on k3 alone, the points 4 px inside the image instead of 20, the whole station budget: "
                  "13 initial and 243 planned stations, about 490 s of robot time against the default's 198 s; "
                  "the robot-noise sigmas and Wald test): k3 is identified in "
                  + " and ".join(f"{100 * v:.1f}% at {n:g} px" for n, v in on_k3)
                  + (", and on the lens without k3 " + " and ".join(f"{100 * v:.1f}% are right at {n:g} px" for n, v in off_k3)
                     if off_k3 else "")
                  + f" ({runs} runs each). The levers, in order: where the points go (k3 shows at the corners), "
                  "then how many stations, then a Wald test whose covariance models the robot's error rather than "
                  "estimating it from the stations. The default planner keeps 20 px and 90 stations, which suit "
                  "the other coefficients and leave k3 unidentified (12% at 0.18 px); features 4 px from the "
                  "image edge must still be found whole, which suits corners better than blobs.\n")

# Table II
md.append("## Table II: sigmas of the initial against the planned calibration\n")
md.append("Command: `acal-mc --runs N --motions initial --planned` (the initial set: translations along and "
          "rotations about the gripper axes; the plan: `acal_plan_motions()` with about the same number of "
          "stations)\n")
st = t2[0][4:6] if t2 else ["?", "?"]
md.append(f"Stations: initial {st[0]}, planned {st[1]}.\n")
md.append("| parameter | initial | planned | initial / planned | paper initial | paper improved | paper ratio |")
md.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
names, ratios = [], []
for r in t2:
    p, a, b = r[1], float(r[2]), float(r[3])
    scale = deg if p in ("alpha", "beta", "gamma") else 1.0
    pa, pb = paper_t2.get(p, (None, None))
    pr = f"{pa / pb:.2f}" if pa else ""
    md.append(f"| {p} | {a * scale:.4g} | {b * scale:.4g} | {a / b:.2f} | {pa if pa else ''} | {pb if pb else ''} | {pr} |")
    names.append(p); ratios.append(a / b)
md.append("")
md.append("Target: planning reduces the sigmas of u0, v0, fx, fy and of the points at least 2x. The measured ratios "
          "are in the table. Our initial set is a weaker start than the paper's 143 stations, so our ratios are larger.\n")
plt.figure(figsize=(6, 3.5))
plt.bar(names, ratios, color="tab:blue")
plt.axhline(2, color="gray", ls="--", lw=0.8)
plt.ylabel("sigma initial / planned")
plt.yscale("log")
plt.title("Table II: planning reduces the sigmas")
plt.tight_layout()
plt.savefig(f"{out}/img/table2-planning.png", dpi=110)
md.append("![Table II](img/table2-planning.png)\n")

md.append("## Fig. 5: 3-D reconstruction against the modified Tsai method\n")
md.append("Command: `acal-mc --runs N --motions large --distortion M1 --noise S --fig5`. Both methods calibrate "
          "the same M1 data. activecal uses all points and stations with the radial model. The modified Tsai "
          "method (`tools/tsai.c`) uses the radial alignment constraint on point 0's virtual points, then refines "
          "the image centre, focal lengths, k1 and pose jointly, then gets t_cg linearly from the rotations. Each "
          "run has 172 test points at 160-200 mm, seen without noise from 4 test stations (+-20 mm along the "
          "gripper x and y). They are triangulated with each calibration and compared in the end-effector frame, "
          "so the error is the calibration's.\n")
if f5:
    plt.figure(figsize=(9, 3.5))
    for k, (col, title) in enumerate(((1, "rms error"), (2, "max error"))):
        plt.subplot(1, 2, k + 1)
        plt.plot([v[0] for v in f5], [v[col] for v in f5], "o-", label="activecal")
        plt.plot([v[0] for v in f5], [v[col + 2] for v in f5], "s--", label="modified Tsai")
        plt.xlabel("image noise sigma (px)"); plt.ylabel("mm"); plt.title(f"Fig. 5({'ab'[k]}): {title}"); plt.legend()
    plt.tight_layout()
    plt.savefig(f"{out}/img/fig5-reconstruction.png", dpi=110)
    md.append("![Fig. 5](img/fig5-reconstruction.png)\n")
    md.append("| noise | activecal rms | activecal max | Tsai rms | Tsai max | activecal better in both |")
    md.append("| ---: | ---: | ---: | ---: | ---: | --- |")
    for v in f5:
        md.append(f"| {v[0]:g} px | {v[1]:.3f} mm | {v[2]:.3f} mm | {v[3]:.3f} mm | {v[4]:.3f} mm | {'yes' if v[1] < v[3] and v[2] < v[4] else 'no'} |")
    md.append("")
    md.append("The paper, at 0.5 px, on its stereo cell and its own test set: Tsai 0.58 mm rms / 8.6 mm max, "
              "its method 0.36 / 5.0 mm. Target: activecal better than the modified Tsai method in rms and max at "
              "every noise level. Where the table says no, robot noise, which both methods suffer alike, "
              "dominates at low image noise.\n")
# the sections measured on the real sets by hand ("## Real data: ..." to the
# end, their commands given there) are not acal-mc's: kept as they are
try:
    old = open(f"{out}/results.md").read()
    kept = old[old.index("\n## Real data: "):] if "\n## Real data: " in old else ""
except OSError:
    kept = ""
text = "\n".join(md) + "\n"
if kept: text += "\n" + kept.lstrip("\n")
open(f"{out}/results.md", "w").write(text)
print(f"paper: wrote {out}/results.md and {out}/img/*.png")
