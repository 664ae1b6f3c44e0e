#!/usr/bin/env python3
"""Writes the two reply templates of the `file` validation run: what a hydrophone at 1 m
might record of each transponder's reply -- an up-chirp with a 0.2 Tukey rise and fall, a
slow amplitude ripple (transducer response) and a small phase distortion -- at 96 kHz,
24-bit PCM, mono. Usage: /usr/bin/python3 make_templates.py OUT_DIR"""
import math
import struct
import sys
import wave

RATE = 96000
DURATION = 0.005


def tukey(t, T, a=0.2):
    r = 0.5 * a * T
    if t < r:
        return 0.5 * (1 - math.cos(math.pi * t / r))
    if T - t < r:
        return 0.5 * (1 - math.cos(math.pi * (T - t) / r))
    return 1.0


def write(path, f_start, f_end):
    n = int(DURATION * RATE)
    k_sweep = (f_end - f_start) / DURATION
    frames = bytearray()
    for i in range(n):
        t = i / RATE
        phase = 2 * math.pi * (f_start * t + 0.5 * k_sweep * t * t) + 0.3 * math.sin(2 * math.pi * 450 * t)
        v = 0.7 * tukey(t, DURATION) * (1 + 0.2 * math.sin(2 * math.pi * 300 * t)) * math.cos(phase)
        q = max(-(1 << 23), min((1 << 23) - 1, round(v * (1 << 23))))
        frames += struct.pack("<i", q)[:3]
    with wave.open(path, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(3)
        w.setframerate(RATE)
        w.writeframes(bytes(frames))


out = sys.argv[1] if len(sys.argv) > 1 else "."
write(out + "/t1_template.wav", 12000, 16000)
write(out + "/t2_template.wav", 17500, 21500)
