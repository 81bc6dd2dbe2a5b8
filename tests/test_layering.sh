#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The core's file-level call graph is a DAG: for each lib/*.c, the other
# lib/*.c files that define the symbols its object references (nm: the
# defined globals of one object against the undefined ones of another).
# Prints the graph ("file.c: callee.c ...") and one line per circle found.
# Usage: sh tests/test_layering.sh [OBJDIR]   (default build/obj)
dir=${1:-build/obj}
cd "$(dirname "$0")/.." || exit 1
name="layering/no-cycle $dir"
objs=$(for f in lib/*.c; do printf '%s ' "$dir/$(basename "$f" .c).o"; done)
for o in $objs; do
  [ -f "$o" ] || { echo "FAIL $name: $o not built (make lib)"; exit 1; }
done
for o in $objs; do
  f=$(basename "$o" .o).c
  nm -g --defined-only "$o" | awk -v f="$f" 'NF == 3 {print "D", f, $3}'
  nm -u "$o" | awk -v f="$f" 'NF >= 1 {print "U", f, $NF}'
done | awk -v name="$name" '
  $1 == "D" { def[$3] = $2; files[$2] = 1; next }
  { use[++nu] = $2 " " $3; files[$2] = 1 }
  END {
    for (k = 1; k <= nu; k++) {
      split(use[k], a, " ")
      d = def[a[2]]
      if (d != "" && d != a[1] && !((a[1], d) in edge)) { edge[a[1], d] = 1; out[a[1]] = out[a[1]] " " d }
    }
    n = 0
    for (f in files) node[++n] = f
    # sorted, for a stable listing
    for (i = 2; i <= n; i++) { v = node[i]; for (j = i - 1; j >= 1 && node[j] > v; j--) node[j + 1] = node[j]; node[j + 1] = v }
    for (i = 1; i <= n; i++) {
      m = split(out[node[i]], c, " ")
      for (x = 2; x <= m; x++) { v = c[x]; for (y = x - 1; y >= 1 && c[y] > v; y--) c[y + 1] = c[y]; c[y + 1] = v }
      s = ""; for (x = 1; x <= m; x++) s = s " " c[x]
      out[node[i]] = s
      print node[i] ":" s
    }
    cycles = 0
    for (i = 1; i <= n; i++) if (!(node[i] in color)) dfs(node[i], 0)
    if (cycles) { print "FAIL " name ": " cycles " circle(s) found"; exit 1 }
    print "PASS " name ": the call graph of the " n " files of lib/ has no circle"
  }
  # depth-first search; an edge to a file on the current path closes a circle
  function dfs(u, depth,   m, c, x, v, s, k) {
    color[u] = 1; path[depth] = u
    m = split(out[u], c, " ")
    for (x = 1; x <= m; x++) {
      v = c[x]
      if (!(v in color)) dfs(v, depth + 1)
      else if (color[v] == 1) {
        s = v
        for (k = depth; k >= 0 && path[k] != v; k--) ;
        for (k++; k <= depth; k++) s = s " -> " path[k]
        print "circle: " s " -> " v
        cycles++
      }
    }
    color[u] = 2
  }'
