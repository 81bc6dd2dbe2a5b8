#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Interoperability: frames written by our encoder (acal-canmsg sample) decode
# to the same values with cantools reading tools/activecal.dbc, and frames
# cantools encodes from the DBC decode with ours.  cantools comes from PyPI
# into build/venv (made on first use).
bin=${1:-build/bin}
venv=${ACAL_VENV:-build/venv}
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import cantools' 2>/dev/null; then
  python3 -m venv "$venv" >/dev/null 2>&1 || /usr/bin/python3 -m venv "$venv" >/dev/null 2>&1 ||
    { echo "FAIL can-dbc/venv: python3 -m venv failed (Debian: python3-venv; make deps)"; exit 1; }
  "$venv/bin/pip" install -q cantools >/dev/null 2>&1 || { echo "FAIL can-dbc/cantools: pip install cantools failed (PyPI reachable?)"; exit 1; }
fi
# the daemons' command lines (the bus itself is tested in make vmtest)
t() { name=$1 want=$2; shift 2; "$@" >/dev/null 2>"${TMPDIR:-/tmp}/acal-err.$$"; rc=$?
  if [ $rc = "$want" ]; then echo "PASS can-cli/$name"; else echo "FAIL can-cli/$name: exit $rc, want $want: $(head -c 200 "${TMPDIR:-/tmp}/acal-err.$$")"; fi; }
t acald-help 0 "$bin/acald" --help
t acald-needs-can 2 "$bin/acald"
t acald-no-such-interface 2 "$bin/acald" --can nosuchcan0
t acald-bad-gpio 2 "$bin/acald" --can nosuchcan0 --gpio-busy nocolon
t acald-no-such-camera 2 "$bin/acald" --can nosuchcan0 --camera /dev/nosuchvideo
t acald-bad-margin 2 "$bin/acald" --can nosuchcan0 --margin-px -1
t robotsim-help 0 "$bin/acal-robotsim" --help
t robotsim-needs-can 2 "$bin/acal-robotsim"
t canmsg-help 0 "$bin/acal-canmsg" --help
t canmsg-bad-model 2 "$bin/acal-canmsg" start --model fancy
t canmsg-bad-mount 2 "$bin/acal-canmsg" start --mount ceiling
t canmsg-bad-lens 2 "$bin/acal-canmsg" start --lens fisheye
t canmsg-plan-k3-needs-opencv 2 "$bin/acal-canmsg" start --plan-k3
t canmsg-sample-extra-argument 2 "$bin/acal-canmsg" sample extra
t canmsg-decode-extra-argument 2 "$bin/acal-canmsg" decode /dev/null extra
t canmsg-sample-no-fields 2 "$bin/acal-canmsg" sample --model full
printf '401#01\n' | "$bin/acal-canmsg" decode >/dev/null 2>"${TMPDIR:-/tmp}/acal-err.$$"
if [ $? = 1 ] && grep -q 'wrong length' "${TMPDIR:-/tmp}/acal-err.$$"; then echo "PASS can-cli/decode-short-frame-rejected"; else echo "FAIL can-cli/decode-short-frame-rejected"; fi
[ "$("$bin/acal-canmsg" start)" = "401#0101000000000000" ] && echo "PASS can-cli/start-frame" || echo "FAIL can-cli/start-frame: $("$bin/acal-canmsg" start)"
[ "$("$bin/acal-canmsg" start --mount eye-to-hand)" = "401#0109000000000000" ] && echo "PASS can-cli/start-frame-eye-to-hand: byte 1 bit 3" ||
  echo "FAIL can-cli/start-frame-eye-to-hand: $("$bin/acal-canmsg" start --mount eye-to-hand)"
[ "$("$bin/acal-canmsg" start --lens opencv)" = "401#0111000000000000" ] && echo "PASS can-cli/start-frame-opencv-lens: byte 1 bit 4" ||
  echo "FAIL can-cli/start-frame-opencv-lens: $("$bin/acal-canmsg" start --lens opencv)"
[ "$("$bin/acal-canmsg" status --node 2)" = "402#0301000000000000" ] && echo "PASS can-cli/node-after-command" ||
  echo "FAIL can-cli/node-after-command: $("$bin/acal-canmsg" status --node 2 2>&1)"
[ "$("$bin/acal-canmsg" start --lens opencv --plan-k3)" = "401#0131000000000000" ] && echo "PASS can-cli/start-frame-plan-k3: byte 1 bit 5" ||
  echo "FAIL can-cli/start-frame-plan-k3: $("$bin/acal-canmsg" start --lens opencv --plan-k3)"
rm -f "${TMPDIR:-/tmp}/acal-err.$$"
"$bin/acal-canmsg" sample > "${TMPDIR:-/tmp}/acal-sample.$$" || { echo "FAIL can-dbc/sample"; exit 1; }
"$venv/bin/python" - tools/activecal.dbc "${TMPDIR:-/tmp}/acal-sample.$$" "$bin/acal-canmsg" <<'PY'
import json, subprocess, sys, cantools
db = cantools.database.load_file(sys.argv[1])
groups, cur = [], None
for line in open(sys.argv[2]):
    if line.startswith("# "):
        cur = (json.loads(line[2:]), []); groups.append(cur)
    elif line.strip():
        i, d = line.strip().split("#"); cur[1].append((int(i, 16), bytes.fromhex(d)))
ok = True
for want, frames in groups:
    m = db.get_message_by_name(want["message"])
    got = {}
    for fid, data in frames:
        if fid != m.frame_id: ok = False; print("    %s: id %x, DBC says %x" % (want["message"], fid, m.frame_id))
        got.update(db.decode_message(fid, data, decode_choices=False))
    bad = [k for k, v in want.items() if k != "message" and abs(float(got.get(k, float("nan"))) - float(v)) > 1e-6 * max(1.0, abs(float(v)))]
    print("%s can-dbc/%s: %d frames, %d fields agree with cantools%s" % ("FAIL" if bad else "PASS", want["message"], len(frames),
          len(want) - 1 - len(bad), (": " + ", ".join("%s ours %s cantools %s" % (k, want[k], got.get(k)) for k in bad)) if bad else ""))
    ok &= not bad
# the other way: a start command and a pose report encoded by cantools from the DBC
cmd = db.get_message_by_name("ACAL_COMMAND")
frames = ["%03X#%s" % (cmd.frame_id, cmd.encode({"Command": 1, "Plan": 0, "Model": 3, "Mount": 0, "Lens": 0, "PlanK3": 0}).hex()),
          "%03X#%s" % (cmd.frame_id, cmd.encode({"Command": 1, "Plan": 1, "Model": 0, "Mount": 1, "Lens": 0, "PlanK3": 0}).hex()),
          "%03X#%s" % (cmd.frame_id, cmd.encode({"Command": 1, "Plan": 1, "Model": 0, "Mount": 0, "Lens": 1, "PlanK3": 0}).hex()),
          "%03X#%s" % (cmd.frame_id, cmd.encode({"Command": 1, "Plan": 1, "Model": 0, "Mount": 0, "Lens": 1, "PlanK3": 1}).hex())]
pose = db.get_message_by_name("ACAL_POSE")
vals = {"Tx": 600.0, "Ty": 1.5, "Tz": 450.25, "Qw": 0.0, "Qx": 1.0, "Qy": 0.0, "Qz": 0.0, "Station": 3}
raw = []
for k, names in enumerate([["Tx", "Station"], ["Ty"], ["Tz"], ["Qw"], ["Qx"], ["Qy"], ["Qz"]]):
    sig = {"FrameIndex": k, "Counter": 5}
    for n in names: sig[n] = vals[n]
    if k == 6: sig["Crc"] = 0
    raw.append(bytearray(pose.encode(sig, strict=False)))
def crc16(data, crc=0xffff):
    for b in data:
        crc ^= b << 8
        for _ in range(8): crc = ((crc << 1) ^ 0x1021) & 0xffff if crc & 0x8000 else (crc << 1) & 0xffff
    return crc
c = crc16(b"".join(bytes(r) for r in raw[:6]) + bytes(raw[6][:6]))
raw[6][6], raw[6][7] = c & 0xff, c >> 8
frames += ["%03X#%s" % (pose.frame_id, bytes(r).hex()) for r in raw]
out = subprocess.run([sys.argv[3], "decode"], input="\n".join(frames) + "\n", capture_output=True, text=True)
exp = ["command start model 3 plan 0 mount eye-in-hand lens paper", "command start model 0 plan 1 mount eye-to-hand lens paper",
       "command start model 0 plan 1 mount eye-in-hand lens opencv", "command start model 0 plan 1 mount eye-in-hand lens opencv plan-k3", "pose station 3 t 600.0000 1.5000 450.2500 q 0.0000000 1.0000000 0.0000000 0.0000000"]
got = out.stdout.strip().split("\n")
print("%s can-dbc/cantools-to-ours: %s" % ("PASS" if got == exp and out.returncode == 0 else "FAIL", got if got != exp else "commands of both mounts and lenses and a pose decode"))
ok &= got == exp
# the status numbers: include/acal/status.h, the DBC's value table and the
# protocol document's table name each number alike
import os, re
top = os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[1])))
hdr = dict((int(n), name) for name, n in re.findall(r"^\s*(ACAL_(?:OK|ERR_\w+))\s*=\s*(\d+)\s*,", open(os.path.join(top, "include/acal/status.h")).read(), re.M))
dbc = dict((int(k), str(v)) for k, v in (db.get_message_by_name("ACAL_STATUS").get_signal_by_name("Error").choices or {}).items())
doc = dict((int(n), name) for n, name in re.findall(r"^\| (\d+) \| `(ACAL_\w+)` \|", open(os.path.join(top, "docs/can-protocol.md")).read(), re.M))
bad = ["%d: header %s, DBC %s, docs/can-protocol.md %s" % (n, hdr.get(n), dbc.get(n), doc.get(n))
       for n in sorted(set(hdr) | set(dbc) | set(doc)) if not hdr.get(n) == dbc.get(n) == doc.get(n)]
print("%s can-dbc/status-numbers: %d statuses%s" % ("FAIL" if bad or not hdr else "PASS", len(hdr),
      (": " + "; ".join(bad)) if bad else " named alike in status.h, the DBC and the protocol document"))
ok &= not bad and bool(hdr)
sys.exit(0 if ok else 1)
PY
rc=$?
rm -f "${TMPDIR:-/tmp}/acal-sample.$$"
exit $rc
