#!/usr/bin/env python3
"""Scatter of the front end's median noise floor against the spacing of its noise samples.

    noise_floor_stride.py [--rate 192000] [--f-start 20000] [--f-end 24000] [--duration 0.004]
                          [--taper 0.2] [--window 0.187] [--trials 400] [--seed 1] [--steps 8 16 32 64]

White Gaussian noise through the analytic matched filter of a Tukey-windowed LFM reply (as
the front end's bank computes it); for each spacing (in samples) the median of |y|^2 at every
step-th lag of a window, over independent trials. Prints, per spacing, the samples in the
window, the relative sd of the median, and 1.44 / sqrt(N), the value for independent samples.
|y|^2 of noise stays correlated over about fs / B lags, so spacings below that cost little.
"""
import argparse

import numpy as np


def replica(rate, f_start, f_end, duration, taper):
    n = int(round(duration * rate))
    t = np.arange(n) / rate
    phase = 2 * np.pi * (f_start * t + 0.5 * (f_end - f_start) / duration * t * t)
    w = np.ones(n)
    r = int(round(0.5 * taper * n))
    if r > 0:
        rise = 0.5 * (1 - np.cos(np.pi * np.arange(r) / r))
        w[:r] = rise
        w[-r:] = rise[::-1]
    return w * np.exp(1j * phase)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rate", type=float, default=192000.0)
    ap.add_argument("--f-start", type=float, default=20000.0)
    ap.add_argument("--f-end", type=float, default=24000.0)
    ap.add_argument("--duration", type=float, default=0.004)
    ap.add_argument("--taper", type=float, default=0.2)
    ap.add_argument("--window", type=float, default=0.187, help="search window, s (140 m of range: 0.187)")
    ap.add_argument("--trials", type=int, default=400)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--steps", type=int, nargs="+", default=[8, 16, 32, 64])
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    h = replica(a.rate, a.f_start, a.f_end, a.duration, a.taper)
    n = int(round(a.window * a.rate))
    nfft = 1 << int(np.ceil(np.log2(n + len(h))))
    spectrum = np.conj(np.fft.fft(h, nfft))
    medians = {s: [] for s in a.steps}
    for _ in range(a.trials):
        x = np.fft.fft(rng.standard_normal(n + len(h)), nfft)
        x[nfft // 2:] = 0.0
        x *= 2.0  # analytic
        power = np.abs(np.fft.ifft(x * spectrum)[:n]) ** 2
        for s in a.steps:
            medians[s].append(np.median(power[::s]))
    print("step_samples  samples  rel_sd_median  iid_1.44/sqrt(N)")
    for s in a.steps:
        m = np.asarray(medians[s])
        count = len(range(0, n, s))
        print(f"{s:12d}  {count:7d}  {m.std() / m.mean():13.4f}  {1.44 / np.sqrt(count):16.4f}")


if __name__ == "__main__":
    main()
