#!/usr/bin/env python3
"""Peer timing for benches/welch.rs: scipy.signal.csd (and H1, tfestimate-like
options) on the same 300,000-sample signal and options. Best of several runs.

Run: python3 benches/peers/scipy_csd.py [repeats]
"""
import platform
import sys
import time

import numpy as np
import scipy
from scipy import signal

N = 300_000
FS = 1000.0
REPEATS = int(sys.argv[1]) if len(sys.argv) > 1 else 20


def signals():
    # Same xorshift64 as benches/welch.rs.
    mask = (1 << 64) - 1
    s = 0x2545F4914F6CDD1D
    out = np.empty(N)
    for i in range(N):
        s ^= (s << 13) & mask
        s ^= s >> 7
        s ^= (s << 17) & mask
        out[i] = (s >> 11) / float(1 << 53) - 0.5
    y = signal.lfilter([0.1], [1.0, -0.9], out)
    return out, y


def best(fn):
    fn()  # warm-up
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), float(np.median(times))


def main():
    x, y = signals()
    hann = dict(fs=FS, window="hann", nperseg=4096)  # noverlap 2048, constant detrend
    L = int(np.floor(N / 4.5))
    tf = dict(fs=FS, window=signal.windows.hamming(L, sym=True), nperseg=L,
              noverlap=L // 2, nfft=max(256, int(2 ** np.ceil(np.log2(L)))), detrend=False)
    cases = {
        "csd_hann4096": lambda: signal.csd(x, y, **hann),
        "h1_hann4096 (csd/welch)": lambda: signal.csd(x, y, **hann)[1] / signal.welch(x, **hann)[1],
        "h1+coherence_hann4096 (csd, welch x2)": lambda: (
            signal.csd(x, y, **hann), signal.welch(x, **hann), signal.welch(y, **hann)),
        "tfestimate (csd/welch)": lambda: signal.csd(x, y, **tf)[1] / signal.welch(x, **tf)[1],
    }
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, python "
          f"{platform.python_version()}; N = {N}; best / median of {REPEATS}")
    for name, fn in cases.items():
        b, m = best(fn)
        print(f"{name:40s} best {b * 1e3:8.2f} ms  median {m * 1e3:8.2f} ms  "
              f"-> {N / b / 1e6:7.1f} Msamples/s (best)")


if __name__ == "__main__":
    main()
