#!/usr/bin/env python3
"""Crude GRID lip vectors for an early LLE check (NOT the project's pipeline).

Loads the GRID s1 landmark NPYs, scales to pixels (x*360, y*288, z*360), drops NaN frames,
aligns every frame by a similarity Procrustes fit of the 19 stable landmarks onto their
generalised-Procrustes mean (3 passes), takes the 9 lip points of the data README
(61, 291, 37, 267, 84, 314, 13, 14, 17) as 27-D vectors and reduces them to 8-D by PCA on all
frames. Writes the N x 8 float64 NPY. The real chain (triseme-registration -> triseme-pca) will
replace this; the lead hands its output to the agreement test (tests/it/cases.rs).

Usage: lle_grid_probe.py GRID_DIR OUT.npy
"""
import glob
import os
import sys

import numpy as np

STABLE = [151, 9, 8, 108, 337, 69, 299, 168, 6, 197, 195, 193, 417, 122, 351, 33, 133, 362, 263]
LIPS = [61, 291, 37, 267, 84, 314, 13, 14, 17]


def similarity(src, dst):
    """Rotation R, scale s, translation t with s R src + t ~ dst (rows are points)."""
    ms, md = src.mean(0), dst.mean(0)
    a, b = src - ms, dst - md
    u, sig, vt = np.linalg.svd(b.T @ a)
    d = np.sign(np.linalg.det(u @ vt))
    fix = np.diag([1.0, 1.0, d])
    r = u @ fix @ vt
    s = (sig * np.diag(fix)).sum() / (a ** 2).sum()
    return r, s, md - s * r @ ms


def main():
    grid, out = sys.argv[1], sys.argv[2]
    frames = []
    for f in sorted(glob.glob(os.path.join(grid, "utterances", "*.npy"))):
        x = np.load(f).astype(np.float64) * np.array([360.0, 288.0, 360.0])
        frames.append(x[~np.isnan(x).any(axis=(1, 2))])
    x = np.concatenate(frames)
    ref = x[0, STABLE]
    for _ in range(3):
        aligned = np.empty_like(x)
        for i in range(len(x)):
            r, s, t = similarity(x[i, STABLE], ref)
            aligned[i] = s * x[i] @ r.T + t
        ref = aligned[:, STABLE].mean(0)
    lips = aligned[:, LIPS].reshape(len(x), -1)
    lips -= lips.mean(0)
    u, s, vt = np.linalg.svd(lips, full_matrices=False)
    v8 = lips @ vt[:8].T
    var = s ** 2 / (s ** 2).sum()
    np.save(out, v8)
    print(f"{len(x)} frames, explained variance of 8 PCs {var[:8].sum():.4f}: {np.round(var[:8], 4)}")


if __name__ == "__main__":
    main()
