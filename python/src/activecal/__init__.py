# SPDX-License-Identifier: Apache-2.0
"""activecal: self-calibration of a robot-mounted camera (intrinsics, lens
distortion, hand-eye transform, points, sigmas) from tracked points of
unknown position.  The C library in double precision, with the tools' file
readers and writers: the same numbers and messages as ``acal-calibrate``.

    import activecal
    s = activecal.Session.read("session.acal")
    r = activecal.calibrate(s)
    print(r.hand_eye)
"""
from __future__ import annotations

import dataclasses
import json
import os
import warnings
from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np

from . import _core

__all__ = [
    "ActivecalError", "InputError", "CalibrationError", "ActivecalWarning", "Limits", "limits", "Target", "Session",
    "Poses", "read_poses", "Camera", "Identification", "ModelTest", "Summary", "WeakParameter", "TargetPose", "Sigmas",
    "Result", "calibrate", "read_result", "PARAM_NAMES",
]

PathLike = Union[str, "os.PathLike[str]"]
_STATUSES = _core.statuses()  # [(name, text)] by number
_PARAMS = _core.params()      # (name, symbol, unit, scale, json, kind, index), ACAL_P_* order
#: The globals in the order of ``Result.covariance``: camera and lens, the
#: hand-eye rotation increment w (rad), the translation (mm).
PARAM_NAMES: Tuple[str, ...] = tuple(p[0] for p in _PARAMS)
_NUM_CAMERA = sum(1 for p in _PARAMS if p[5] == 0)
_MOUNTS = ("eye-in-hand", "eye-to-hand")


# ---- errors and warnings ----
class ActivecalError(Exception):
    """An error of the library or of its input.  ``status`` is the library's
    status number (None where the failure is not one, e.g. an implausible
    fit), ``name`` its name (``"ACAL_ERR_SINGULAR"``), ``text`` its text
    (``acal_strerror``); ``str()`` is the full message."""

    def __init__(self, message: str, status: Optional[int] = None):
        super().__init__(message)
        self.status = status
        known = status is not None and 0 <= status < len(_STATUSES)
        self.name: Optional[str] = _STATUSES[status][0] if known else None
        self.text: Optional[str] = _STATUSES[status][1] if known else None


class InputError(ActivecalError, ValueError):
    """Bad input: a file (``path:line: reason``, as the tools say it) or an array."""


class CalibrationError(ActivecalError):
    """The calibration failed (the tools' exit status 1)."""


class ActivecalWarning(UserWarning):
    """A warning of the tools' checks (units, dropped points, weak parameters)."""


def _status_in(message: str) -> Optional[int]:
    """The status whose text the message quotes (the longest such text)."""
    best = None
    for k, (_, text) in enumerate(_STATUSES):
        if k and text in message and (best is None or len(text) > len(_STATUSES[best][1])):
            best = k
    return best


def _lines(messages: str) -> Tuple[str, ...]:
    return tuple(line for line in messages.splitlines() if line.strip())


def _warn(messages: str) -> Tuple[str, ...]:
    lines = _lines(messages)
    for line in lines:
        warnings.warn(line, ActivecalWarning, stacklevel=3)
    return lines


# ---- limits ----
@dataclass(frozen=True)
class Limits:
    """The compile-time limits of the library the package carries."""
    max_points: int
    max_stations: int
    max_obs: int
    max_targets: int
    max_start_stations: int
    rotated_start: int
    robot_noise: int
    real: str
    abi: int


def limits() -> Limits:
    """The library's compile-time limits (the host tools' build: ``make``'s HOST_LIMITS)."""
    return Limits(**_core.limits())


_LIMITS = limits()


# ---- array checks, before any C call ----
def _array(x: Any, name: str, shape: Tuple[Optional[int], ...]) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, a.shape)):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
        raise InputError(f"{name}: shape {a.shape}, expected {want}")
    return a


def _finite(a: np.ndarray, name: str) -> None:
    bad = np.argwhere(~np.isfinite(a))
    if len(bad):
        raise InputError(f"{name}[{', '.join(str(int(i)) for i in bad[0])}]: not a finite number")


def _check_rotation(R: np.ndarray, name: str) -> None:
    """The library's rule (acal_problem_add_pose_matrix): orthonormal to 1e-3, determinant +1."""
    off = float(np.max(np.abs(R @ R.T - np.eye(3))))
    if off > 1e-3:
        raise InputError(f"{name}: not a rotation (R R^T differs from I by {off:.3g})", 46)
    if np.linalg.det(R) < 0:
        raise InputError(f"{name}: a reflection (determinant {np.linalg.det(R):.3g}), not a rotation", 46)


def _index_column(col: np.ndarray, name: str, limit: int, what: str) -> None:
    bad = np.flatnonzero((col != np.round(col)) | (col < 0) | (col >= limit))
    if len(bad):
        raise InputError(f"{name}[{bad[0]}]: {what} {col[bad[0]]:g} is not an integer in 0..{limit - 1}")


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


# ---- sessions ----
@dataclass(frozen=True, eq=False)
class Target:
    """A rigid target of known geometry (``target``/``tpoint`` lines): target
    ``id`` named ``name``; point ``points[m]`` at ``xyz[m]`` (mm) in its frame."""
    id: int
    name: str
    points: np.ndarray
    xyz: np.ndarray

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=np.float64).reshape(-1)
        xyz = _array(self.xyz, f"targets[{self.id}].xyz", (len(pts), 3))
        _finite(xyz, f"targets[{self.id}].xyz")
        _index_column(pts, f"targets[{self.id}].points", _LIMITS.max_points, "point")
        object.__setattr__(self, "points", _readonly(pts.astype(np.int64)))
        object.__setattr__(self, "xyz", _readonly(xyz))


@dataclass(frozen=True, eq=False)
class Session:
    """Calibration data (docs/formats.md, "Session file").

    ``poses``: (N, 4, 4) flange poses T_bg (base <- flange, mm) of stations
    0..N-1, a matrix of NaN for a station without a pose; ``obs``: (K, 4)
    rows ``station point u v`` (pixels); ``image_size``: (width, height);
    ``mount``: "eye-in-hand" or "eye-to-hand"; ``targets``: known-geometry
    targets.  The arrays are checked (shape, finite, rotations, indices)
    and then handed to the library, which checks the rest (a pixel outside
    the image, a duplicate observation, a station without a pose)."""
    poses: np.ndarray
    obs: np.ndarray
    image_size: Tuple[int, int]
    mount: str = "eye-in-hand"
    targets: Tuple[Target, ...] = ()
    _problem: Any = field(default=None, init=False, repr=False, compare=False)
    _name: str = field(default="<arrays>", init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._build(None)

    def _build(self, quaternions: Optional[np.ndarray]) -> None:
        T = _array(self.poses, "poses", (None, 4, 4))
        n = len(T)
        if n > _LIMITS.max_stations:
            raise InputError(f"poses: {n} stations, more than the limit {_LIMITS.max_stations}", 3)
        has = np.zeros(n, dtype=np.uint8)
        for j in range(n):
            if np.all(np.isnan(T[j])):
                continue
            _finite(T[j], f"poses[{j}]")
            if np.any(T[j, 3] != (0, 0, 0, 1)):
                raise InputError(f"poses[{j}]: last row {T[j, 3].tolist()}, not [0, 0, 0, 1]")
            if quaternions is None:
                _check_rotation(T[j, :3, :3], f"poses[{j}]")
            has[j] = 1
        obs = _array(self.obs, "obs", (None, 4))
        _finite(obs, "obs")
        _index_column(obs[:, 0], "obs", max(n, 1), "station")
        _index_column(obs[:, 1], "obs", _LIMITS.max_points, "point")
        size = tuple(self.image_size)
        if len(size) != 2 or any(int(v) != v or v <= 0 for v in size):
            raise InputError(f"image_size: {self.image_size!r}, expected (width, height) in pixels > 0", 11)
        if self.mount not in _MOUNTS:
            raise InputError(f"mount: {self.mount!r}, expected one of {', '.join(_MOUNTS)}")
        targets = tuple(self.targets)
        for t in targets:
            if not isinstance(t, Target):
                raise InputError(f"targets: {t!r} is not a Target")
        tp = np.concatenate([np.column_stack([np.full(len(t.points), t.id), t.points, t.xyz]) for t in targets]) \
            if targets else np.zeros((0, 5))
        R = np.ascontiguousarray(np.nan_to_num(T[:, :3, :3]))
        t = np.ascontiguousarray(np.nan_to_num(T[:, :3, 3]))
        q = b"" if quaternions is None else np.ascontiguousarray(quaternions, dtype=np.float64).tobytes()
        cap, err = _core.build_problem(int(size[0]), int(size[1]), self.mount, n, has.tobytes(), R.tobytes(), t.tobytes(), q,
                                       np.ascontiguousarray(obs).tobytes(), [(t.id, t.name) for t in targets],
                                       np.ascontiguousarray(tp, dtype=np.float64).tobytes())
        if cap is None:
            status, what, row = err
            where = what if row < 0 else f"{what}[{row}]"
            raise InputError(f"{where}: {_STATUSES[status][1]}", status)
        object.__setattr__(self, "poses", _readonly(T))
        object.__setattr__(self, "obs", _readonly(obs))
        object.__setattr__(self, "image_size", (int(size[0]), int(size[1])))
        object.__setattr__(self, "targets", targets)
        object.__setattr__(self, "_problem", cap)

    @classmethod
    def from_quaternions(cls, t: Any, q: Any, obs: Any, image_size: Tuple[int, int], mount: str = "eye-in-hand",
                         targets: Sequence[Target] = ()) -> "Session":
        """A session from positions ``t`` (N, 3) mm and unit quaternions ``q``
        (N, 4), ``w x y z`` (a session file's ``pose`` lines); a row of NaN
        for a station without a pose."""
        t = _array(t, "t", (None, 3))
        q = _array(q, "q", (len(t), 4))
        T = np.full((len(t), 4, 4), np.nan)
        for j in range(len(t)):
            if np.all(np.isnan(q[j])) and np.all(np.isnan(t[j])):
                continue
            _finite(t[j], f"t[{j}]")
            _finite(q[j], f"q[{j}]")
            norm = float(np.linalg.norm(q[j]))
            if abs(norm - 1) > 1e-3:  # the library's rule (ACAL_ERR_QUATERNION)
                raise InputError(f"q[{j}]: norm {norm:.6g}: {_STATUSES[7][1]}", 7)
            w, x, y, z = q[j] / norm
            T[j, :3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
            T[j, :3, 3] = t[j]
            T[j, 3] = (0, 0, 0, 1)
        s = cls.__new__(cls)
        for name, value in (("poses", T), ("obs", obs), ("image_size", image_size), ("mount", mount),
                            ("targets", tuple(targets)), ("_name", "<arrays>")):
            object.__setattr__(s, name, value)
        s._build(np.nan_to_num(q))
        return s

    @classmethod
    def read(cls, path: PathLike) -> "Session":
        """Read a session file with the tools' reader: ``InputError`` with
        ``path:line: reason`` on bad input; the units check's warning as an
        ``ActivecalWarning``."""
        cap, messages = _core.read_session(os.fspath(path))
        if cap is None:
            raise InputError(messages.strip(), _status_in(messages))
        _warn(messages)
        return cls._from_problem(cap, os.fspath(path))

    @classmethod
    def _from_problem(cls, cap: Any, name: str) -> "Session":
        info = _core.problem_info(cap)
        s = cls.__new__(cls)
        poses = np.frombuffer(info["poses"]).reshape(-1, 4, 4)
        obs = np.frombuffer(info["obs"]).reshape(-1, 4)
        tp = np.frombuffer(info["tpoints"]).reshape(-1, 5)
        targets = tuple(Target(k, nm, tp[tp[:, 0] == k, 1], tp[tp[:, 0] == k, 2:]) for k, nm in info["targets"])
        for key, value in (("poses", _readonly(poses)), ("obs", _readonly(obs)), ("image_size", (info["width"], info["height"])),
                           ("mount", info["mount"]), ("targets", targets), ("_problem", cap), ("_name", name)):
            object.__setattr__(s, key, value)
        return s

    def write(self, path: PathLike, comment: Optional[str] = None) -> None:
        """Write the session file as the tools do (acal-sim's writer: poses to
        9 significant digits and quaternions to 12 decimals, pixels to 6)."""
        _core.write_session(self._problem, os.fspath(path), comment)

    @property
    def num_stations(self) -> int:
        return len(self.poses)

    @property
    def has_pose(self) -> np.ndarray:
        return ~np.isnan(self.poses[:, 0, 0])

    @property
    def num_points(self) -> int:
        return int(self.obs[:, 1].max()) + 1 if len(self.obs) else 0


# ---- robot pose files ----
@dataclass(frozen=True, eq=False)
class Poses:
    """Robot poses read from a vendor's file (``acal-poses``): T_bg in mm as
    ``matrices`` (N, 4, 4), ``positions`` (N, 3) and ``quaternions`` (N, 4,
    w x y z, w >= 0); the file's ``lines``; ic-yaml: the ``images``."""
    matrices: np.ndarray
    positions: np.ndarray
    quaternions: np.ndarray
    lines: Tuple[int, ...]
    images: Tuple[Optional[str], ...]
    warnings: Tuple[str, ...] = ()


_POSE_FORMATS = ("matrix", "xyz-qwxyz", "xyz-qxyzw", "ur", "kuka", "abb", "fanuc", "ic-yaml")


def read_poses(path: PathLike, format: str = "matrix", units: Optional[str] = None) -> Poses:
    """Read a robot pose file as ``acal-poses --pose-format FORMAT --units
    UNITS`` does (docs/formats.md, "Robot pose files").  ``units`` ("m" or
    "mm") has no default: the files do not say."""
    if format not in _POSE_FORMATS:
        raise InputError(f"format expects {', '.join(_POSE_FORMATS)}, not {format!r}")
    if units not in ("m", "mm"):
        raise InputError(f"units expects 'm' or 'mm', not {units!r}: the pose file does not say which")
    out = _core.read_poses(os.fspath(path), format, units)
    if out[0] is None:
        raise InputError(out[1].strip(), _status_in(out[1]))
    R, t, q, lines, images, messages = out
    R = np.frombuffer(R).reshape(-1, 3, 3)
    T = np.zeros((len(R), 4, 4))
    T[:, :3, :3] = R
    T[:, :3, 3] = np.frombuffer(t).reshape(-1, 3)
    T[:, 3, 3] = 1
    return Poses(_readonly(T), _readonly(T[:, :3, 3]), _readonly(np.frombuffer(q).reshape(-1, 4)), tuple(lines),
                 tuple(images), _warn(messages))


# ---- results ----
@dataclass(frozen=True)
class Camera:
    """Intrinsics (px) and lens coefficients: the paper's lens (k1 px^-2, p1
    p2 px^-1) or OpenCV's (k1 k2 p1 p2 k3, dimensionless)."""
    u0: float
    v0: float
    fx: float
    fy: float
    k1: float
    p1: float
    p2: float
    k2: float
    k3: float
    lens: str = "paper"
    residual: str = "image"

    @property
    def K(self) -> np.ndarray:
        """The 3x3 camera matrix."""
        return np.array([[self.fx, 0, self.u0], [0, self.fy, self.v0], [0, 0, 1.0]])


@dataclass(frozen=True)
class ModelTest:
    model: str
    sum_of_squares: float
    F: float
    F_crit: float


@dataclass(frozen=True)
class Identification:
    """The model identification (``model="auto"``): the test (F, or a Wald
    test with the station-clustered or robot-noise sigmas), its statistics
    and the model chosen."""
    test: str
    alpha: float
    dof: int
    chosen: str
    F1: float
    F2: float
    F1_crit: float
    F2_crit: float
    models: Tuple[ModelTest, ...]

    @property
    def sum_of_squares(self) -> Dict[str, float]:
        return {m.model: m.sum_of_squares for m in self.models}


@dataclass(frozen=True)
class Summary:
    """The fit's figures (acal_summary)."""
    iterations: int
    stop: str
    rms_px: float
    rms_px_2d: float
    sigma0_px: float
    condition: float
    equations: Optional[int] = None
    unknowns: Optional[int] = None
    translations: Optional[int] = None
    compounds: Optional[int] = None
    rejected: Optional[int] = None
    reference_station: Optional[int] = None
    start: Optional[str] = None
    initial_cost: Optional[float] = None
    final_cost: Optional[float] = None
    robot_sigma_px: float = 0.0
    robot_sigma_mm: float = 0.0
    robot_sigma_deg: float = 0.0
    #: wall time of the library's acal_identify() / acal_calibrate() call (calibrate() only)
    seconds: Optional[float] = None


@dataclass(frozen=True)
class WeakParameter:
    """A weakly determined global (the JSON's "warnings"): the motion to add."""
    parameter: str
    sigma_effect_px: float
    inflation: float
    add: str
    noise_limited: bool = False


@dataclass(frozen=True, eq=False)
class TargetPose:
    """A target's estimated pose in the frame it is fixed in: X = scale R x + t."""
    id: int
    name: str
    frame: str
    R: np.ndarray
    t: np.ndarray
    scale: float
    scale_estimated: bool
    sigma_t: Optional[np.ndarray] = None
    sigma_rotation_deg: Optional[np.ndarray] = None


@dataclass(frozen=True, eq=False)
class Sigmas:
    """Standard deviations: the camera's by name (px, px^-2, ...), the
    hand-eye's roll-pitch-yaw (deg) and translation (mm), the points' in
    <c0> and in the frame they are fixed in (with the hand-eye's share)."""
    camera: Dict[str, float]
    rpy_deg: np.ndarray
    t: np.ndarray
    points_c0: np.ndarray
    points: Optional[np.ndarray]


_STARTS = {"auto": 0, "closed-form": 1, "rotated": 2, "target": 4}
_START_NAMES = {0: "none", 1: "closed-form", 2: "rotated", 3: "guess", 4: "target"}
_SIGMAS = {"auto": -1, "gauss-markov": 0, "station": 1, "station-clustered": 1, "robot": 2, "robot-noise": 2}
_LOSSES = {"none": 0, "huber": 1, "cauchy": 2}
_RESIDUALS = {"image": 0, "compensated": 1}
_CAMERA_KEYS = ("u0", "v0", "fx", "fy", "k1", "p1", "p2", "k2", "k3")


@dataclass(frozen=True, eq=False)
class Result:
    """A calibration: from ``calibrate()`` (full precision, the covariances)
    or ``read_result()`` (a result JSON: its printed precision; no
    ``covariance``, ``point_covariance`` or ``residuals``).

    ``R``, ``t`` (mm): the hand-eye transform X_g = R X_c + t (eye-in-hand) or
    camera -> base X_b = R X_c + t (eye-to-hand); ``T`` the same as 4x4.
    ``points``: in the frame they are fixed in (base, or the flange for
    eye-to-hand), ``points_c0`` in the camera frame of station 0; NaN for a
    point the calibration dropped (``min_views``)."""
    model: str
    mount: str
    camera: Camera
    R: np.ndarray
    t: np.ndarray
    rpy_deg: np.ndarray
    points: Optional[np.ndarray]
    points_c0: np.ndarray
    sigma: Optional[Sigmas]
    transform_covariance: Optional[np.ndarray]
    summary: Optional[Summary]
    identification: Optional[Identification]
    weak: Tuple[WeakParameter, ...]
    rejected: np.ndarray
    targets: Tuple[TargetPose, ...]
    image_size: Optional[Tuple[int, int]]
    stations: Optional[int]
    observations: Optional[int]
    warnings: Tuple[str, ...] = ()
    #: (15, 15) covariance of the globals, PARAM_NAMES order (calibrate() only)
    covariance: Optional[np.ndarray] = None
    #: (P, 3, 3) covariance of each point in <c0> (calibrate() only)
    point_covariance: Optional[np.ndarray] = None
    #: (K, 4) the observations the fit used (station, point, u, v) and (K, 2)
    #: their residuals, projected - measured, px (calibrate() only)
    residual_obs: Optional[np.ndarray] = None
    residuals: Optional[np.ndarray] = None
    _json: str = field(default="", repr=False)

    @property
    def T(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = self.R
        T[:3, 3] = self.t
        return T

    @property
    def hand_eye(self) -> Optional[np.ndarray]:
        """T_gc (camera -> flange), 4x4, mm; None for eye-to-hand."""
        return self.T if self.mount == "eye-in-hand" else None

    @property
    def camera_base(self) -> Optional[np.ndarray]:
        """Camera -> base, 4x4, mm; None for eye-in-hand."""
        return self.T if self.mount == "eye-to-hand" else None

    def to_json(self) -> str:
        """The result JSON (docs/formats.md), as ``acal-calibrate -o`` writes it."""
        return self._json

    def write(self, path: PathLike) -> None:
        with open(path, "w") as f:
            f.write(self._json)


def _nan(x: Any) -> float:
    return float("nan") if x is None else float(x)


def _points(rows: Any) -> np.ndarray:
    return np.array([[np.nan] * 3 if p is None else p for p in rows], dtype=np.float64).reshape(-1, 3)


def _from_json(text: str) -> Result:
    """A Result from a result JSON's text (checked by the tools' reader first)."""
    d = json.loads(text)
    cam = d["camera"]
    lens = cam.get("lens", {})
    values = {k: float(lens.get(k, cam.get(k, 0.0))) for k in _CAMERA_KEYS}
    camera = Camera(**values, lens=lens.get("model", "paper") if lens else "paper", residual=d.get("residual", "image"))
    mount = d.get("mount", "eye-in-hand")
    he = d["camera_base" if mount == "eye-to-hand" else "hand_eye"]
    to_hand = mount == "eye-to-hand"
    points_c0 = _points(d["points_camera" if to_hand and "points_camera" in d else "points"])
    user_key = "points" if to_hand else "points_base"
    points = _points(d[user_key]) if user_key in d and (not to_hand or "points_camera" in d) else None
    sigma = None
    if "sigma" in d:
        sg = d["sigma"]
        scam = {k: float(v) for k, v in sg.items() if k in _CAMERA_KEYS}
        scam.update({k: float(v) for k, v in sg.get("lens", {}).items() if k in _CAMERA_KEYS})
        sigma = Sigmas(scam, np.array(sg["rpy_deg"], dtype=float), np.array(sg["t"], dtype=float),
                       _points(sg["points_camera" if to_hand and "points_camera" in sg else "points"]),
                       _points(sg[user_key]) if user_key in sg and (not to_hand or "points_camera" in sg) else None)
    ident = None
    if "identification" in d:
        i = d["identification"]
        if "models" in i:
            models = tuple(ModelTest(m["model"], float(m["sum_of_squares"]), _nan(m.get("F")), _nan(m.get("F_crit")))
                           for m in i["models"])
        else:
            models = tuple(ModelTest(m, float(v), float("nan"), float("nan")) for m, v in i["sum_of_squares"].items())
        ident = Identification(i["test"], float(i["alpha"]), int(i["dof"]), i["chosen"], _nan(i.get("F1")), _nan(i.get("F2")),
                               _nan(i.get("F1_crit")), _nan(i.get("F2_crit")), models)
    summary = None
    if "iterations" in d:
        rn = d.get("robot_noise", {})
        summary = Summary(int(d["iterations"]), d["stop"], _nan(d["rms_px"]), _nan(d["rms_px_2d"]), _nan(d["sigma0_px"]),
                          _nan(d["condition"]), robot_sigma_px=float(rn.get("sigma_px", 0)),
                          robot_sigma_mm=float(rn.get("sigma_t_mm", 0)), robot_sigma_deg=float(rn.get("sigma_r_deg", 0)))
    weak = tuple(WeakParameter(w["parameter"], _nan(w["sigma_effect_px"]), _nan(w["inflation"]), w["add"],
                               bool(w.get("noise_limited", False))) for w in d.get("warnings", []))
    targets = tuple(TargetPose(t["id"], t["name"], t["frame"], np.array(t["R"], dtype=float), np.array(t["t"], dtype=float),
                               _nan(t["scale"]), bool(t["scale_estimated"]),
                               np.array(t["sigma"]["t"], dtype=float) if "sigma" in t else None,
                               np.array(t["sigma"]["rotation_deg"], dtype=float) if "sigma" in t else None)
                    for t in d.get("targets", []))
    tc = d.get("transform_covariance")
    return Result(
        model=d["model"], mount=mount, camera=camera, R=np.array(he["R"], dtype=float), t=np.array(he["t"], dtype=float),
        rpy_deg=np.array(he["rpy_deg"], dtype=float), points=points, points_c0=points_c0, sigma=sigma,
        transform_covariance=None if tc is None else np.array([[_nan(v) for v in row] for row in tc]),
        summary=summary, identification=ident, weak=weak,
        rejected=np.array(d.get("rejected", []), dtype=np.int64).reshape(-1, 2), targets=targets,
        image_size=tuple(d["image"]) if "image" in d else None, stations=d.get("stations"),
        observations=d.get("observations"), _json=text)


def read_result(path: PathLike) -> Result:
    """Read a result JSON the tools wrote, checked by their strict reader
    (``InputError`` with ``path:line: key: reason``)."""
    ok, messages = _core.check_result(os.fspath(path))
    if not ok:
        raise InputError(messages.strip(), _status_in(messages))
    with open(path) as f:
        return _from_json(f.read())


def _choice(value: str, table: Dict[str, int], name: str) -> int:
    if value not in table:
        raise InputError(f"{name} expects {', '.join(table)}, not {value!r}")
    return table[value]


def _model(model: str, lens: str) -> Tuple[bool, int]:
    """(identify, acal_model) of the arguments, as acal-calibrate --model --lens."""
    lens_no, m = _core.model_parse("none", lens)
    if lens_no < 0:
        raise InputError(f"lens expects paper or opencv, not {lens!r}")
    if model == "auto":
        return True, _core.lens_full_model(lens_no)
    _, m = _core.model_parse(model, lens)
    if m >= 0:
        return False, m
    for other in ("paper", "opencv"):
        if other != lens and _core.model_parse(model, other)[1] >= 0:
            raise InputError(f"model {model!r} needs lens={other!r}")
    raise InputError(f"model expects auto, {', '.join(_core.model_names(lens_no))} or full, not {model!r}")


_DEFAULTS = _core.default_options()


def calibrate(session: Session, model: str = "auto", lens: str = "paper", sigma: str = "auto", loss: str = "none",
              *, alpha: float = 0.01, reject_outliers: bool = False, w_critical: Optional[float] = None,
              loss_width: Optional[float] = None, min_views: int = 2, max_sigma0: float = 5.0,
              max_iterations: Optional[int] = None, translation_deg: Optional[float] = None, start: str = "auto",
              focal: Optional[float] = None, residual: str = "image", target_scale: str = "fixed",
              decoupled: bool = False, max_condition: Optional[float] = None, start_only: bool = False) -> Result:
    """Calibrate as ``acal-calibrate`` does (its options by the same names:
    ``model`` auto | none | radial | full | ... with ``lens`` paper | opencv;
    ``sigma`` auto (the tool's default: clustered by station from 3
    stations, the model by the F-test) | gauss-markov | station | robot;
    ``loss`` none | huber |
    cauchy; ...), without its per-station pose tests.  ``model="auto"``
    identifies the distortion model (``acal_identify``), else
    ``acal_calibrate``.  Raises ``CalibrationError`` where the tool exits 1
    (its reasons in the message), ``InputError`` for bad arguments; the
    tool's warnings become ``ActivecalWarning``s and ``Result.warnings``."""
    if not isinstance(session, Session):
        raise InputError(f"session: {type(session).__name__}, not a Session")
    identify, m = _model(model, lens)
    if not 0 < alpha < 1:
        raise InputError(f"alpha must be in (0, 1), not {alpha!r}")
    if not 1 <= min_views <= _LIMITS.max_stations:
        raise InputError(f"min_views must be in 1..{_LIMITS.max_stations}, not {min_views!r}")
    if focal is not None and not focal > 0:
        raise InputError(f"focal must be > 0 px, not {focal!r}")
    if max_iterations is not None and not 0 <= max_iterations <= 100000:
        raise InputError(f"max_iterations must be in 0..100000, not {max_iterations!r}")
    opts = (m, _choice(loss, _LOSSES, "loss"), float(_DEFAULTS["loss_width"] if loss_width is None else loss_width),
            int(reject_outliers), float(_DEFAULTS["w_critical"] if w_critical is None else w_critical),
            _choice(sigma, _SIGMAS, "sigma"), int(_DEFAULTS["max_iterations"] if max_iterations is None else max_iterations),
            float(_DEFAULTS["translation_max_deg"] if translation_deg is None else translation_deg),
            _choice(start, _STARTS, "start"), float(focal or 0.0), _choice(residual, _RESIDUALS, "residual"),
            _choice(target_scale, {"fixed": 0, "free": 1}, "target_scale"), int(decoupled),
            float(_DEFAULTS["max_condition"] if max_condition is None else max_condition), int(start_only))
    d = _core.calibrate(session._problem, session._name, int(identify), float(alpha), float(max_sigma0), int(min_views), opts)
    if d["status"]:
        status = d["status"] if d["status"] > 0 else None
        raise CalibrationError(d["messages"].strip(), status)
    lines = _warn(d["messages"])
    r = _from_json(d["json"])
    n = len(r.points_c0)
    nm = dataclasses.replace  # the JSON's printed values replaced by the library's doubles
    cam = np.frombuffer(d["camera"])
    camera = nm(r.camera, **{k: float(cam[i]) for i, k in enumerate(_CAMERA_KEYS)})
    sc = np.frombuffer(d["sigma_camera"])
    res = np.frombuffer(d["residuals"]).reshape(-1, 6)
    s = d["summary"]
    summary = Summary(s["iterations"], s["stop"], s["rms_px"], s["rms_px_2d"], s["sigma0_px"], s["condition"], s["equations"],
                      s["unknowns"], s["translations"], s["compounds"], s["rejected"], s["reference_station"],
                      _START_NAMES.get(s["start_used"], str(s["start_used"])), s["initial_cost"], s["final_cost"],
                      s["robot_sigma_px"], s["robot_sigma_mm"], s["robot_sigma_deg"], d["seconds"])
    sigma_obj = None
    if d["has_covariance"] and r.sigma is not None:
        sigma_obj = Sigmas({k: float(sc[_CAMERA_KEYS.index(k)]) for k in r.sigma.camera},
                           _readonly((np.frombuffer(d["sigma_rpy"]) * (180 / np.pi))), _readonly(np.frombuffer(d["sigma_t"])),
                           _readonly(np.frombuffer(d["sigma_X"]).reshape(n, 3)),
                           None if r.sigma.points is None else
                           _readonly(np.sqrt(np.maximum(np.diagonal(np.frombuffer(d["cov_points"]).reshape(n, 3, 3), 0, 1, 2), 0))))
    ident = r.identification
    if d["identification"] is not None:
        i = d["identification"]
        models = tuple(ModelTest(x["model"], x["sum_of_squares"], x["F"], x["F_crit"]) for x in i["models"])
        ident = Identification(i["test"], i["alpha"], i["dof"], i["chosen"], i["F1"], i["F2"], i["F1_crit"], i["F2_crit"], models)
    cov = np.frombuffer(d["cov_global"]).reshape(len(PARAM_NAMES), len(PARAM_NAMES))
    tp = [PARAM_NAMES.index(x) for x in ("t_x", "t_y", "t_z", "rot_x", "rot_y", "rot_z")] if "t_x" in PARAM_NAMES else None
    return nm(r, camera=camera, R=_readonly(np.frombuffer(d["R"]).reshape(3, 3)), t=_readonly(np.frombuffer(d["t"])),
              rpy_deg=_readonly((np.frombuffer(d["rpy"]) * (180 / np.pi))),
              points=_readonly(np.frombuffer(d["points"]).reshape(n, 3)),
              points_c0=_readonly(np.frombuffer(d["X"]).reshape(n, 3)), sigma=sigma_obj, summary=summary,
              identification=ident, warnings=lines,
              covariance=_readonly(cov) if d["has_covariance"] else None,
              transform_covariance=_readonly(cov[np.ix_(tp, tp)]) if d["has_covariance"] and tp else r.transform_covariance,
              point_covariance=_readonly(np.frombuffer(d["cov_X"]).reshape(n, 3, 3)) if d["has_covariance"] else None,
              residual_obs=_readonly(res[:, :4]), residuals=_readonly(res[:, 4:]))
