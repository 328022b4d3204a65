#!/usr/bin/env python3
"""numpy/scipy baseline of the tlo2m-matching correlation, for the speed comparison.

The same work as `cargo bench -p tlo2m-matching` (`match_prepared`, `match_maps`): 15-channel
128 x 128 maps, 36 rotations of the reference (scipy.ndimage.rotate, bilinear, zero outside),
per rotation the frequency-domain sum over channels of rfft2(ref_rot) * conj(rfft2(query)) and
one irfft2, then the arg-max. Channels that are empty in either map are skipped, like the Rust
matcher. No refinement (compare with `match_prepared_no_refinement`).

    python3 crates/matching/bench/numpy_match.py
"""
import time

import numpy as np
import scipy
from scipy import ndimage

SIZE = 128
CHANNELS = 15
ROTATIONS = 36
REPEATS = 20


def make_map(rng, classes):
    planes = np.zeros((CHANNELS, SIZE, SIZE), np.float32)
    c = SIZE / 2.0
    yy, xx = np.mgrid[0:SIZE, 0:SIZE]
    disc = np.hypot(xx + 0.5 - c, yy + 0.5 - c) < 0.44 * SIZE
    occ = np.where(rng.random((SIZE, SIZE)) < 0.15, 2.0, -0.7)
    planes[0] = np.where(disc, occ, 0.0)
    for ch in range(1, 1 + classes):
        for _ in range(3):
            bx, bz = rng.integers(0, SIZE - 8, 2)
            planes[ch, bz:bz + 8, bx:bx + 8] = rng.uniform(0.5, 3.0, (8, 8))
    return planes


def active(m):
    return [c for c in range(CHANNELS) if np.any(m[c] != 0)]


def prepare(ref, channels):
    """Spectra of the rotation stack: [rotation][channel] -> complex64 (SIZE, SIZE//2+1)."""
    stack = np.empty((ROTATIONS, len(channels), SIZE, SIZE // 2 + 1), np.complex64)
    for k in range(ROTATIONS):
        deg = 360.0 * k / ROTATIONS
        for i, c in enumerate(channels):
            rot = ndimage.rotate(ref[c], deg, reshape=False, order=1, mode="constant", cval=0.0)
            stack[k, i] = np.fft.rfft2(rot)
    return stack


def match_prepared(query, stack, channels):
    q = np.fft.rfft2(query[channels]).conj()
    best = (-np.inf, 0, 0)
    for k in range(ROTATIONS):
        acc = np.einsum("cij,cij->ij", stack[k], q)
        corr = np.fft.irfft2(acc, s=(SIZE, SIZE))
        i = int(np.argmax(corr))
        if corr.flat[i] > best[0]:
            best = (float(corr.flat[i]), k, i)
    return best


def timeit(fn):
    fn()
    t = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return np.median(t) * 1e3, np.min(t) * 1e3


def main():
    print(f"numpy {np.__version__}, scipy {scipy.__version__}, {SIZE}x{SIZE}, {CHANNELS} channels, {ROTATIONS} rotations")
    for classes in (4, 14):
        rng = np.random.default_rng(2024)
        a, b = make_map(rng, classes), make_map(rng, classes)
        ch = [c for c in active(a) if c in active(b)]
        stack = prepare(a, ch)
        med, lo = timeit(lambda: match_prepared(b, stack, ch))
        print(f"classes {classes:2} ({len(ch)} channels): match_prepared median {med:8.2f} ms (min {lo:.2f})")
        med, lo = timeit(lambda: match_prepared(b, prepare(a, ch), ch))
        print(f"classes {classes:2} ({len(ch)} channels): match_maps     median {med:8.2f} ms (min {lo:.2f})")


if __name__ == "__main__":
    main()
