#!/usr/bin/env python3
"""Golden vectors for tests/dsp/test_matched_filter.cpp, computed independently of the
C++ code with NumPy in float64 by direct summation (no FFT).

Run from this folder:  /usr/bin/python3 generate_mf_golden.py
Writes mf_replica.txt (re im per line), mf_input.txt (one real sample per line) and
mf_output.txt (re im per line, lag m = 0 .. len(input) - len(replica)), where
    y(m) = sum_k x(m + k) * conj(r(k)).
Waveform (docs/front-end.md): LFM 8 -> 12 kHz, 4 ms, Tukey taper fraction 0.2, sampled
at 48 kHz; r(k) = w(k/fs) * exp(j*2*pi*(f0*t + 0.5*K*t^2)), t = k/fs, K = (f1 - f0)/T.
"""
import numpy as np

FS_HZ = 48000.0
F0_HZ, F1_HZ, T_S, TAPER = 8000.0, 12000.0, 0.004, 0.2
N_INPUT = 1500


def tukey(tau, duration, fraction):
    w = np.zeros_like(tau)
    inside = (tau >= 0) & (tau < duration)
    w[inside] = 1.0
    r = 0.5 * fraction * duration
    if r > 0:
        rise = inside & (tau < r)
        w[rise] = 0.5 * (1 - np.cos(np.pi * tau[rise] / r))
        fall = inside & (duration - tau < r)
        w[fall] = 0.5 * (1 - np.cos(np.pi * (duration - tau[fall]) / r))
    return w


def lfm(tau):
    k = (F1_HZ - F0_HZ) / T_S
    return tukey(tau, T_S, TAPER) * np.exp(2j * np.pi * (F0_HZ * tau + 0.5 * k * tau * tau))


n_replica = int(np.ceil(T_S * FS_HZ - 1e-9))
replica = lfm(np.arange(n_replica) / FS_HZ)
# Single precision is what the C++ bank holds; compute the reference from the rounded values.
replica = replica.astype(np.complex64).astype(np.complex128)

rng = np.random.default_rng(20261213)
t = np.arange(N_INPUT) / FS_HZ
delay_s = 517.37 / FS_HZ  # fractional delay: evaluated on the continuous waveform
x = 0.5 * np.real(lfm(t - delay_s)) + 0.05 * rng.standard_normal(N_INPUT)
x += 0.1 * np.sin(2 * np.pi * 3000.0 * t)  # out-of-band interferer
x = x.astype(np.float32).astype(np.float64)

n_out = N_INPUT - n_replica + 1
y = np.array([np.sum(x[m:m + n_replica] * np.conj(replica)) for m in range(n_out)])

np.savetxt("mf_replica.txt", np.column_stack([replica.real, replica.imag]), fmt="%.9e")
np.savetxt("mf_input.txt", x, fmt="%.9e")
np.savetxt("mf_output.txt", np.column_stack([y.real, y.imag]), fmt="%.12e")
print(f"replica {n_replica} samples, input {N_INPUT}, output {n_out} lags, peak at lag {np.argmax(np.abs(y))}")
