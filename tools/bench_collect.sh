#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# acal-collect's chessboard speed (make bench): a rendered recording the size
# of real ones (28 BMP images, 1920x1200, a 24x17 board; made once in DIR),
# against OpenCV's plain findChessboardCorners + cornerSubPix on the same
# images in the same run (one thread, decoding included), and 2 threads
# against 1.  Ratios, not times, compare machines.
# usage: bench_collect.sh BIN DIR
bin=${1:-build/bin} dir=${2:-build/bench-collect}
py=/usr/bin/python3
here=$(cd "$(dirname "$0")" && pwd)
if ! [ -f "$dir/27.bmp" ]; then
  $py "$here/../tests/collect_scene.py" "$dir" chessboard:24x17 --image 1920x1200 --square 7 --format bmp --stations 28 \
    --spin 90 --seed 5 || { echo "bench_collect: rendering failed"; exit 1; }
fi
rate() { # images/s of acal-collect --threads $1
  "$bin/acal-collect" --speed --threads "$1" --features chessboard:24x17 --poses "$dir/poses.txt" --pose-format matrix --units m \
    -o /dev/null "$dir"/[0-9][0-9].bmp 2>&1 | sed -n 's/.*: \([0-9.]*\) images\/s (decoding and detection.*/\1/p'
}
base=$($py - "$dir" <<'PY'
import cv2, glob, sys, time
cv2.setNumThreads(1)
names = sorted(glob.glob(sys.argv[1] + "/[0-9][0-9].bmp"))
t = time.perf_counter()
for n in names:
    g = cv2.imread(n, cv2.IMREAD_GRAYSCALE)
    ok, c = cv2.findChessboardCorners(g, (24, 17))
    if ok: cv2.cornerSubPix(g, c, (9, 9), (-1, -1), (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 100, 1e-4))
print("%.2f" % (len(names) / (time.perf_counter() - t)))
PY
)
r1=$(rate 1) r2=$(rate 2)
[ -n "$base" ] && [ -n "$r1" ] && [ -n "$r2" ] || { echo "bench_collect: a run failed (base '$base', 1 thread '$r1', 2 threads '$r2')"; exit 1; }
awk -v b="$base" -v r1="$r1" -v r2="$r2" 'BEGIN {
  printf "acal-collect chessboard:24x17, 28 images 1920x1200 BMP: 1 thread %.1f images/s = %.2fx OpenCV'"'"'s plain findChessboardCorners + cornerSubPix (%.1f images/s, one thread); 2 threads %.1f images/s = %.2fx 1 thread\n", r1, r1 / b, b, r2, r2 / r1 }'
