#!/usr/bin/python3
"""Sampling bias of a bpsk code's matched-filter peak, for two chip shapes.

    chip_alias.py [--rate 96000] [--csv out.csv]

Models (docs/front-end.md, "Reply waveforms"): the code on a 24 kHz carrier at 4 kHz chips,
Tukey window 0.2, with either the library's chips (rectangular chips convolved with a
Gaussian, BT 0.5: usbl::dsp::kBpskBandwidthTime) or the cos^2 crossfade one chip
long; the 20-24 kHz 4 ms chirp for reference, and the Gaussian chips under a C-infinity
window (the Tukey ramps replaced by exp(-1/u) smooth steps of the same length) to show what
the window's own C1 ramps leave. The reply starts at t_i = 0.05 s + phase / rate. The peak of
|y| is found three ways (all noise-free, analytic input, peak - t_i in ns):
  A  the sampled replica against the continuous received reply at fractional lags
     (tests/dsp/test_waveforms.cpp); independent of the phase;
  B  the sampled received reply against the continuous replica at fractional lags
     (tools/waveform_doppler.cpp);
  C  the ideal (band-limited, sinc) interpolation of the integer-lag outputs y(m) (taken to
     baseband about the carrier), the only ones a sampled front end computes: the best any
     interpolator can do.
A and B read the reply or the replica between samples, which no sampled processing can;
they agree with C where the waveform has no energy at the sampling rate's offset from the
carrier. Also printed: energy outside f +- chip rate and f +- 1.5 chip rate, the width the
decimated bank keeps (all but 1e-5 of the replica's energy, 2048-point FFT), and the peak
power a quarter and half a chip from the peak (the replica_mismatch flatness, limit 0.8).
"""
import argparse
import csv

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import erf

F0_HZ, CHIP_HZ, TAPER = 24000.0, 4000.0, 0.2
BARKER13 = [1, 1, 1, 1, 1, -1, -1, 1, 1, -1, 1, -1, 1]


def m_sequence_31():
    # 1 + x^3 + x^5 from all ones, chip +1 for bit 0 (usbl::dsp::m_sequence, degree 5).
    a = [1] * 5
    while len(a) < 31:
        k = len(a) - 5
        a.append(a[k] ^ a[k + 3])
    return [-1 if b else 1 for b in a]


def tukey(t, duration):
    r = 0.5 * TAPER * duration
    w = np.ones_like(t)
    m = t < r
    w[m] = 0.5 * (1 - np.cos(np.pi * t[m] / r))
    e = duration - t
    m = e < r
    w[m] = 0.5 * (1 - np.cos(np.pi * e[m] / r))
    w[(t < 0) | (t >= duration)] = 0.0
    return w


def smooth_window(t, duration):
    r = 0.5 * TAPER * duration

    def step(u):
        u = np.clip(u, 0.0, 1.0)
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            p = np.where(u > 0, np.exp(-1 / np.maximum(u, 1e-300)), 0.0)
            q = np.where(u < 1, np.exp(-1 / np.maximum(1 - u, 1e-300)), 0.0)
        return p / (p + q)

    w = step(t / r) * step((duration - t) / r)
    w[(t < 0) | (t >= duration)] = 0.0
    return w


def code_cos2(t, chips):
    x = t * CHIP_HZ - 0.5
    k = np.floor(x).astype(int)
    c = np.cos(0.5 * np.pi * (x - k)) ** 2
    n = len(chips)
    return chips[np.clip(k, 0, n - 1)] * c + chips[np.clip(k + 1, 0, n - 1)] * (1 - c)


def code_gauss(t, chips, bt=0.5):
    sigma = np.sqrt(np.log(2)) / (2 * np.pi * bt)  # chips
    x = t * CHIP_HZ
    out = np.full_like(t, float(chips[0]))
    for k in range(1, len(chips)):
        if chips[k] != chips[k - 1]:
            out += (chips[k] - chips[k - 1]) * 0.5 * (1 + erf((x - k) / (np.sqrt(2) * sigma)))
    return out


def bpsk(chips, shape, window):
    chips = np.asarray(chips, float)
    duration = len(chips) / CHIP_HZ

    def s(t):
        t = np.asarray(t, float)
        return window(t, duration) * shape(t, chips) * np.exp(2j * np.pi * F0_HZ * t)

    return s, duration


def lfm():
    duration = 0.004

    def s(t):
        t = np.asarray(t, float)
        return tukey(t, duration) * np.exp(2j * np.pi * (20000 * t + 0.5 * 4000 / duration * t * t))

    return s, duration


def peak(function, guess):
    # Offsets from the guess keep the search's relative tolerance at picoseconds.
    r = minimize_scalar(lambda d: -abs(function(guess + d)), bounds=(-1, 1), method="bounded",
                        options={"xatol": 1e-9})
    return guess + r.x


def biases_ns(s, duration, rate, phase, centre_hz):
    t_i = 0.05 + phase / rate
    n = int(np.ceil(duration * rate - 1e-9))
    k = np.arange(n)
    replica = s(k / rate)
    guess = t_i * rate
    a = peak(lambda lag: np.sum(s((lag + k) / rate - t_i) * np.conj(replica)), guess)
    j = np.arange(int(np.floor(t_i * rate)) - 4, int(np.ceil((t_i + duration) * rate)) + 4)
    received = s(j / rate - t_i)
    b = peak(lambda lag: np.sum(received * np.conj(s((j - lag) / rate))), guess)
    m = np.arange(int(np.floor(guess)) - n - 2, int(np.floor(guess)) + n + 3)
    # Interpolated at baseband (about the carrier), so a carrier near rate / 4 does not wrap.
    y = np.array([np.sum(s((mm + k) / rate - t_i) * np.conj(replica)) for mm in m])
    y = y * np.exp(-2j * np.pi * centre_hz * m / rate)
    c = peak(lambda lag: np.sum(y * np.sinc(lag - m)), guess)
    return [1e9 * (v / rate - t_i) for v in (a, b, c)]


def spectrum_figures(s, duration, rate):
    fine = 2e6
    t = np.arange(0, duration, 1 / fine)
    x = s(t)
    spectrum = np.abs(np.fft.fft(x, 8 * len(x))) ** 2
    f = np.fft.fftfreq(8 * len(x), 1 / fine)
    total = spectrum.sum()
    out1 = spectrum[np.abs(f - F0_HZ) > CHIP_HZ].sum() / total
    out15 = spectrum[np.abs(f - F0_HZ) > 1.5 * CHIP_HZ].sum() / total
    n = int(np.ceil(duration * rate - 1e-9))
    replica = s(np.arange(n) / rate)
    nfft = 2048
    power = np.abs(np.fft.fft(replica, nfft)) ** 2
    total = power.sum()
    lo = hi = int(np.argmax(power))
    inside = power[lo]
    while total - inside > 1e-5 * total:
        if power[(lo - 1) % nfft] >= power[(hi + 1) % nfft]:
            lo -= 1
            inside += power[lo % nfft]
        else:
            hi += 1
            inside += power[hi % nfft]
    kept_hz = (hi - lo + 1) * rate / nfft
    k = np.arange(n)

    def flat(chips):
        y = lambda d: abs(np.sum(s(k / rate + d) * np.conj(replica)))  # noqa: E731
        return (y(chips / CHIP_HZ) / y(0.0)) ** 2

    return out1, out15, kept_hz, flat(0.25), flat(0.5)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rate", type=float, default=96000.0)
    parser.add_argument("--csv", default="")
    args = parser.parse_args()
    phases = [0.0, 0.25, 0.37, 0.5, 0.75]
    cases = [
        ("Barker 13, Gaussian chips (the library)", bpsk(BARKER13, code_gauss, tukey)),
        ("Barker 13, cos^2 crossfade (C1)", bpsk(BARKER13, code_cos2, tukey)),
        ("31 chips, Gaussian chips (the library)", bpsk(m_sequence_31(), code_gauss, tukey)),
        ("31 chips, cos^2 crossfade (C1)", bpsk(m_sequence_31(), code_cos2, tukey)),
        ("Barker 13, Gaussian chips, C-infinity window", bpsk(BARKER13, code_gauss, smooth_window)),
        ("lfm 20-24 kHz 4 ms (Tukey)", lfm()),
    ]
    rows = []
    print(f"rate {args.rate:.0f} Hz; peak - t_i (ns) at the sub-sample phases " + " / ".join(map(str, phases)))
    print("| reply | A (sampled replica) | B (sampled reply) | C (ideal interpolation) | energy outside f +- chip rate"
          " / +- 1.5 chip rate | bank keeps (Hz) | peak power at 1/4 / 1/2 chip |")
    print("|---|---|---|---|---|---|---|")
    for name, (s, duration) in cases:
        centre_hz = 22000.0 if name.startswith("lfm") else F0_HZ
        per_phase = [biases_ns(s, duration, args.rate, p, centre_hz) for p in phases]
        columns = [" / ".join(f"{row[i]:+.2f}" for row in per_phase) for i in range(3)]
        out1, out15, kept, q, h = spectrum_figures(s, duration, args.rate)
        code = not name.startswith("lfm")
        print(f"| {name} | {columns[0]} | {columns[1]} | {columns[2]} | "
              + (f"{out1:.1e} / {out15:.1e} | {kept:.0f} | {q:.3f} / {h:.3f} |" if code else f"- | {kept:.0f} | - |"))
        for p, row in zip(phases, per_phase):
            rows.append([name, args.rate, p] + row + [out1, out15, kept, q, h])
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["reply", "rate_hz", "phase", "bias_a_ns", "bias_b_ns", "bias_c_ns", "outside_chip_rate",
                        "outside_1_5_chip_rate", "bank_kept_hz", "power_quarter_chip", "power_half_chip"])
            w.writerows(rows)


if __name__ == "__main__":
    main()
