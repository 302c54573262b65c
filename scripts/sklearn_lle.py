#!/usr/bin/env python3
"""Reference LLE with scikit-learn, on points written by triseme (NPY, N x D).

Runs LocallyLinearEmbedding(method='standard', eigen_solver='arpack', n_neighbors=K,
n_components=D, reg=REG, random_state=SEED) and writes the embedding as NPY.
Prints one JSON line: seconds, versions, sha256 of the input file, output path.

Usage: sklearn_lle.py IN.npy OUT.npy [--neighbors 6] [--dim 6] [--reg 1e-3] [--seed 0]
       [--float32] [--meta META.json]
"""
import argparse
import hashlib
import json
import platform
import sys
import time

import numpy as np
import scipy
import sklearn
from sklearn.manifold import LocallyLinearEmbedding


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--neighbors", type=int, default=6)
    ap.add_argument("--dim", type=int, default=6)
    ap.add_argument("--reg", type=float, default=1e-3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--float32", action="store_true", help="store the embedding as float32")
    ap.add_argument("--meta", help="also write the JSON record to this file")
    a = ap.parse_args()

    with open(a.input, "rb") as f:
        raw = f.read()
    digest = hashlib.sha256(raw).hexdigest()
    x = np.load(a.input).astype(np.float64)

    lle = LocallyLinearEmbedding(
        method="standard",
        eigen_solver="arpack",
        n_neighbors=a.neighbors,
        n_components=a.dim,
        reg=a.reg,
        random_state=a.seed,
    )
    t0 = time.perf_counter()
    y = lle.fit_transform(x)
    seconds = time.perf_counter() - t0
    np.save(a.output, y.astype(np.float32) if a.float32 else y)
    rec = {
        "seconds": seconds,
        "n": int(x.shape[0]),
        "dim_in": int(x.shape[1]),
        "neighbors": a.neighbors,
        "dim": a.dim,
        "reg": a.reg,
        "seed": a.seed,
        "reconstruction_error": float(lle.reconstruction_error_),
        "input_sha256": digest,
        "output": a.output,
        "sklearn": sklearn.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "python": platform.python_version(),
        "command": " ".join(["scripts/sklearn_lle.py"] + sys.argv[1:]),
    }
    line = json.dumps(rec, sort_keys=True)
    if a.meta:
        with open(a.meta, "w") as f:
            f.write(line + "\n")
    print(line)


if __name__ == "__main__":
    main()
