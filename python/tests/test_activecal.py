# SPDX-License-Identifier: Apache-2.0
"""The package against the tools: the same numbers, files and errors."""
import json
import math
import os
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

import activecal as ac
from conftest import ROOT

SETS = ["rwhe-kuka1", "ic-10x10", "ic-charuco"]


def cli_json(tool, session, tmp_path, *args):
    out = tmp_path / "cli.json"
    p = subprocess.run([tool("acal-calibrate"), session, "-o", str(out), *args], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return out.read_text()


def without_station_tests(text):
    """The CLI's JSON less what calibrate() does not compute (its station tests)."""
    return re.sub(r',\n  "station_tests": \[.*?\n  \],\n  "rejected_stations": \[[^]]*\]', "", text, flags=re.S)


def printed(x, ref, fmt):
    """x printed as the tools print ref (the JSON's format) gives ref: they agree to the JSON's precision."""
    x, ref = np.asarray(x, dtype=float).ravel(), np.asarray(ref, dtype=float).ravel()
    assert x.shape == ref.shape
    for a, b in zip(x, ref):
        if math.isnan(b):
            assert math.isnan(a)
        else:
            assert float(fmt % a) == b or abs(a - b) <= 1e-12 * abs(b), (a, b, fmt)


@pytest.mark.parametrize("name", SETS)
def test_same_as_cli(name, tool, data, tmp_path):
    session = data(name, "session.acal")
    cli = cli_json(tool, session, tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ac.ActivecalWarning)
        r = ac.calibrate(ac.Session.read(session))
    # the same writer on the same result: byte for byte
    assert r.to_json() == without_station_tests(cli)
    d = json.loads(cli)
    c = r.camera
    for k, v in d["camera"].items():
        if k != "lens":
            printed(getattr(c, k), v, "%.10g")
    he = d["hand_eye" if r.mount == "eye-in-hand" else "camera_base"]
    printed(r.R, he["R"], "%.10g")
    printed(r.t, he["t"], "%.10g")
    printed(r.rpy_deg, he["rpy_deg"], "%.10g")
    c0, user = ("points_camera", "points") if r.mount == "eye-to-hand" else ("points", "points_base")
    printed(r.points_c0, [p or [math.nan] * 3 for p in d[c0]], "%.6f")
    printed(r.points, [p or [math.nan] * 3 for p in d[user]], "%.6f")
    for k, v in d["sigma"].items():
        if k in r.sigma.camera:
            printed(r.sigma.camera[k], v, "%.10g")
    printed(r.sigma.rpy_deg, d["sigma"]["rpy_deg"], "%.10g")
    printed(r.sigma.t, d["sigma"]["t"], "%.10g")
    printed(r.sigma.points_c0, [p or [math.nan] * 3 for p in d["sigma"][c0]], "%.6g")
    if user in d["sigma"]:
        printed(r.sigma.points, d["sigma"][user], "%.6g")
    printed(r.transform_covariance, d["transform_covariance"], "%.10g")
    printed(r.summary.sigma0_px, d["sigma0_px"], "%.10g")
    assert r.model == d["model"] and r.identification.chosen == d["identification"]["chosen"]
    assert r.summary.iterations == d["iterations"]


def test_limits():
    lim = ac.limits()
    assert (lim.max_points, lim.max_stations, lim.real) == (1024, 256, "double")
    assert lim.max_obs == 1024 * 256


def test_options_as_cli(tool, data, tmp_path):
    """Options pass as the tool's: a fixed OpenCV model, robot-noise sigmas, Huber's loss."""
    session = data("ic-charuco", "session.acal")
    cli = cli_json(tool, session, tmp_path, "--lens", "opencv", "--model", "k1k2", "--robot-sigma", "--loss", "huber")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ac.ActivecalWarning)
        r = ac.calibrate(ac.Session.read(session), model="k1k2", lens="opencv", sigma="robot", loss="huber")
    assert r.to_json() == without_station_tests(cli)
    assert r.identification is None and r.summary.robot_sigma_px > 0 and r.camera.lens == "opencv"


def test_residuals(data):
    r = ac.calibrate(ac.Session.read(data("rwhe-kuka1", "session.acal")))
    assert r.residuals.shape == (r.summary.equations // 2, 2)
    rms = math.sqrt(np.mean(r.residuals ** 2))
    assert abs(rms - r.summary.rms_px) < 1e-9 * r.summary.rms_px
    assert r.covariance.shape == (15, 15) and np.allclose(r.covariance, r.covariance.T)
    assert np.allclose(np.sqrt(np.diagonal(r.point_covariance, 0, 1, 2)), r.sigma.points_c0)


def test_session_round_trip(data, tmp_path):
    s = ac.Session.read(data("rwhe-kuka1", "session.acal"))
    assert s.poses.shape == (30, 4, 4) and s.obs.shape[1] == 4 and s.image_size == (1928, 1208)
    a, b = tmp_path / "a.acal", tmp_path / "b.acal"
    s.write(a)
    s2 = ac.Session.read(a)
    s2.write(b)
    assert a.read_text() == b.read_text()
    # the writer's precision: positions to 9 digits, quaternions to 12 decimals, pixels to 6
    assert np.allclose(s2.poses[:, :3, 3], s.poses[:, :3, 3], rtol=1e-8, atol=0)
    assert np.allclose(s2.poses[:, :3, :3], s.poses[:, :3, :3], rtol=0, atol=1e-11)
    assert np.allclose(s2.obs, s.obs, rtol=0, atol=5e-7)
    # from arrays: the same calibration (the poses' matrices, not the file's quaternions: rounding apart)
    s3 = ac.Session(s.poses, s.obs, s.image_size, s.mount)
    r, r3 = ac.calibrate(s), ac.calibrate(s3)
    assert np.allclose(r3.t, r.t, rtol=1e-9) and np.allclose(r3.camera.K, r.camera.K, rtol=1e-9)
    q = np.array([[1, 0, 0, 0]] * 2, dtype=float)
    s4 = ac.Session.from_quaternions([[0, 0, 500], [10, 0, 500]], q, [[0, 0, 320.5, 240.25], [1, 0, 310.1, 240.3]], (640, 480))
    s4.write(a)
    assert "pose 1 10 0 500 1.000000000000 0.000000000000" in a.read_text()


def test_session_targets(data, tmp_path):
    s = ac.Session.read(data("ic-charuco", "session.acal"))
    a = tmp_path / "a.acal"
    s.write(a)
    s2 = ac.Session.read(a)
    assert len(s2.targets) == len(s.targets)
    for t, t2 in zip(s.targets, s2.targets):
        assert t.name == t2.name and np.array_equal(t.points, t2.points) and np.allclose(t.xyz, t2.xyz)


def test_result_round_trip(data, tmp_path):
    r = ac.calibrate(ac.Session.read(data("rwhe-kuka1", "session.acal")))
    p = tmp_path / "r.json"
    r.write(p)
    r2 = ac.read_result(p)
    assert r2.to_json() == r.to_json()
    printed(r.camera.K, r2.camera.K, "%.10g")
    printed(r.R, r2.R, "%.10g")
    printed(r.points, r2.points, "%.6f")
    assert r2.identification.chosen == r.identification.chosen and r2.summary.iterations == r.summary.iterations
    assert r2.covariance is None and r2.residuals is None


# ---- every error path ----
def bad_session(tmp_path, text):
    p = tmp_path / "bad.acal"
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize("text, line, status", [
    ("acal-session 2\n", 1, "ACAL_ERR_HEADER"),
    ("acal-session 1\nimage 640 480\npose 0 1 2\n", 3, "ACAL_ERR_SYNTAX"),
    ("acal-session 1\nimage 640 480\npose 0 0 0 0 2 0 0 0\n", 3, "ACAL_ERR_QUATERNION"),
    ("acal-session 1\nimage 640 480\npose 0 0 0 0 1 0 0 0\nobs 0 0 900 10\n", 4, "ACAL_ERR_OBS_OUTSIDE"),
    ("acal-session 1\nimage 640 480\nfoo 1\n", 3, "ACAL_ERR_UNKNOWN_LINE"),
])
def test_session_file_errors(tmp_path, tool, text, line, status):
    path = bad_session(tmp_path, text)
    with pytest.raises(ac.InputError) as e:
        ac.Session.read(path)
    assert str(e.value).startswith(f"{path}:{line}: ") and e.value.name == status
    p = subprocess.run([tool("acal-calibrate"), path], capture_output=True, text=True)
    assert p.returncode == 2 and str(e.value) in p.stderr  # the tool's words


def test_session_missing_file(tmp_path):
    with pytest.raises(ac.InputError, match="No such file"):
        ac.Session.read(tmp_path / "none.acal")


EYE = np.eye(4)
OBS = [[0, 0, 320, 240]]


@pytest.mark.parametrize("kwargs, match, status", [
    (dict(poses=np.eye(3)[None]), r"poses: shape \(1, 3, 3\), expected \(N, 4, 4\)", None),
    (dict(obs=[[0, 0, 320]]), r"obs: shape \(1, 3\)", None),
    (dict(obs=[[0, 0, np.nan, 240]]), r"obs\[0, 2\]: not a finite number", None),
    (dict(poses=[np.diag([1, 1, 2, 1])]), r"poses\[0\]: not a rotation", "ACAL_ERR_ROTATION_MATRIX"),
    (dict(poses=[np.diag([1, 1, -1, 1])]), r"poses\[0\]: a reflection", "ACAL_ERR_ROTATION_MATRIX"),
    (dict(poses=[EYE + np.r_[np.zeros((3, 4)), [[0, 0, 1, 0]]]]), r"poses\[0\]: last row", None),
    (dict(obs=[[1, 0, 320, 240]]), r"obs\[0\]: station 1 is not an integer in 0\.\.0", None),
    (dict(obs=[[0, 0.5, 320, 240]]), r"obs\[0\]: point 0.5", None),
    (dict(obs=[[0, 0, 900, 240]]), r"obs\[0\]: observation outside the image", "ACAL_ERR_OBS_OUTSIDE"),
    (dict(obs=[[0, 0, 320, 240], [0, 0, 321, 240]]), r"obs\[1\]: duplicate", "ACAL_ERR_DUPLICATE"),
    (dict(poses=[EYE, np.full((4, 4), np.nan)], obs=[[1, 0, 320, 240]]), r"session: a station with observations", "ACAL_ERR_NO_POSE"),
    (dict(image_size=(640, 0)), r"image_size", "ACAL_ERR_NO_IMAGE"),
    (dict(mount="eye-on-hand"), r"mount: 'eye-on-hand'", None),
])
def test_session_array_errors(kwargs, match, status):
    args = dict(poses=[EYE], obs=OBS, image_size=(640, 480))
    args.update(kwargs)
    with pytest.raises(ac.InputError, match=match) as e:
        ac.Session(**args)
    assert e.value.name == status
    assert isinstance(e.value, ValueError)


def test_quaternion_errors():
    with pytest.raises(ac.InputError, match=r"q\[0\]: norm 2") as e:
        ac.Session.from_quaternions([[0, 0, 0]], [[2, 0, 0, 0]], OBS, (640, 480))
    assert e.value.name == "ACAL_ERR_QUATERNION"
    with pytest.raises(ac.InputError, match=r"q: shape"):
        ac.Session.from_quaternions([[0, 0, 0]], [[1, 0, 0]], OBS, (640, 480))


@pytest.mark.parametrize("kwargs, match", [
    (dict(model="cubic"), "model expects auto, none, radial, radial\\+tangential or full, not 'cubic'"),
    (dict(model="k1"), "model 'k1' needs lens='opencv'"),
    (dict(lens="fisheye"), "lens expects paper or opencv"),
    (dict(sigma="bootstrap"), "sigma expects auto, gauss-markov, station"),
    (dict(loss="l1"), "loss expects none, huber, cauchy"),
    (dict(alpha=1.5), r"alpha must be in \(0, 1\)"),
    (dict(min_views=0), "min_views must be in"),
    (dict(start="magic"), "start expects auto"),
    (dict(focal=-1), "focal must be > 0"),
])
def test_calibrate_argument_errors(data, kwargs, match):
    s = ac.Session.read(data("rwhe-kuka1", "session.acal"))
    with pytest.raises(ac.InputError, match=match):
        ac.calibrate(s, **kwargs)


def test_calibration_fails(tmp_path, tool):
    path = bad_session(tmp_path, "acal-session 1\nimage 640 480\npose 0 0 0 500 1 0 0 0\npose 1 10 0 500 1 0 0 0\n"
                                 "obs 0 0 320.5 240.25\nobs 1 0 310.1 240.3\nobs 0 1 300.5 240.25\nobs 1 1 290.1 240.3\n")
    with pytest.raises(ac.CalibrationError) as e:
        ac.calibrate(ac.Session.read(path))
    assert e.value.name == "ACAL_ERR_FEW_TRANSLATIONS" and e.value.text in str(e.value)
    assert "add 4 stations" in str(e.value)
    assert subprocess.run([tool("acal-calibrate"), path], capture_output=True).returncode == 1


def test_implausible_fit(data, tool):
    session = data("rwhe-kuka1", "session.acal")
    with pytest.raises(ac.CalibrationError, match="sigma0") as e:
        ac.calibrate(ac.Session.read(session), max_sigma0=0.5)
    assert e.value.status is None
    assert subprocess.run([tool("acal-calibrate"), session, "--max-sigma0", "0.5"], capture_output=True).returncode == 1


def test_read_result_errors(tmp_path, data):
    p = tmp_path / "r.json"
    p.write_text('{\n  "model": "cubic"\n}\n')
    with pytest.raises(ac.InputError, match=f"^{re.escape(str(p))}:2: "):
        ac.read_result(p)
    with pytest.raises(ac.InputError, match="No such file"):
        ac.read_result(tmp_path / "none.json")


def test_read_poses(tmp_path, tool):
    p = tmp_path / "poses.txt"
    c, s = math.cos(0.3), math.sin(0.3)
    p.write_text("".join(f"{c} {-s} 0 {0.1 * j}  {s} {c} 0 0  0 0 1 0.5  0 0 0 1\n" for j in range(3)))
    poses = ac.read_poses(p, format="matrix", units="m")
    assert poses.matrices.shape == (3, 4, 4) and poses.lines == (1, 2, 3)
    out = subprocess.run([tool("acal-poses"), "--pose-format", "matrix", "--units", "m", str(p)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    cli = np.array([[float(v) for v in line.split()[2:]] for line in out.stdout.splitlines() if line.startswith("pose")])
    assert np.allclose(np.c_[poses.positions, poses.quaternions], cli, rtol=1e-8, atol=1e-9)
    assert np.allclose(poses.matrices[1, :3, 3], [100, 0, 500])


def test_read_poses_errors(tmp_path, tool):
    p = tmp_path / "poses.txt"
    p.write_text("1 2 3\n")
    with pytest.raises(ac.InputError, match=f"^{re.escape(str(p))}:1: ") as e:
        ac.read_poses(p, format="matrix", units="mm")
    cli = subprocess.run([tool("acal-poses"), "--pose-format", "matrix", "--units", "mm", str(p)], capture_output=True, text=True)
    assert cli.returncode == 2 and str(e.value) in cli.stderr
    with pytest.raises(ac.InputError, match="units expects"):
        ac.read_poses(p, format="matrix")
    with pytest.raises(ac.InputError, match="format expects"):
        ac.read_poses(p, format="yaml", units="mm")


def test_units_warning(tmp_path):
    p = tmp_path / "poses.txt"
    p.write_text("0 0 0.5 1 0 0 0\n0.001 0 0.5 1 0 0 0\n")
    with pytest.warns(ac.ActivecalWarning, match="metres read as millimetres"):
        poses = ac.read_poses(p, format="xyz-qwxyz", units="mm")
    assert len(poses.warnings) == 1


def test_readme_example(tmp_path):
    """The README's first python block runs as it stands from the project root."""
    text = open(os.path.join(ROOT, "README.md")).read()
    m = re.search(r"^## Python\n.*?^```python\n(.*?)^```$", text, re.S | re.M)
    assert m, "README.md: no python block in a 'Python' section"
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, "-c", m.group(1)], cwd=ROOT, capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    png = re.search(r'savefig\("([^"]+)"', m.group(1)).group(1)
    path = os.path.join(ROOT, png)
    assert os.path.getsize(path) > 1000
    os.remove(path)


def test_wheel_in_fresh_venv(tmp_path):
    """pip wheel ./python, installed into a new virtual environment, imports and calibrates."""
    wheels = tmp_path / "wheels"
    p = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", "-w", str(wheels),
                        os.path.join(ROOT, "python")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    (whl,) = wheels.glob("activecal-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = str(venv / "bin" / "python")
    p = subprocess.run([py, "-m", "pip", "install", "-q", str(whl)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    p = subprocess.run([py, "-c", "import activecal; print(activecal.limits().max_points)"], capture_output=True, text=True,
                       cwd=str(tmp_path))
    assert p.returncode == 0 and p.stdout.strip() == "1024", p.stderr
