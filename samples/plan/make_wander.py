#!/usr/bin/python3
"""Writes wander_nav.csv: a recorded-looking meander over the transponders for plan.yaml.

The horizontal distance swings between 10 m and 140 m, the bearing turns round and wobbles,
the heading follows the course with yaw, roll and pitch are swell (the shape of
calibration/src/synthetic.cpp's track, shortened to 20 minutes).
Run: /usr/bin/python3 samples/plan/make_wander.py > samples/plan/wander_nav.csv
"""
import math

TWO_PI = 2.0 * math.pi


def position(t):
    r = 10.0 + 130.0 * (0.5 - 0.5 * math.cos(TWO_PI * t / 400.0))
    bearing = TWO_PI * t / 900.0 + 0.9 * math.sin(TWO_PI * t / 250.0)
    return r * math.sin(bearing), r * math.cos(bearing)


print("time_s,east_m,north_m,up_m,heading_deg,pitch_deg,roll_deg")
for k in range(1201):
    t = float(k)
    e, n = position(t)
    e1, n1 = position(t + 0.5)
    e0, n0 = position(t - 0.5)
    heading = math.atan2(e1 - e0, n1 - n0) + math.radians(5.0) * math.sin(TWO_PI * t / 47.0)
    heading = math.degrees(heading) % 360.0
    roll = 3.0 * math.sin(TWO_PI * t / 8.3 + 0.4)
    pitch = 1.5 * math.sin(TWO_PI * t / 6.1 + 1.1)
    print(f"{t:.1f},{e:.4f},{n:.4f},0.0,{heading:.4f},{pitch:.4f},{roll:.4f}")
