#!/usr/bin/env python3
"""Writes a simulated push recovery as a tilt CSV that `balance-id fit-pd`
and `balance-id report --push` read ("time[s],tilt[rad]", 120 Hz).

The model is eq. (3) of Zelei, Milton, Stepan & Insperger 2021,
theta'' = a theta - p theta(t - tau) - d theta'(t - tau) + u(t), at rest
before a smooth push u = sin^2(pi t / 0.3 s) on [0, 0.3 s], integrated by
RK4 with h = 1/2400 s (tau rounded to a multiple of h) and the delayed
state between steps by cubic Hermite interpolation; 1 s before the push
and 20 s after, scaled to a 3.87 deg peak (the paper's mean excursion).

usage: simulate-push-recovery.py A P D TAU OUT.csv
"""
import math
import sys


def simulate(a, p, d, tau):
    h = 1.0 / 2400.0
    lag = round(tau / h)
    pre, steps = 2400, 2400 * 21
    th, om, al = [0.0] * (steps + 1), [0.0] * (steps + 1), [0.0] * (steps + 1)

    def push(t):
        return math.sin(math.pi * t / 0.3) ** 2 if 0 <= t <= 0.3 else 0.0

    def delayed(k, half):
        i = k - lag
        if i < 0:
            return 0.0, 0.0
        if half != 0.5:
            j = i + int(half)
            return th[j], om[j]
        return (0.5 * (th[i] + th[i + 1]) + h * (om[i] - om[i + 1]) / 8.0,
                0.5 * (om[i] + om[i + 1]) + h * (al[i] - al[i + 1]) / 8.0)

    def accel(t, theta, k, half):
        td, wd = delayed(k, half)
        return a * theta - p * td - d * wd + push(t)

    for k in range(steps):
        t = (k - pre) * h
        al[k] = accel(t, th[k], k, 0.0)
        k1t, k1w = om[k], al[k]
        k2t, k2w = om[k] + 0.5 * h * k1w, accel(t + 0.5 * h, th[k] + 0.5 * h * k1t, k, 0.5)
        k3t, k3w = om[k] + 0.5 * h * k2w, accel(t + 0.5 * h, th[k] + 0.5 * h * k2t, k, 0.5)
        k4t, k4w = om[k] + h * k3w, accel(t + h, th[k] + h * k3t, k, 1.0)
        th[k + 1] = th[k] + h / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t)
        om[k + 1] = om[k] + h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w)
    out = th[::20]
    scale = 3.87 * math.pi / 180.0 / max(abs(v) for v in out)
    return [v * scale for v in out]


def main(argv):
    if len(argv) != 6:
        sys.exit(__doc__)
    a, p, d, tau = (float(x) for x in argv[1:5])
    with open(argv[5], "w") as f:
        f.write("time[s],tilt[rad]\n")
        for k, v in enumerate(simulate(a, p, d, tau)):
            f.write("%.17g,%.17g\n" % (k / 120.0, v))


if __name__ == "__main__":
    main(sys.argv)
