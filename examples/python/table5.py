"""The paper's Table 5 from Python: the weighted r.m.s. of the seat's heave
(m/s^2) and the cab's pitch (rad/s^2) for the five cab mounts of the
preset, beside the published values, on the terrain calibrated so that the
rubber mounts' seat value is the paper's 0.65 m/s^2 (the default of
`ridelab compare`; README, "How far the reproduction is from the paper").

    pip install .            # from the repository root
    python examples/python/table5.py [DURATION_S]
"""

import sys

import ridelab


def main(duration_s: float = 60.0) -> None:
    r = ridelab.compare(duration=duration_s)
    published = r["published"]["weighted_rms"]
    cal = r["calibration"]
    if cal:
        print(f"terrain roughness scale {cal['scale']:.5f} (tri seat a_w calibrated to the paper's value)")
    print(f"{'mount':<6} {'seat a_w':>9} {'paper':>6} {'pitch a_w':>10} {'paper':>6}   (m/s^2, rad/s^2; {duration_s:g} s)")
    for mount in r["order"]:
        m = r["mounts"][mount]
        seat = m["seat_heave"]["weighted_rms"]
        pitch = m["cab_pitch"]["weighted_rms"]
        p = published.get(mount, {})
        print(f"{mount:<6} {seat:9.3f} {p.get('seat_heave', float('nan')):6.2f} {pitch:10.3f} {p.get('cab_pitch', float('nan')):6.2f}")
    hpi = r["reductions"]["hpi"]
    print(
        f"hpi against tri: seat {hpi['seat_heave']['weighted_rms_percent']:.1f} %, "
        f"pitch {hpi['cab_pitch']['weighted_rms_percent']:.1f} % (paper: 35.4 %, 42.4 %)"
    )

if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 60.0)
