#!/usr/bin/env python3
"""Which fixes carry a calibration's noise-free error (docs/front-end.md "A small bias at low
elevation"): the noise-free fixes of tools/validation/antithetic_bias.sh
(USBL_ANTITHETIC_NOISE_FREE=1, with the run's snr_db) are calibrated with the run's weights as
they are, and with a subset of them replaced by the simulator's truth; the estimator is linear
at this size, so the change is that subset's share. Subsets: all (what is left is the model
against the simulator), the ranges only, the fixes in the vessel's turns (|yaw rate| above
0.02 rad/s within 1 s, from the navigation), those on straight lines, and by |u_z|.

    python3 tools/validation/bias_parts.py BUILD_DIR OUT_DIR/seedN

prints the roll, pitch and heading error of each variant in mdeg (a few seconds per variant).
"""
import bisect, csv, json, math, os, subprocess, sys

from usbl_scoring import by_reply, read_csv

build, seed_dir = sys.argv[1], sys.argv[2]
free = os.path.join(seed_dir, "noise_free")
usbl = os.path.join(build, "apps", "usbl")
truth = by_reply(read_csv(os.path.join(free, "sim", "truth.csv")))
nav = list(csv.DictReader(open(os.path.join(free, "sim", "nav.csv"))))
nav_t = [float(r["time_s"]) for r in nav]
heading = [math.radians(float(r["heading_deg"])) for r in nav]
yaw_rate = [0.0] + [math.remainder(heading[k + 1] - heading[k - 1], 2 * math.pi) / (nav_t[k + 1] - nav_t[k - 1])
                    for k in range(1, len(nav) - 1)] + [0.0]
fixes = list(csv.DictReader(open(os.path.join(free, "fixes_run_snr.csv"))))
fields = list(fixes[0].keys())


def turning(t_s):
    lo, hi = bisect.bisect_left(nav_t, t_s - 1.0), bisect.bisect_right(nav_t, t_s + 1.0)
    return any(abs(yaw_rate[k]) > 0.02 for k in range(lo, hi))


def s_of(t):
    cx, cy = float(t["cos_x"]), float(t["cos_y"])
    return math.sqrt(max(0.0, 1.0 - cx * cx - cy * cy))


def variant(name, pick, what):
    """Fixes with `what` ("cosines", "range" or "both") of the picked ok fixes taken from the truth."""
    path = os.path.join(free, "parts_%s.csv" % name)
    with open(path, "w") as f:
        w = csv.DictWriter(f, fields)
        w.writeheader()
        for r in fixes:
            r = dict(r)
            if r["status"] == "ok" and pick(r):
                t = truth[(r["ping"], r["transponder"])]
                p = [float(r[c]) for c in ("x_u_m", "y_u_m", "z_u_m")]
                rng = math.sqrt(sum(v * v for v in p))
                if what in ("range", "both"):
                    rng = math.sqrt(sum(float(t[c]) ** 2 for c in ("x_u_m", "y_u_m", "z_u_m")))
                cx, cy = (float(t["cos_x"]), float(t["cos_y"])) if what in ("cosines", "both") else (
                    float(r["cos_x"]), float(r["cos_y"]))
                z = -math.sqrt(max(0.0, 1.0 - cx * cx - cy * cy)) * (1.0 if p[2] < 0.0 else -1.0)
                r["cos_x"], r["cos_y"] = "%.9f" % cx, "%.9f" % cy
                r["x_u_m"], r["y_u_m"], r["z_u_m"] = "%.6f" % (rng * cx), "%.6f" % (rng * cy), "%.6f" % (rng * z)
            w.writerow(r)
    return path


# The run's weights, as antithetic_bias.sh's noise-free calibration.
groups = {g["group"]: g for g in json.load(open(os.path.join(seed_dir, "run", "calibration.json")))["methods"]["lsq"]["noise_groups"]}
sigma = lambda name: groups[name].get("estimated_sigma", groups[name]["prior_sigma"])
options = ["--no-estimate-noise", "--reject", "1e9", "--range-sigma", "%.6g" % sigma("range"),
           "--rtk-horizontal-sigma", "%.6g" % sigma("navigation_horizontal"),
           "--rtk-vertical-sigma", "%.6g" % sigma("navigation_vertical")]
inst = json.load(open(os.path.join(free, "sim", "truth.json")))["installation"]
variants = [
    ("front-end fixes as they are", os.path.join(free, "fixes_run_snr.csv")),
    ("truth for every fix (left: the model against the simulator)", variant("truth", lambda r: True, "both")),
    ("truth ranges, front-end cosines", variant("ranges", lambda r: True, "range")),
    ("truth cosines in the turns", variant("turns", lambda r: turning(float(r["t_rx_s"])), "cosines")),
    ("truth cosines on straight lines", variant("straight", lambda r: not turning(float(r["t_rx_s"])), "cosines")),
    ("truth cosines at |u_z| < 0.2", variant("s02", lambda r: s_of(truth[(r["ping"], r["transponder"])]) < 0.2, "cosines")),
    ("truth cosines at |u_z| 0.2-0.4", variant("s24", lambda r: 0.2 <= s_of(truth[(r["ping"], r["transponder"])]) < 0.4, "cosines")),
    ("truth cosines at |u_z| >= 0.4", variant("s4", lambda r: s_of(truth[(r["ping"], r["transponder"])]) >= 0.4, "cosines")),
]
for label, path in variants:
    report = path[:-4] + ".json"
    subprocess.run([usbl, "calibrate", "--config", os.path.join(free, "sim", "system_true.yaml"), "--fixes", path,
                    "--nav", os.path.join(free, "sim", "nav.csv"), "--method", "lsq", "--report", report, "-q"] + options,
                   check=True)
    r = json.load(open(report))
    e = [1000.0 * (r[k] - inst[k]) for k in ("heading_deg", "pitch_deg", "roll_deg")]
    print("%-62s h / p / r %+.3f / %+.3f / %+.3f mdeg" % (label, *e))
