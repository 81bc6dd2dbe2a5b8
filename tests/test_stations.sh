#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# acal-calibrate's station tests on simulated sessions (20 points, large
# motions, 0.2 px): two stations' poses swapped are named as swapped; the
# whole pose list shifted by one is named as a shift; clean sessions give
# false alarms in at most 1% of the station-runs; --reject-stations on a swap
# drops both (and maybe a false alarm) and calibrates to the truth within 4
# sigmas.  SEEDS (default 20) seeds each.
bin=$1
seeds=${SEEDS:-20}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sim() { s=$1; shift; "$bin/acal-sim" --points 20 --motions large --noise 0.2 --seed "$s" -o "$tmp/s.acal" --truth "$tmp/t.json" "$@" 2>/dev/null; }
# the poses of stations a and b exchanged; the pose list shifted by one (station j gets pose j + 1)
swap() { awk -v a="$1" -v b="$2" '{ L[NR] = $0; if ($1 == "pose" && $2 == a) ia = NR; if ($1 == "pose" && $2 == b) ib = NR }
  END { ra = L[ia]; rb = L[ib]; sub(/^pose [0-9]+/, "pose " a, rb); sub(/^pose [0-9]+/, "pose " b, ra); L[ia] = rb; L[ib] = ra
        for (i = 1; i <= NR; i++) print L[i] }' "$tmp/s.acal" > "$tmp/x.acal"; }
shift_poses() { awk '$1 == "pose" { P[$2] = $0; n = $2 > n ? $2 : n; L[NR] = "POSE " $2; next } { L[NR] = $0 }
  END { for (i = 1; i <= NR; i++) if (L[i] ~ /^POSE /) { split(L[i], f, " "); j = f[2]; k = j < n ? j + 1 : j; s = P[k]
        sub(/^pose [0-9]+/, "pose " j, s); print s } else print L[i] }' "$tmp/s.acal" > "$tmp/x.acal"; }
named=0 shifted=0 alarms=0 station_runs=0 agree=0
for seed in $(seq 1 "$seeds"); do
  sim "$seed"
  # two stations that see 4 or more points (fewer leave no equation to test a pose with)
  set -- $(awk '$1 == "obs" { n[$2]++ } END { for (j in n) if (n[j] >= 4 && j > 0) print j }' "$tmp/s.acal" | sort -n)
  a=$(eval echo "\${$((1 + seed * 37 % $#))}") b=$(eval echo "\${$((1 + (seed * 91 + 5) % $#))}")
  [ "$a" != "$b" ] || b=$(eval echo "\${$((1 + (seed * 91 + 6) % $#))}")
  lo=$((a < b ? a : b)) hi=$((a < b ? b : a))
  "$bin/acal-calibrate" "$tmp/s.acal" --json > "$tmp/c.json" 2>/dev/null
  alarms=$((alarms + $(grep -c '"fails": true' "$tmp/c.json")))
  station_runs=$((station_runs + $(grep -c '"station": ' "$tmp/c.json")))
  swap "$a" "$b"
  "$bin/acal-calibrate" "$tmp/x.acal" > "$tmp/out" 2>&1
  if grep -q "images of stations $lo and $hi paired with each other's poses" "$tmp/out"; then named=$((named + 1))
  else echo "  seed $seed: stations $a and $b swapped, not named: $(grep 'station' "$tmp/out" | head -3)"; fi
  shift_poses
  "$bin/acal-calibrate" "$tmp/x.acal" > "$tmp/out" 2>&1
  if grep -q "the poses are shifted by one against the images (image j fits pose j-1" "$tmp/out"; then shifted=$((shifted + 1))
  else echo "  seed $seed: the shift not named: $(tail -2 "$tmp/out")"; fi
  sim "$seed" --robot-noise-t 0 --robot-noise-r 0
  swap "$a" "$b"
  # every parameter within 4 of its sigmas of the truth (no robot noise: the Gauss-Markov sigmas hold)
  "$bin/acal-calibrate" "$tmp/x.acal" --reject-stations --truth "$tmp/t.json" -o "$tmp/r.json" > "$tmp/out" 2>&1
  if awk '$3 == "+-" && $5 == "true" { e = $8 < 0 ? -$8 : $8; n++; if (e > 4 * $4 && e > 1e-9) bad++ } END { exit !(n > 0 && !bad) }' "$tmp/out" &&
     grep -q "\"rejected_stations\": \[.*\b$lo, .*\b$hi\b" "$tmp/r.json"; then agree=$((agree + 1))
  else echo "  seed $seed: --reject-stations: $(grep -o '"rejected_stations": [^]]*]' "$tmp/r.json") $(grep ' true ' "$tmp/out" | head -3)"; fi
done
ok() { if [ "$2" ]; then echo "PASS stations/$1"; else echo "FAIL stations/$1"; fi; }
ok "swap-named-$named-of-$seeds" "$([ $((100 * named)) -ge $((99 * seeds)) ] && echo y)"
ok "shift-named-$shifted-of-$seeds" "$([ "$shifted" = "$seeds" ] && echo y)"
ok "clean-false-alarms-$alarms-of-$station_runs" "$([ "$station_runs" -gt 0 ] && [ $((100 * alarms)) -le "$station_runs" ] && echo y)"
ok "reject-stations-truth-within-4-sigma-$agree-of-$seeds" "$([ "$agree" = "$seeds" ] && echo y)"
t() { # name expected-status command...
  name=$1 want=$2; shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"; rc=$?
  if [ "$rc" = "$want" ]; then echo "PASS stations/$name"; else echo "FAIL stations/$name: exit $rc, want $want"; fi
}
t reject-stations-takes-no-value 2 "$bin/acal-calibrate" "$tmp/s.acal" --reject-stations=3
grep -q "reject-stations" "$tmp/err" && echo "PASS stations/reject-stations-value-named" || echo "FAIL stations/reject-stations-value-named: $(cat "$tmp/err")"
