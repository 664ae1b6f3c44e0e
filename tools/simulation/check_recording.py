#!/usr/bin/env python3
"""Independent check of a `usbl simulate` output folder (standard library + PyYAML only).

For the first replies of truth.csv it correlates each channel of recording.wav with the
reply's analytic replica (written here from formats.md / dsp/replica.hpp, not from the C++
code) at the integer lags around the true arrival t_e of that element, and compares the
carrier phase at the peak, arg(y) - 2 pi f0 m / fs, with -2 pi f0 t_e (conventions.md).
With exact fractional delays the difference is noise of 1 / sqrt(2 SNR) rad per element
(SNR from truth.csv's expected_snr_db) plus the Doppler term common to all elements; the
difference between elements (what positioning uses) is noise only.

usage: check_recording.py DIR [ROWS]      exit status 1 when an element pair is off by > 5 sigma
"""
import cmath
import csv
import math
import struct
import sys
import wave

import yaml


def tukey(tau, duration, taper):
    if tau < 0 or tau >= duration:
        return 0.0
    ramp = 0.5 * taper * duration
    if ramp <= 0:
        return 1.0
    if tau < ramp:
        return 0.5 * (1 - math.cos(math.pi * tau / ramp))
    if duration - tau < ramp:
        return 0.5 * (1 - math.cos(math.pi * (duration - tau) / ramp))
    return 1.0


def replica(reply, fs):
    duration = reply["duration_s"]
    taper = reply.get("taper_fraction", 0.2)
    n = math.ceil(duration * fs - 1e-9)
    out = []
    for k in range(n):
        tau = k / fs
        if reply["type"] == "lfm":
            sweep = (reply["f_end_hz"] - reply["f_start_hz"]) / duration
            phase = 2 * math.pi * (reply["f_start_hz"] * tau + 0.5 * sweep * tau * tau)
        else:
            phase = 2 * math.pi * reply["f_hz"] * tau
        out.append(tukey(tau, duration, taper) * cmath.exp(1j * phase))
    return out


def centre_frequency(reply):
    return 0.5 * (reply["f_start_hz"] + reply["f_end_hz"]) if reply["type"] == "lfm" else reply["f_hz"]


def read_pcm(path):
    w = wave.open(str(path))
    width, channels, fs, frames = w.getsampwidth(), w.getnchannels(), w.getframerate(), w.getnframes()
    raw = w.readframes(frames)
    if width == 2:
        data = [v / 32768.0 for v in struct.unpack("<%dh" % (frames * channels), raw)]
    elif width == 3:
        data = [int.from_bytes(raw[i:i + 3], "little", signed=True) / 8388608.0 for i in range(0, len(raw), 3)]
    elif width == 4:
        data = [v / 2147483648.0 for v in struct.unpack("<%di" % (frames * channels), raw)]
    else:
        raise SystemExit("unsupported sample width %d" % width)
    return data, channels, fs


def main():
    folder = sys.argv[1]
    rows = int(sys.argv[2]) if len(sys.argv) > 2 else 8
    config = yaml.safe_load(open(folder + "/system.yaml"))
    replies = {t["id"]: t["reply"] for t in config["transponders"]}
    data, channels, fs = read_pcm(folder + "/recording.wav")
    truth = list(csv.DictReader(open(folder + "/truth.csv")))[:rows]
    worst = 0.0
    for row in truth:
        reply = replies[row["transponder"]]
        r = replica(reply, fs)
        f0 = centre_frequency(reply)
        sigma = 1.0 / math.sqrt(2.0 * 10 ** (float(row["expected_snr_db"]) / 10.0))
        errors = []
        for e in range(channels):
            t_e = float(row["t_rx_e%d_s" % (e + 1)])
            m0 = round(t_e * fs)
            best = None
            for m in range(m0 - 3, m0 + 4):
                y = sum(data[(m + k) * channels + e] * r[k].conjugate() for k in range(len(r)))
                if best is None or abs(y) > abs(best[1]):
                    best = (m, y)
            m, y = best
            errors.append(math.remainder(cmath.phase(y) - 2 * math.pi * f0 * m / fs + 2 * math.pi * f0 * t_e, 2 * math.pi))
        pair = max(abs(math.remainder(a - b, 2 * math.pi)) for a in errors for b in errors) / (math.sqrt(2) * sigma)
        worst = max(worst, pair)
        print("ping %s %s: phase error per element %s rad (sigma %.3f); worst pair %.1f sigma"
              % (row["ping"], row["transponder"], " ".join("%+.3f" % x for x in errors), sigma, pair))
    print("worst element-pair phase difference error: %.2f sigma" % worst)
    return 0 if worst < 5.0 else 1


if __name__ == "__main__":
    sys.exit(main())
