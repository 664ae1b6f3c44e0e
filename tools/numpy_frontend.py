#!/usr/bin/python3
"""A plain numpy/scipy front end, the kind a user writes, timed against `usbl process`.

    /usr/bin/python3 tools/numpy_frontend.py --usbl build/apps/usbl \
        --config REC/system.yaml --wav REC/recording.wav [--repeat 3]

Per ping and transponder: the search window of the C++ front end (from t_tx + turnaround
to the next ping's reply start, at most 2 max_range_m / c), every channel's samples of it
transformed with scipy.fft (one rfft-sized complex FFT per channel and window), multiplied
by the conjugate spectrum of the analytic (positive-frequency) LFM/CW replica, inverse
transformed (the analytic matched filter); the peak of the summed |y|^2, per channel a
parabolic sub-sample peak, phase and median noise floor. No cycle resolution: the cost is
in the transforms, which this does not skimp on or overdo.

Reads PCM WAV with scipy.io.wavfile (memory-mapped; not RF64). Runs `usbl process` on the
same files in the same run, alternating, and prints one JSON line with the best-of-N wall
and CPU times, their ratio, and how far the numpy arrivals are from the fixes of `usbl
process` (a check that it does the same job). Figures: docs/throughput.md.
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.fft
import scipy.io.wavfile
import yaml


def replica(reply, fs):
    """The analytic replica: complex baseband-free LFM or CW with a Tukey taper."""
    duration = float(reply["duration_s"])
    n = int(np.ceil(duration * fs))
    t = np.arange(n) / fs
    if reply["type"] == "lfm":
        f0, f1 = float(reply["f_start_hz"]), float(reply["f_end_hz"])
        phase = 2 * np.pi * (f0 * t + 0.5 * (f1 - f0) / duration * t * t)
    else:
        phase = 2 * np.pi * float(reply["f_hz"]) * t
    taper = float(reply.get("taper_fraction", 0.2))
    w = np.ones(n)
    ramp = 0.5 * taper * duration
    if ramp > 0:
        rise = t < ramp
        fall = t > duration - ramp
        w[rise] = 0.5 * (1 - np.cos(np.pi * t[rise] / ramp))
        w[fall] = 0.5 * (1 - np.cos(np.pi * (duration - t[fall]) / ramp))
    return w * np.exp(1j * phase)


def load(config_path):
    with open(config_path) as f:
        config = yaml.safe_load(f)
    folder = os.path.dirname(os.path.abspath(config_path))
    pings = config["pings"]
    if "times_csv" in pings:
        times = np.loadtxt(os.path.join(folder, pings["times_csv"]), delimiter=",", skiprows=1, ndmin=1)
    else:
        times = None
    return config, times


def numpy_front_end(config, ping_times, fs, x):
    """Returns per ping and transponder the arrival (s) at channel 0's peak."""
    c = float(config["sound_speed_mps"])
    max_range = config.get("processing", {}).get("max_range_m")
    frames = x.shape[0]
    if ping_times is None:
        p = config["pings"]
        ping_times = np.arange(float(p["first_s"]), frames / fs, float(p["interval_s"]))
    arrivals = {}
    for k, tr in enumerate(config["transponders"]):
        r = replica(tr["reply"], fs)
        turnaround = float(tr.get("turnaround_s", 0.0))
        for p, t_tx in enumerate(ping_times):
            start_s = t_tx + turnaround
            end_s = ping_times[p + 1] + turnaround if p + 1 < len(ping_times) else frames / fs
            if max_range is not None:
                end_s = min(end_s, start_s + 2 * float(max_range) / c)
            a = int(np.ceil(start_s * fs))
            b = min(int(np.ceil(end_s * fs)) + len(r), frames)
            if b - a <= len(r):
                continue
            seg = x[a:b].astype(np.float32) / 32768.0
            n = scipy.fft.next_fast_len(b - a + len(r))
            spectrum = scipy.fft.fft(seg, n, axis=0)
            spectrum[n // 2:] = 0.0  # analytic signal: positive frequencies only
            rs = np.conj(scipy.fft.fft(r, n))
            y = scipy.fft.ifft(spectrum * rs[:, None], axis=0)[: b - a - len(r)]
            power = np.abs(y) ** 2
            m = int(np.argmax(power.sum(axis=1)))
            noise = np.median(power, axis=0) / np.log(2)
            lo, hi = max(m - 1, 0), min(m + 2, power.shape[0])
            seg_pow = np.sqrt(power[lo:hi])
            peaks = []
            for ch in range(power.shape[1]):
                col = seg_pow[:, ch]
                offset = 0.0
                if len(col) == 3:
                    den = col[0] - 2 * col[1] + col[2]
                    offset = 0.5 * (col[0] - col[2]) / den if den < 0 else 0.0
                peaks.append((a + m + offset) / fs)
            _ = np.angle(y[m]), noise  # phases and SNRs: what a direction solve would use next
            arrivals[(p, tr["id"])] = peaks[0]
    return arrivals


def cpu_of_children():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--usbl", required=True)
    parser.add_argument("--config", required=True)
    parser.add_argument("--wav", required=True)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    config, ping_times = load(args.config)
    best = {"numpy_s": 1e300, "numpy_cpu_s": 1e300, "usbl_s": 1e300, "usbl_cpu_s": 1e300}
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "fixes.csv")
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            fs, x = scipy.io.wavfile.read(args.wav, mmap=True)
            arrivals = numpy_front_end(config, ping_times, float(fs), x)
            best["numpy_s"] = min(best["numpy_s"], time.perf_counter() - t0)
            best["numpy_cpu_s"] = min(best["numpy_cpu_s"], time.process_time() - c0)
            t0, c0 = time.perf_counter(), cpu_of_children()
            subprocess.run([args.usbl, "process", "--config", args.config, "--wav", args.wav, "--out", out, "--quiet"],
                           check=True)
            best["usbl_s"] = min(best["usbl_s"], time.perf_counter() - t0)
            best["usbl_cpu_s"] = min(best["usbl_cpu_s"], cpu_of_children() - c0)
        fixes = np.genfromtxt(out, delimiter=",", names=True, dtype=None, encoding="utf-8")
    # Channel 0's arrival against the acoustic-centre arrival of usbl: within the element
    # spread (0.15 m / c = 0.1 ms) when both found the same reply.
    diffs = [abs(arrivals[(int(f["ping"]), f["transponder"])] - float(f["t_rx_s"]))
             for f in fixes if f["status"] == "ok" and (int(f["ping"]), f["transponder"]) in arrivals]
    result = dict(best)
    result.update({
        "ratio_numpy_to_usbl": best["numpy_s"] / best["usbl_s"],
        "ratio_numpy_to_usbl_cpu": best["numpy_cpu_s"] / best["usbl_cpu_s"],
        "compared_fixes": len(diffs),
        "median_arrival_difference_s": float(np.median(diffs)) if diffs else None,
        "numpy": np.__version__, "scipy": scipy.__version__, "repeat": args.repeat,
    })
    print(json.dumps(result))


if __name__ == "__main__":
    sys.exit(main())
