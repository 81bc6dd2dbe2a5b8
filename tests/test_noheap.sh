#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The core references no heap, stdio or exit: the symbols its archive needs
# from outside itself may only be libm and the C string functions.
status=0
for lib in "$@"; do
  if [ ! -f "$lib" ]; then echo "FAIL no-heap/$lib: library not built"; status=1; continue; fi
  def=$(nm --defined-only "$lib" | awk 'NF == 3 {print $3}' | sort -u)
  ext=$(nm -u "$lib" | awk 'NF >= 1 && $NF !~ /:$/ {print $NF}' | sort -u | grep -vxF "$def")
  bad=$(printf '%s\n' "$ext" | grep -E '^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|.*printf|puts|f?open|fwrite|fread|exit|_exit|abort|strto.*|atoi|getenv|time|clock)$')
  if [ -n "$bad" ]; then echo "FAIL no-heap/$lib: references $(echo $bad)"; status=1;
  else echo "PASS no-heap/$lib: no heap, stdio or exit (external symbols: $(echo $ext))"; fi
  extra=$(printf '%s\n' "$ext" | grep -vE '^(sqrtf?|fabsf?|sinf?|cosf?|sincosf?|atan2f?|asinf?|acosf?|powf?|logf?|expf?|mem(set|cpy|move|cmp)|strlen|__stack_chk_fail)$' | grep -v '^$')
  if [ -n "$extra" ]; then echo "FAIL no-heap/$lib-only-libm-and-string: also needs $(echo $extra)"; status=1;
  else echo "PASS no-heap/$lib-only-libm-and-string"; fi
done
exit $status
