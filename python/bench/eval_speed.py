"""Python API speed: `Material.eval` on 10^6 numpy queries against the same loop timed from
Rust alone (`_native.Table.bench_eval`: the runtime's `Material::eval` over the same arrays
into the same outputs, no Python layer), in one run. Medians of 15 repetitions.

    RAYON_NUM_THREADS=1 python python/bench/eval_speed.py    # one thread both sides
    python python/bench/eval_speed.py                        # the rayon pool both sides
"""

import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import fiberlut
from fiberlut._arrays import F32, addr, ref

ROOT = Path(__file__).resolve().parents[2]
N = 1_000_000
REPS = 15


def main():
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "luts/default/dark_brown.flut"
    m = fiberlut.Table(path).material()
    rng = np.random.default_rng(1)
    ti = rng.uniform(-1.5, 1.5, N).astype(F32)
    to = rng.uniform(-1.5, 1.5, N).astype(F32)
    phi = rng.uniform(-np.pi, np.pi, N).astype(F32)
    sel = m._sel(None, None)
    py_t, rs_t = [], []
    for _ in range(REPS):
        t = time.perf_counter()
        e = m.eval(ti, to, phi)
        py_t.append(time.perf_counter() - t)
        lo, iso, tot = np.empty(12 * N, F32), np.empty(3 * N, F32), np.empty(3 * N, F32)
        rs_t.append(m._native.bench_eval(sel, N, ref(ti), ref(to), ref(phi), (addr(lo), addr(iso), addr(tot))))
        assert np.array_equal(tot.reshape(N, 3), e.total)
    p, r = statistics.median(py_t), statistics.median(rs_t)
    load = os.getloadavg()
    print(f"table {path.name}, {N} queries, threads {fiberlut._native.thread_count()}, load {load[0]:.2f}")
    print(f"python eval  median {p * 1e3:8.2f} ms  ({N / p / 1e6:6.2f} M eval/s)")
    print(f"rust loop    median {r * 1e3:8.2f} ms  ({N / r / 1e6:6.2f} M eval/s)")
    print(f"ratio python / rust: {p / r:.3f}")


if __name__ == "__main__":
    main()
