#!/usr/bin/env python3
"""Monte Carlo of u_z's stated sigma for a planar cross near its plane.

    /usr/bin/python3 tools/validation/near_plane_sigma_mc.py [--draws 100000]

Draws the cross's cosines (0.3 m, 22 kHz, per-cosine sigma 1 / (sqrt(SNR) k d)) around a
direction e deg below the plane, forms u_z = sqrt(1 - |u_xy|^2) as the front end does (0 past
the unit circle), and prints, per SNR and e, the fraction of draws with |u_z - truth| within 2
of the stated sigma: `new` the interval rule of CycleResolver (half the larger step from u_z
to the ends of the u_z interval that |u_xy| +- 2 sigma_r maps to; draws up to 3 radial sigmas
past the circle kept), `old` the linearisation with |u_z| held 0.05 from the plane (draws past
the circle were degenerate_geometry then, so left out).
"""
import argparse

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--draws", type=int, default=100000)
    a = ap.parse_args()
    rng = np.random.default_rng(3)
    k = 2 * np.pi * 22000 / 1500
    print("SNR dB | e deg: new / old")
    for snr_db in (15, 20, 27, 35):
        sigma_r = 1 / (np.sqrt(10 ** (snr_db / 10)) * k * 0.3)
        cells = []
        for e_deg in (0, 0.5, 1.5, 3, 6, 10, 14, 20, 40, 60):
            e = np.radians(e_deg)
            truth_z = np.sin(e)
            xy = np.array([np.cos(e) * 0.866, np.cos(e) * 0.5]) + sigma_r * rng.standard_normal((a.draws, 2))
            r = np.hypot(xy[:, 0], xy[:, 1])
            rho = np.minimum(r, 1)
            z = np.sqrt(np.clip(1 - r ** 2, 0, None))
            z_high = np.sqrt(1 - np.clip(rho - 2 * sigma_r, 0, None) ** 2)
            z_low = np.sqrt(np.clip(1 - (rho + 2 * sigma_r) ** 2, 0, None))
            new = np.maximum(z_high - z, z - z_low) / 2
            old = rho * sigma_r / np.maximum(z, 0.05)
            err = np.abs(z - truth_z)
            kept_new = r <= 1 + 3 * sigma_r
            kept_old = r <= 1
            cells.append(f"{e_deg}: {(err <= 2 * new)[kept_new].mean():.3f} / {(err <= 2 * old)[kept_old].mean():.3f}")
        print(f"{snr_db} | " + "; ".join(cells))


if __name__ == "__main__":
    main()
