# SPDX-License-Identifier: Apache-2.0
"""The frames of both camera mounts, and which way each transform goes:
docs/img/frames.png (README; docs/tools.md, "Camera mounts").  usage: frames.py OUT.png"""
import sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def rot(axis, deg):
    a = np.radians(deg); c, s = np.cos(a), np.sin(a)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def triad(ax, R, t, name, L=0.12, lw=2):
    """A frame's axes (x red, y green, z blue) and its name."""
    for k, col in enumerate(("tab:red", "tab:green", "tab:blue")):
        e = t + L * R[:, k]
        ax.plot(*zip(t, e), color=col, lw=lw)
        ax.text(*(t + 1.15 * L * R[:, k]), "xyz"[k], color=col, fontsize=7)
    ax.text(*(t + np.array([0.02, 0.02, -0.07])), name, fontsize=8, weight="bold")


def arrow(ax, a, b, text, col="k", off=(0, 0, 0.03)):
    """A transform X_a = T X_b drawn from b's origin to a's, with its name."""
    ax.quiver(*b, *(a - b), color=col, arrow_length_ratio=0.08, lw=1.2, linestyle="--")
    ax.text(*((a + b) / 2 + np.array(off)), text, color=col, fontsize=7.5, ha="center")


def robot(ax, base, flange):
    """A two-link arm from the base to the flange (schematic)."""
    elbow = np.array([base[0] + 0.05, base[1] + 0.05, flange[2] + 0.25])
    ax.plot(*zip(base, elbow, flange), color="0.55", lw=5, solid_capstyle="round")


def setup(ax, title):
    ax.set_title(title, fontsize=10)
    ax.set_xlim(-0.1, 0.9); ax.set_ylim(-0.4, 0.6); ax.set_zlim(0, 1.0)
    ax.set_box_aspect((1, 1, 1)); ax.view_init(elev=18, azim=-58)
    ax.set_xticks([]); ax.set_yticks([]); ax.set_zticks([])


def main(out):
    # optical frame: z along the line of sight, x right, y down in the image
    fig = plt.figure(figsize=(11, 5.4))
    base_R, base_t = np.eye(3), np.zeros(3)

    # eye-in-hand: camera on the flange, points fixed in the cell
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    setup(ax, "eye-in-hand (mount eye-in-hand, the default)")
    fl_t, fl_R = np.array([0.55, 0.05, 0.6]), rot("x", 180)          # flange facing down
    cam_R = fl_R @ rot("z", 90); cam_t = fl_t + fl_R @ np.array([0.0, 0.07, 0.05])
    pts = np.array([[0.6 + 0.05 * i, -0.05 + 0.05 * j, 0.0] for i in range(3) for j in range(3)])
    robot(ax, base_t, fl_t)
    ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], color="k", s=10)
    ax.text(0.75, 0.2, 0.0, "points (fixed in the cell):\npoints_base", fontsize=7.5)
    triad(ax, base_R, base_t, "base_link")
    triad(ax, fl_R, fl_t, "tool0 (flange)", L=0.13)
    triad(ax, cam_R, cam_t, "camera_optical_frame", L=0.13)
    ax.plot(*zip(cam_t, cam_t + 0.5 * cam_R[:, 2]), color="tab:blue", lw=0.6, ls=":")
    arrow(ax, fl_t, base_t, "session pose: flange -> base", col="0.3", off=(0.05, 0.05, -0.12))
    arrow(ax, fl_t + np.array([0, 0, 0.001]), cam_t, "hand_eye: camera -> gripper\n(R_cam2gripper; tf tool0 -> camera)",
          col="tab:purple", off=(0.02, 0.18, 0.12))

    # eye-to-hand: camera fixed in the cell, points on the gripper
    ax = fig.add_subplot(1, 2, 2, projection="3d")
    setup(ax, "eye-to-hand (mount eye-to-hand)")
    fl_t, fl_R = np.array([0.45, 0.1, 0.45]), rot("x", 180) @ rot("y", 20)
    cam_t = np.array([0.75, -0.3, 0.95])
    look = (fl_t - cam_t) / np.linalg.norm(fl_t - cam_t)         # the camera looks at the gripper
    x = np.cross(look, [0, 0, 1]); x /= np.linalg.norm(x); y = np.cross(look, x)
    cam_R = np.column_stack((x, y, look))
    pts = np.array([fl_t + fl_R @ np.array([-0.03 + 0.03 * i, -0.02 + 0.02 * j, 0.11]) for i in range(3) for j in range(3)])
    robot(ax, base_t, fl_t)
    ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], color="k", s=10)
    ax.text(*(pts[0] + np.array([0.05, 0.25, -0.3])), "points (on the gripper):\npoints, points_frame gripper", fontsize=7.5)
    triad(ax, base_R, base_t, "base_link")
    triad(ax, fl_R, fl_t, "tool0 (flange)", L=0.13)
    triad(ax, cam_R, cam_t, "camera_optical_frame", L=0.13)
    ax.plot(*zip(cam_t, cam_t + 0.45 * look), color="tab:blue", lw=0.6, ls=":")
    arrow(ax, fl_t, base_t, "session pose: flange -> base", col="0.3", off=(0.05, 0.05, -0.12))
    arrow(ax, base_t, cam_t, "camera_base: camera -> base\n(R_cam2base; tf base_link -> camera)", col="tab:purple",
          off=(0.0, -0.1, 0.3))
    fig.text(0.5, 0.02, "Optical camera frame: z along the line of sight, x right, y down in the image.  "
             "Every transform A -> B maps coordinates: X_B = R X_A + t.", ha="center", fontsize=9)
    plt.subplots_adjust(left=0.01, right=0.99, top=0.93, bottom=0.06, wspace=0.02)
    fig.savefig(out, dpi=90)


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        sys.exit(0 if len(sys.argv) == 2 else 2)
    main(sys.argv[1])
