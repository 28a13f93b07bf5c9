"""Writes examples/meas.csv: a synthetic seat acceleration "measurement" for
the README's `ridelab evaluate` example. 10 s at 1000 Hz, one column `az`
(m/s^2, no time column: the rate is given on the command line): three tones
(2.1 Hz 0.40 m/s^2, 5.3 Hz 0.25 m/s^2, 35 Hz 0.15 m/s^2 amplitude) plus
Gaussian noise of 0.05 m/s^2 r.m.s. from Python's `random` seeded with 1.
Not a measurement of a real machine.

Run from the repository root: python3 tools/make_meas.py
"""

import math
import random

RATE_HZ = 1000
DURATION_S = 10.0
TONES = [(2.1, 0.40, 0.0), (5.3, 0.25, 0.4), (35.0, 0.15, 1.1)]  # Hz, m/s^2, rad


def main():
    rng = random.Random(1)
    with open("examples/meas.csv", "w") as f:
        f.write("az\n")
        for k in range(int(RATE_HZ * DURATION_S)):
            t = k / RATE_HZ
            a = sum(amp * math.sin(2 * math.pi * fr * t + ph) for fr, amp, ph in TONES)
            f.write(f"{a + rng.gauss(0.0, 0.05):.6f}\n")


if __name__ == "__main__":
    main()
