#!/usr/bin/python3
"""Figures of tools/waveform_doppler's CSVs: HFM against LFM under Doppler.

    plot_doppler.py NOISE_FREE_CSV NOISE_CSV OUT_PNG
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    out = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            out.setdefault(r["waveform"], []).append({k: (v if k == "waveform" else float(v)) for k, v in r.items()})
    for v in out.values():
        v.sort(key=lambda r: r["speed_mps"])
    return out


def main():
    clean, noisy, png = rows(sys.argv[1]), rows(sys.argv[2]), sys.argv[3]
    sweeps = [w for w in clean if w.startswith(("lfm", "hfm"))]
    colours = {"20-24 kHz 4 ms": "C0", "20-24 kHz 40 ms": "C1", "18-30 kHz 40 ms": "C2", "10-30 kHz 40 ms": "C3"}
    fig, ax = plt.subplots(2, 2, figsize=(13, 9))

    def style(w):
        return dict(color=colours[w[4:]], ls="-" if w.startswith("hfm") else "--",
                    marker="o" if w.startswith("hfm") else "x", ms=4)

    a = ax[0][0]
    for w in sweeps:
        r = [x for x in clean[w] if x["speed_mps"] != 0.0]
        a.plot([x["speed_mps"] for x in r], [x["bias_from_centre_s"] / x["first_order_s"] for x in r], label=w,
               **style(w))
    a.set_ylim(0.0, 1.6)
    a.set_title("(a) raw shift referred to the reply's centre / ((v/c) T f_c / B)")
    a.set_xlabel("radial speed (m/s, + closing)")
    a.legend(fontsize=7, ncol=2)

    a = ax[0][1]
    for w in sweeps:
        r = clean[w]
        a.plot([x["speed_mps"] for x in r], [abs(x["residual_front_end_s"]) * 1e9 + 1e-2 for x in r],
               label=w + (" exact (1 - 1/eta)" if w.startswith("hfm") else " linear (eta - 1)"), **style(w))
        if w.startswith("lfm"):
            a.plot([x["speed_mps"] for x in r], [abs(x["residual_exact_s"]) * 1e9 + 1e-2 for x in r],
                   color=colours[w[4:]], ls=":", lw=1, label=w + " if (1 - 1/eta)")
    a.set_yscale("log")
    a.set_title("(b) |left after the front end's known-speed correction| (ns), noise-free")
    a.set_xlabel("radial speed (m/s, + closing)")
    a.legend(fontsize=6, ncol=2)

    a = ax[1][0]
    for w in sweeps:
        r = clean[w]
        a.plot([x["speed_mps"] for x in r], [x["peak_loss_db"] for x in r], label=w, **style(w))
    a.set_title("(c) matched-filter peak against at rest (dB)")
    a.set_xlabel("radial speed (m/s, + closing)")
    a.legend(fontsize=7, ncol=2)

    a = ax[1][1]
    for w in [w for w in noisy if w.startswith(("lfm", "hfm"))]:
        r = noisy[w]
        a.plot([x["speed_mps"] for x in r], [x["sd_s"] * 1e6 for x in r], label=w, **style(w))
    snr = next(iter(noisy.values()))[0]["snr_db"] if noisy else 0
    a.set_yscale("log")
    a.set_title(f"(d) timing standard deviation at {snr:.0f} dB after the matched filter (us)")
    a.set_xlabel("radial speed (m/s, closing)")
    a.legend(fontsize=7, ncol=2)
    for a in ax.flat:
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print("wrote", png)


if __name__ == "__main__":
    main()
