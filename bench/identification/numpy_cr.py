#!/usr/bin/env python3
"""CR(m) of Lee, Zhang & Hogan (2021, eq. 9) in numpy: the peer baseline of
bench_identification's BM_Cr10 on the same shape (5 trials x 9000 samples x
4 channels, m = 10).

Written as a numpy user would, vectorized per lag: each trial is centred,
R_hat(k) = z[k:].T @ z[:N-k] / (N - k) for k = 0..m+1 (one BLAS product per
lag), averaged over trials, then A = [R(2) .. R(m+1)] pinv([R(1) .. R(m)]).

Prints one JSON object: timing in microseconds (best and median of the
repetitions, like Google Benchmark's CPU time: process_time), numpy version
and the BLAS library actually mapped into the process (numpy's build config
names only "blas"; Debian's alternatives decide which one loads).
"""
import argparse
import json
import os
import statistics
import time

import numpy as np

TRIALS, LENGTH, CHANNELS, M = 5, 9000, 4, 10


def make_data(seed=2021):
    rng = np.random.default_rng(seed)
    a = np.array([[0.99, 0.01, 0.0, 0.0], [-0.02, 0.98, 0.01, 0.0],
                  [0.0, 0.0, 0.95, 0.05], [0.01, 0.0, -0.05, 0.95]])
    trials = []
    for _ in range(TRIALS):
        x = np.zeros(CHANNELS)
        noise = 0.01 * rng.standard_normal((LENGTH + 2000, CHANNELS))
        z = np.empty((LENGTH, CHANNELS))
        for t in range(-2000, LENGTH):
            x = a @ x + noise[t + 2000]
            if t >= 0:
                z[t] = x
        trials.append(z + 0.003 * rng.standard_normal(z.shape))
    return trials


def cr(trials, m):
    max_lag = m + 1
    n = trials[0].shape[1]
    mean = np.zeros((max_lag + 1, n, n))
    for z in trials:
        c = z - z.mean(axis=0)
        big_n = c.shape[0]
        for k in range(max_lag + 1):
            mean[k] += c[k:].T @ c[:big_n - k] / (big_n - k)
    mean /= len(trials)
    x = np.hstack(mean[1:m + 1])
    y = np.hstack(mean[2:m + 2])
    return y @ np.linalg.pinv(x)


def blas_libraries():
    names = set()
    with open("/proc/self/maps") as maps:
        for line in maps:
            path = line.split()[-1]
            base = os.path.basename(path)
            if any(key in base for key in ("blas", "atlas", "mkl", "blis")):
                names.add(os.path.realpath(path))
    return sorted(names)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--repetitions", type=int, default=30)
    args = parser.parse_args()
    trials = make_data()
    cr(trials, M)  # warm-up: loads BLAS, touches the data
    times = []
    for _ in range(args.repetitions):
        start = time.process_time()
        cr(trials, M)
        times.append((time.process_time() - start) * 1e6)
    print(json.dumps({
        "name": "numpy_cr10",
        "shape": f"{TRIALS} x {LENGTH} x {CHANNELS}, m = {M}",
        "best_us": min(times),
        "median_us": statistics.median(times),
        "repetitions": args.repetitions,
        "numpy": np.__version__,
        "blas": blas_libraries(),
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE", ""),
    }))


if __name__ == "__main__":
    main()
