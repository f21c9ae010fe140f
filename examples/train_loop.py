"""A training-style loop over a synthetic dataset: nlos.Dataset feeding mini-batches to a model.

Generates examples/dataset_small.json's 24 items with `nlos dataset` if the folder is missing
(a few seconds), then fits a per-pixel linear model from each wall point's normalised transient
(its time profile) to the ground-truth depth seen at that point, by mini-batch gradient descent.
With torch installed the batches come from a torch DataLoader over the same nlos.Dataset; without
it, from plain numpy. The loss falls as the model learns that depth is half the path length at
the profile's peak.

    PYTHONPATH=build/python python3 examples/train_loop.py [dataset_dir] [--nlos build/nlos] [--epochs N]
"""
import argparse
import os
import subprocess
import sys

import numpy as np

import nlos

HERE = os.path.dirname(os.path.abspath(__file__))


def ensure_dataset(directory, exe):
    if not os.path.exists(os.path.join(directory, "manifest.jsonl")):
        subprocess.run([exe, "dataset", os.path.join(HERE, "dataset_small.json"), "-o", directory, "-q"], check=True)
    return directory


def to_example(item):
    """Dataset transform: (per-pixel normalised time profiles (T, X, Y), depth (X, Y), mask (X, Y))."""
    H = item["H"].astype(np.float64)
    total = H.sum(axis=0)
    mask = (item["depth"] >= 0) & (total > 0)
    profiles = H / np.where(total > 0, total, 1.0)
    return profiles.astype(np.float32), item["depth"].astype(np.float32), mask


def batches(ds, batch_size, rng):
    """Mini-batches of stacked examples: torch's DataLoader when available, else numpy."""
    try:
        import torch.utils.data as tud
        loader = tud.DataLoader(ds, batch_size=batch_size, shuffle=True,
                                generator=__import__("torch").Generator().manual_seed(int(rng.integers(1 << 31))))
        for x, y, m in loader:
            yield x.numpy(), y.numpy(), m.numpy()
    except ImportError:
        order = rng.permutation(len(ds))
        for i in range(0, len(order), batch_size):
            items = [ds[j] for j in order[i:i + batch_size]]
            yield tuple(np.stack(a) for a in zip(*items))


def main():
    ap = argparse.ArgumentParser(description="training-style loop over an nlos dataset")
    ap.add_argument("directory", nargs="?", default=os.path.join("out", "dataset_small"))
    ap.add_argument("--nlos", default=os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
        os.path.abspath(nlos.__file__)))), "nlos"), help="the nlos executable (to generate the dataset)")
    ap.add_argument("--epochs", type=int, default=30)
    a = ap.parse_args()

    ds = nlos.Dataset(ensure_dataset(a.directory, a.nlos), transform=to_example)
    print(f"{ds}: families {sorted({r['family'] for r in ds.rows})}")
    T = ds[0][0].shape[0]
    rng = np.random.default_rng(0)
    w, b, lr = np.zeros(T), 0.0, 0.5
    for epoch in range(a.epochs):
        losses = []
        for x, y, m in batches(ds, 4, rng):
            p = x.transpose(0, 2, 3, 1)[m]          # (pixels, T): the profiles of the pixels that see something
            target = y[m]
            err = p @ w + b - target
            losses.append(float(np.mean(err ** 2)))
            w -= lr * 2 * p.T @ err / len(err)      # gradient step on the mean squared error
            b -= lr * 2 * err.mean()
        if epoch % 5 == 0 or epoch == a.epochs - 1:
            print(f"epoch {epoch:3d}: depth MSE {np.mean(losses):.5f} m^2")
    return 0


if __name__ == "__main__":
    sys.exit(main())
