#!/usr/bin/env bash
# Writes a synthetic cohort for the deployment tests: SUBJECTS subjects x
# TRIALS trials x SAMPLES samples of the two-channel AR(1) system
# x[t+1] = 0.9 x[t] + u[t], y[t+1] = 0.5 y[t] + 0.2 x[t] + v[t] (u, v uniform
# on [-0.5, 0.5) from one deterministic LCG, so every subject differs), in
# the BDS text layout (tab-separated, header with units, time column at
# 100 Hz), and DIR/manifest.csv naming them (pseudonyms subject-001 ...).
#   make-sway-cohort.sh DIR [SUBJECTS=100] [TRIALS=3] [SAMPLES=2000]
set -euo pipefail
dir="$1"; subjects="${2:-100}"; trials="${3:-3}"; samples="${4:-2000}"
mkdir -p "$dir"
echo "pseudonym,trials" > "$dir/manifest.csv"
awk -v n="$subjects" -v trials="$trials" -v samples="$samples" -v dir="$dir" 'BEGIN {
  seed = 4242;
  for (s = 1; s <= n; s++) {
    list = "";
    for (k = 1; k <= trials; k++) {
      f = sprintf("s%03d-t%d.txt", s, k); list = list (k > 1 ? ";" : "") f;
      print "Time[s]\tx[cm]\ty[cm]" > (dir "/" f); x = 0; y = 0;
      for (t = 1; t <= samples; t++) {
        seed = (seed * 1103515245 + 12345) % 2147483648; u = seed / 2147483648 - 0.5;
        seed = (seed * 1103515245 + 12345) % 2147483648; v = seed / 2147483648 - 0.5;
        x = 0.9 * x + u; y = 0.5 * y + 0.2 * x + v;
        printf "%.2f\t%.6f\t%.6f\n", t * 0.01, x, y > (dir "/" f);
      }
      close(dir "/" f);
    }
    printf "subject-%03d,%s\n", s, list >> (dir "/manifest.csv");
  }
}'
