#!/usr/bin/env python3
"""Availability and wrong cycles of a fixes file against the simulator's truth.

    python3 tools/validation/cycle_aid_summary.py truth.csv fixes.csv local|array [label]

Per transponder: fixes (rows of truth), fraction ok, fraction ok with a wrong cycle (a
direction cosine more than `threshold` from the truth; one cycle of the 0.3 m cross moves a
cosine by lambda/d = 0.24-0.36, the noise at 14 dB is ~0.01), fraction tracked, the median
SNR of the detected fixes, and the fraction of filtered coordinates within 2 sigma of the
truth (`local`: fixes made with navigation, filtered in G against east/north/up of the
truth; `array`: without, in U against x_u/y_u/z_u).
"""
import sys
from collections import defaultdict

from usbl_scoring import by_reply, optional_number, read_csv

THRESHOLD = 0.1


def main():
    truth_path, fixes_path = sys.argv[1], sys.argv[2]
    frame = sys.argv[3]
    label = sys.argv[4] if len(sys.argv) > 4 else fixes_path
    cols = ("east_m", "north_m", "up_m") if frame == "local" else ("x_u_m", "y_u_m", "z_u_m")
    truth = by_reply(read_csv(truth_path))
    fixes = read_csv(fixes_path)
    stats = defaultdict(lambda: defaultdict(int))
    snrs = defaultdict(list)
    for f in fixes:
        key = (f["ping"], f["transponder"])
        t = truth.get(key)
        if t is None:
            continue
        s = stats[f["transponder"]]
        s["fixes"] += 1
        s["status_" + f["status"]] += 1
        if optional_number(f, "snr_db") is not None:
            snrs[f["transponder"]].append(optional_number(f, "snr_db"))
        if f["status"] == "ok":
            s["ok"] += 1
            dx = abs(optional_number(f, "cos_x") - float(t["cos_x"]))
            dy = abs(optional_number(f, "cos_y") - float(t["cos_y"]))
            if max(dx, dy) > THRESHOLD:
                s["wrong"] += 1
            if f.get("tracked") == "1":
                s["tracked"] += 1
        if optional_number(f, "filt_x_m") is not None:
            for axis, col in zip("xyz", cols):
                err = optional_number(f, "filt_" + axis + "_m") - float(t[col])
                sig = optional_number(f, "filt_sigma_" + axis + "_m")
                s["filt_total"] += 1
                if abs(err) <= 2.0 * sig:
                    s["filt_inside"] += 1
    for tr, s in sorted(stats.items()):
        n = s["fixes"]
        med = sorted(snrs[tr])[len(snrs[tr]) // 2] if snrs[tr] else float("nan")
        statuses = ", ".join(f"{k[7:]} {v}" for k, v in sorted(s.items()) if k.startswith("status_"))
        filt = (f"{s['filt_inside'] / s['filt_total']:.3f} of {s['filt_total']}" if s["filt_total"] else "none")
        print(f"{label} {tr}: fixes {n}, ok {s['ok'] / n:.3f}, wrong {s['wrong'] / n:.4f} "
              f"({s['wrong']} of {s['ok']} ok), tracked {s['tracked'] / n:.3f}, median snr {med:.1f} dB, "
              f"filtered within 2 sigma {filt}; statuses: {statuses}")


if __name__ == "__main__":
    main()
