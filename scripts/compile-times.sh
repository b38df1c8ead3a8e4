#!/usr/bin/env bash
# Where a build's time goes: a compiler and linker launcher that appends one
# line per compile or link step to $BALANCE_ID_COMPILE_LOG (default
# /tmp/balance-id-compile-times.log): user CPU s, system CPU s, peak RSS KiB,
# wall s, output file. CPU seconds are what to compare; wall time depends on
# what else the machine runs.
#
#   cmake -S . -B build-times -DCMAKE_BUILD_TYPE=Release \
#     -DCMAKE_CXX_COMPILER_LAUNCHER=$PWD/scripts/compile-times.sh \
#     -DCMAKE_CXX_LINKER_LAUNCHER=$PWD/scripts/compile-times.sh
#   cmake --build build-times -j2
#   scripts/compile-times.sh --summary      # CPU s per target, heaviest first
set -uo pipefail
log=${BALANCE_ID_COMPILE_LOG:-/tmp/balance-id-compile-times.log}
if [ "${1:-}" = "--summary" ]; then
  awk '{cpu = $1 + $2; total += cpu
        target = $5; sub(/\/CMakeFiles\/.*\.dir\/.*/, "", target)
        if ($5 ~ /\.o$/) kind = "compile"; else kind = "link"
        by[target " " kind] += cpu; n[target " " kind]++ }
       END { for (k in by) printf "%8.1f s  %3d  %s\n", by[k], n[k], k
             printf "%8.1f s  total CPU\n", total }' "$log" | sort -rn
  exit 0
fi
out=unknown
prev=""
for arg in "$@"; do
  [ "$prev" = "-o" ] && out=$arg
  prev=$arg
done
times=$(mktemp)
start=$(date +%s.%N)
/usr/bin/time -f "%U %S %M" -o "$times" "$@"
rc=$?
end=$(date +%s.%N)
printf '%s %s %s\n' "$(cat "$times")" "$(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.2f", b-a}')" "$out" >> "$log"
rm -f "$times"
exit $rc
