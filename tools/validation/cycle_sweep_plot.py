#!/usr/bin/env python3
"""Plot availability and wrong-cycle rate against SNR from cycle_snr_sweep.sh's sweep.csv.

    cycle_sweep_plot.py sweep.csv out.png [--transponders T1,T2,all] [--aids off,auto,tracker]

Top: ok fixes / replies transmitted. Bottom: wrong cycles / ok fixes, in percent; where no
ok fix was wrong the point is drawn at 0 with the one-sided 95 % upper bound 3/n_ok as an
error bar (the "rule of three"), so an empty count does not read as a measured zero.
One line per transponder (default: every one in the file, and `all`), cycle_aid and nav.
"""
import argparse
import csv
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--transponders", default="", help="comma-separated; default every group in the file")
    ap.add_argument("--aids", default="", help="comma-separated cycle_aid values; default every one in the file")
    ap.add_argument("--title", default="0.3 m cross, 4 kHz chirps (12-16, 17.5-21.5 kHz), surveyed transponders")
    a = ap.parse_args()
    with open(a.csv, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    wanted = set(a.transponders.split(",")) if a.transponders else {r["transponder"] for r in rows}
    aids = set(a.aids.split(",")) if a.aids else {r["cycle_aid"] for r in rows}
    series = defaultdict(list)
    for r in rows:
        if r["transponder"] in wanted and r["cycle_aid"] in aids:
            series[(r["transponder"], r["cycle_aid"], r["nav"])].append(r)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10.5, 7.0), sharex=True)
    all_wrong = []
    for (tid, aid, nav), rs in sorted(series.items()):
        rs.sort(key=lambda r: float(r["snr_set_db"]))
        x = [float(r["snr_set_db"]) for r in rs]
        ok = [100.0 * float(r["ok_fraction"]) for r in rs]
        name = "both" if tid == "all" else tid
        label = f"{name}, cycle_aid {aid}, {'with' if nav == 'yes' else 'without'} --nav"
        style = "-" if nav == "yes" else "--"
        face = None if nav == "yes" else "none"
        (line,) = ax1.plot(x, ok, style, marker="o" if nav == "yes" else "s", mfc=face, label=label)
        xs, wrong, upper = [], [], []
        for r in rs:
            n_ok = int(r["ok"])
            if n_ok == 0:
                continue
            xs.append(float(r["snr_set_db"]))
            n_wrong = int(r["wrong"])
            wrong.append(100.0 * n_wrong / n_ok)
            upper.append(100.0 * 3.0 / n_ok if n_wrong == 0 else 0.0)
        all_wrong += wrong
        if xs:
            ax2.errorbar(xs, wrong, yerr=[[0.0] * len(xs), upper], fmt=style, marker="o" if nav == "yes" else "s",
                         mfc=face, color=line.get_color(), capsize=3, label=label)
    ax1.set_ylabel("ok fixes / replies sent (%)")
    ax1.set_ylim(-2, 102)
    ax1.grid(True, alpha=0.3)
    # One legend, outside the data: with many series an inside legend hides the curves.
    ax1.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax1.set_title(a.title, fontsize=9)
    ax2.set_ylabel("wrong cycles / ok fixes (%)\n(bars: 95 % bound where 0 of n, clipped)")
    top = max([2.0] + [1.1 * w for w in all_wrong])
    ax2.set_ylim(-0.05 * top, top)
    ax2.set_xlabel("SNR after the matched filter, one element (E/N0, dB)")
    ax2.grid(True, alpha=0.3)
    ax2.axhline(0.5, color="grey", lw=0.8, ls=":")
    ax2.text(ax2.get_xlim()[0], 0.5, " 0.5 %", va="bottom", fontsize=7, color="grey")
    fig.tight_layout()
    fig.savefig(a.png, dpi=110)


if __name__ == "__main__":
    main()
