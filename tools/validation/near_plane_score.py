#!/usr/bin/env python3
"""Fixes near a planar array's plane against the simulator's truth: where the lost ones were
lost, and whether the position's stated sigma covers the error of the ones kept.

    near_plane_score.py --truth DIR/truth.csv --fixes fixes.csv --config DIR/system.yaml
                        [--elevation-deg 10] [--label TEXT]

Near the plane: the true direction in the array frame U (truth.csv x_u_m, y_u_m, z_u_m at
t_rx) is within --elevation-deg of the array's plane. Per fixes file it prints
- `degenerate_geometry` counts by where they were made: `resolver` (no direction from the
  cosines: the fixes file has no cos_x), `motion` (cosines but no position: the motion
  correction's epoch step), and how many of all replies had the truth above the plane;
- for the `ok` fixes near the plane: how many are on the plane (|u_z| < 1e-3: the constrained
  estimate, moved off it by at most the motion correction's pose step), on the wrong side of it (the truth more than 2 sigma_z on the other side), and
  the fraction whose position error in U is within 2 sigma: per axis z (|dz| <= 2 sigma_z)
  and in the plane (chi-square of (dx, dy) with 2 degrees of freedom <= 5.99, 95 %).
The sigma is the front end's direction covariance (CycleResolver's fine covariance) times the
slant range: per cosine var = 1 / (SNR k^2 d^2) for the cross (SNR = 10^(snr_db/10) capped at
1e6, k = 2 pi f0 / c, d the spacing), u_z's sigma half the larger step from u_z to the ends
of the interval that |u_xy| +- 2 sigma_r maps to (cycle_resolution.hpp). The range's own sigma
(centimetres) is left out: it is along u, not across it, and 1e-2 of the metres at stake here.
On the deep 200 m circle (no fix near the plane, the image resolved) 95.1 % (z) and 95.4 %
(x, y) of the ok fixes are within 2 sigma by this measure.
"""
import argparse
import math

from usbl_scoring import by_reply, centre_frequencies_hz, load_config, number, read_csv


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--truth", required=True)
    ap.add_argument("--fixes", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--elevation-deg", type=float, default=10.0)
    ap.add_argument("--label", default="")
    ap.add_argument("--old-sigma", action="store_true",
                    help="u_z's sigma as the front end stated it on main at bcf5f44: linearised, "
                         "|u_z| held at least 0.05 from the plane")
    a = ap.parse_args()
    config = load_config(a.config)
    c_mps = float(config["sound_speed_mps"])
    elements = config["array"]["elements_m"]
    d_m = abs(float(elements[0][0]) - float(elements[2][0]))
    f0 = centre_frequencies_hz(config, "near_plane_score")
    truth = by_reply(read_csv(a.truth))
    fixes = read_csv(a.fixes)
    limit = math.sin(math.radians(a.elevation_deg))

    counts = {"replies": len(truth), "truth_above_plane": 0, "degenerate_resolver": 0, "degenerate_motion": 0,
              "degenerate_other": 0, "near_plane_replies": 0, "near_ok": 0, "on_plane": 0, "wrong_side": 0,
              "z_within_2sigma": 0, "xy_within_2sigma": 0}
    for t in truth.values():
        u = [number(t[k]) for k in ("x_u_m", "y_u_m", "z_u_m")]
        n = math.sqrt(sum(x * x for x in u))
        if u[2] > 0.0:
            counts["truth_above_plane"] += 1
        if abs(u[2]) / n < limit:
            counts["near_plane_replies"] += 1
    worst = []
    for f in fixes:
        key = (f["ping"], f["transponder"])
        if key not in truth:
            continue
        status = f["status"]
        if status == "degenerate_geometry":
            if f["cos_x"] == "":
                counts["degenerate_resolver"] += 1
            elif f["x_u_m"] == "":
                counts["degenerate_motion"] += 1
            else:
                counts["degenerate_other"] += 1
            continue
        if status != "ok" or f["x_u_m"] == "":
            continue
        t = truth[key]
        ut = [number(t[k]) for k in ("x_u_m", "y_u_m", "z_u_m")]
        rt = math.sqrt(sum(x * x for x in ut))
        if abs(ut[2]) / rt >= limit:
            continue
        counts["near_ok"] += 1
        p = [number(f[k]) for k in ("x_u_m", "y_u_m", "z_u_m")]
        r = math.sqrt(sum(x * x for x in p))
        u = [x / r for x in p]
        snr = min(10.0 ** (number(f["snr_db"]) / 10.0), 1e6)
        k = 2.0 * math.pi * f0[f["transponder"]] / c_mps
        var_c = 1.0 / (snr * k * k * d_m * d_m)
        sigma_r = math.sqrt(var_c)
        rho = min(math.hypot(u[0], u[1]), 1.0)
        z_high = math.sqrt(1.0 - max(rho - 2.0 * sigma_r, 0.0) ** 2)
        z_low = math.sqrt(max(1.0 - (rho + 2.0 * sigma_r) ** 2, 0.0))
        sigma_z_m = r * 0.5 * max(z_high - abs(u[2]), abs(u[2]) - z_low)
        if a.old_sigma:
            sigma_z_m = r * rho * sigma_r / max(abs(u[2]), 0.05)
        sigma_xy_m = r * sigma_r
        dz = p[2] - ut[2]
        chi2_xy = ((p[0] - ut[0]) ** 2 + (p[1] - ut[1]) ** 2) / (sigma_xy_m ** 2)
        if abs(u[2]) < 1e-3:
            counts["on_plane"] += 1
        if p[2] * ut[2] < 0.0 and abs(ut[2]) > 2.0 * sigma_z_m:
            counts["wrong_side"] += 1
        if abs(dz) <= 2.0 * sigma_z_m:
            counts["z_within_2sigma"] += 1
        if chi2_xy <= 5.99:
            counts["xy_within_2sigma"] += 1
        worst.append((abs(dz) / sigma_z_m, f["ping"], f["transponder"], dz, sigma_z_m, ut[2], p[2]))
    n = max(counts["near_ok"], 1)
    print(f"{a.label}: " + ", ".join(f"{k} {v}" for k, v in counts.items()) +
          f"; z within 2 sigma {counts['z_within_2sigma'] / n:.3f}, xy within 2 sigma {counts['xy_within_2sigma'] / n:.3f}")
    worst.sort(reverse=True)
    for w in worst[:3]:
        print(f"  worst |dz|/sigma_z {w[0]:.2f}: ping {w[1]} {w[2]} dz {w[3]:.2f} m sigma_z {w[4]:.2f} m "
              f"z_true {w[5]:.2f} z_fix {w[6]:.2f}")


if __name__ == "__main__":
    main()
