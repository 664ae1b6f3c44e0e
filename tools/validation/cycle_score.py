#!/usr/bin/env python3
"""Score a fixes file against the simulator's truth.csv: availability and wrong cycles.

    cycle_score.py --truth DIR/truth.csv --fixes fixes.csv --config DIR/system.yaml
                   [--label TEXT] [--tag NAME=VALUE ...] [--threshold 0.05] [--csv OUT.csv] [--append] [--errors OUT.csv]

For each transponder and for all together:
  ok_fraction    = ok fixes / replies transmitted (truth.csv rows: one per ping and transponder)
  wrong_fraction = ok fixes whose direction is more than --threshold in direction cosine
                   (|(dcos_x, dcos_y)|) from the truth / ok fixes
The threshold separates a wrong integer cycle from noise: one cycle on one pair of the cross
moves its cosine by lambda/d (0.36 at 14 kHz, 0.26 at 19.5 kHz for d = 0.3 m), while the
noise is the Cramer-Rao sigma c / (2 pi f d sqrt(SNR)) per cosine (0.010 / 0.007 at 15 dB);
the `k_sigma_at_15db` column says how many of those sigmas the threshold is. The cycle
offsets of a wrong fix are round(dcos d f0 / c) per pair; `wrong_1` counts fixes at most one
cycle off on either pair, `wrong_2plus` the others.
Also written: the nominal SNR (truth.csv's expected_snr_db, median), the median snr_db the
front end reported on its detections (ok, ambiguous, low_snr rows), the status counts, the
largest cosine error of the ok fixes counted right, and, when the fixes file has a `tracked`
column, how many ok fixes were tracked.
"""
import argparse
import csv
import math
import os
import sys

from usbl_scoring import by_reply, centre_frequencies_hz, fmt, load_config, median, number, read_csv

FIELDS = [
    "label", "transponder", "replies", "ok", "ambiguous", "low_snr", "no_detection", "other",
    "ok_fraction", "wrong", "wrong_fraction", "wrong_1", "wrong_2plus", "ok_tracked",
    "snr_nominal_db", "snr_reported_median_db", "snr_reported_minus_nominal_db",
    "max_error_right_ok", "threshold_cos", "k_sigma_at_15db", "f0_hz", "spacing_m",
]


def cross_spacing_m(config):
    e = config["array"]["elements_m"]
    if len(e) != 4:
        raise SystemExit("cycle_score: the cycle offsets need the four-element cross")
    return math.hypot(e[0][0] - e[2][0], e[0][1] - e[2][1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--truth", required=True)
    ap.add_argument("--fixes", required=True)
    ap.add_argument("--config", required=True, help="system.yaml (array and replies)")
    ap.add_argument("--label", default="")
    ap.add_argument("--tag", action="append", default=[], metavar="NAME=VALUE",
                    help="a leading column NAME with VALUE on every summary row (repeatable)")
    ap.add_argument("--threshold", type=float, default=0.05, help="cosine distance counted as a wrong cycle")
    ap.add_argument("--csv", help="write (or with --append add) the summary rows here")
    ap.add_argument("--append", action="store_true")
    ap.add_argument("--errors", help="per-fix cosine errors of the ok fixes (CSV)")
    a = ap.parse_args()
    tags = []
    for t in a.tag:
        name, sep, value = t.partition("=")
        if not sep or not name:
            raise SystemExit(f"cycle_score: --tag wants NAME=VALUE, got {t!r}")
        tags.append((name, value))

    config = load_config(a.config)
    c_mps = float(config["sound_speed_mps"])
    d_m = cross_spacing_m(config)
    f0 = centre_frequencies_hz(config, "cycle_score")

    truth = by_reply(read_csv(a.truth), ping=int)
    fixes = read_csv(a.fixes)
    by_key = by_reply(fixes, ping=int)
    has_tracked = bool(fixes) and "tracked" in fixes[0]

    groups = sorted({k[1] for k in truth}) + ["all"]
    stats = {g: {"replies": 0, "ok": 0, "ambiguous": 0, "low_snr": 0, "no_detection": 0, "other": 0,
                 "wrong": 0, "wrong_1": 0, "wrong_2plus": 0, "ok_tracked": 0, "nominal": [],
                 "reported": [], "max_right": 0.0} for g in groups}
    error_rows = []
    for key, t in truth.items():
        tid = key[1]
        fix = by_key.get(key)
        status = fix["status"] if fix else "missing"
        for g in (tid, "all"):
            s = stats[g]
            s["replies"] += 1
            s["nominal"].append(number(t.get("expected_snr_db")))
            s[status if status in ("ok", "ambiguous", "low_snr", "no_detection") else "other"] += 1
            if status in ("ok", "ambiguous", "low_snr"):
                s["reported"].append(number(fix.get("snr_db")))
        if status != "ok":
            continue
        dx = number(fix["cos_x"]) - number(t["cos_x"])
        dy = number(fix["cos_y"]) - number(t["cos_y"])
        err = math.hypot(dx, dy)
        n13 = round(dx * d_m * f0[tid] / c_mps)
        n24 = round(dy * d_m * f0[tid] / c_mps)
        wrong = not (err <= a.threshold)
        tracked = has_tracked and fix.get("tracked", "").strip().lower() in ("1", "true", "yes")
        error_rows.append([key[0], tid, fmt(number(fix.get("snr_db"))), fmt(dx), fmt(dy), fmt(err), n13, n24,
                           int(wrong), int(tracked), t.get("slant_range_m", "")])
        for g in (tid, "all"):
            s = stats[g]
            s["ok_tracked"] += int(tracked)
            if wrong:
                s["wrong"] += 1
                s["wrong_1" if max(abs(n13), abs(n24)) <= 1 else "wrong_2plus"] += 1
            else:
                s["max_right"] = max(s["max_right"], err)

    f_lo = min(f0.values())
    sigma15 = c_mps / (2 * math.pi * f_lo * d_m * math.sqrt(10 ** 1.5))
    out_rows = []
    for g in groups:
        s = stats[g]
        nominal = median(s["nominal"])
        reported = median(s["reported"])
        f_g = f0.get(g, f_lo)
        sigma_g = c_mps / (2 * math.pi * f_g * d_m * math.sqrt(10 ** 1.5)) if g in f0 else sigma15
        out_rows.append({
            **dict(tags),
            "label": a.label, "transponder": g, "replies": s["replies"], "ok": s["ok"],
            "ambiguous": s["ambiguous"], "low_snr": s["low_snr"], "no_detection": s["no_detection"],
            "other": s["other"],
            "ok_fraction": fmt(s["ok"] / s["replies"] if s["replies"] else math.nan),
            "wrong": s["wrong"], "wrong_fraction": fmt(s["wrong"] / s["ok"] if s["ok"] else math.nan),
            "wrong_1": s["wrong_1"], "wrong_2plus": s["wrong_2plus"],
            "ok_tracked": s["ok_tracked"] if has_tracked else "",
            "snr_nominal_db": fmt(nominal, 4), "snr_reported_median_db": fmt(reported, 4),
            "snr_reported_minus_nominal_db": fmt(reported - nominal, 3),
            "max_error_right_ok": fmt(s["max_right"] if s["ok"] > s["wrong"] else math.nan, 3),
            "threshold_cos": fmt(a.threshold), "k_sigma_at_15db": fmt(a.threshold / sigma_g, 3),
            "f0_hz": fmt(f_g) if g in f0 else "", "spacing_m": fmt(d_m),
        })

    if a.csv:
        new = not (a.append and os.path.exists(a.csv) and os.path.getsize(a.csv) > 0)
        with open(a.csv, "w" if new else "a", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=[name for name, _ in tags] + FIELDS)
            if new:
                w.writeheader()
            w.writerows(out_rows)
    if a.errors:
        with open(a.errors, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(["ping", "transponder", "snr_db", "dcos_x", "dcos_y", "dcos", "cycles_13", "cycles_24",
                        "wrong", "tracked", "slant_range_m"])
            w.writerows(error_rows)
    for r in out_rows:
        print(f"{a.label or a.fixes}: {r['transponder']}: {r['ok']}/{r['replies']} ok "
              f"({r['ok_fraction']}), {r['wrong']} wrong ({r['wrong_fraction'] or '-'}; 1 cycle {r['wrong_1']}, "
              f"2+ {r['wrong_2plus']}), ambiguous {r['ambiguous']}, low_snr {r['low_snr']}, "
              f"no_detection {r['no_detection']}, other {r['other']}; SNR nominal {r['snr_nominal_db']} dB, "
              f"reported median {r['snr_reported_median_db']} dB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
