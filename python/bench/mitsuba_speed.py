"""Speed inside Mitsuba 3 (llvm_ad_rgb): BSDF evaluations per second of the fiberlut plugin
against Mitsuba's own `hair`, the same 10^6 (ωi, ωo) pairs, in one run. Each timing is a
full `bsdf.eval` plus `dr.eval` of its result (for `hair`: the JIT kernel, after a warm-up
call compiled and cached it; for the plugin: the hand-over to the native library and back).
Medians of 9 repetitions.

    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so python python/bench/mitsuba_speed.py
"""

import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("DRJIT_LIBLLVM_PATH", "/usr/lib/x86_64-linux-gnu/libLLVM-19.so")
import drjit as dr  # noqa: E402
import mitsuba as mi  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
N = 1_000_000
REPS = 9


def main():
    mi.set_variant("llvm_ad_rgb")
    import fiberlut.mitsuba as fm

    fm.register()
    table = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "luts/default/dark_brown.flut"
    rng = np.random.default_rng(3)

    def dirs():
        v = rng.normal(size=(N, 3))
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        v = v.astype(np.float32)
        return mi.Vector3f(mi.Float(v[:, 0].copy()), mi.Float(v[:, 1].copy()), mi.Float(v[:, 2].copy()))

    wi, wo = dirs(), dirs()
    dr.eval(wi, wo)
    si = dr.zeros(mi.SurfaceInteraction3f, N)
    si.wi = wi
    ctx = mi.BSDFContext()
    bsdfs = {
        "fiberlut": mi.load_dict({"type": "fiberlut", "filename": str(table)}),
        "hair": mi.load_dict({"type": "hair", "eumelanin": 1.3, "pheomelanin": 0.2}),
    }
    res = {}
    for name, b in bsdfs.items():
        dr.eval(b.eval(ctx, si, wo))  # warm-up: compiles and caches the kernel
        ts = []
        for _ in range(REPS):
            t = time.perf_counter()
            v = b.eval(ctx, si, wo)
            dr.eval(v)
            dr.sync_thread()
            ts.append(time.perf_counter() - t)
        res[name] = statistics.median(ts)
    load = os.getloadavg()
    print(f"llvm_ad_rgb, {N} evaluations, table {table.name}, load {load[0]:.2f}, threads {dr.thread_count()}")
    for k, t in res.items():
        print(f"{k:9s} median {t * 1e3:8.2f} ms  {N / t / 1e6:7.2f} M eval/s")
    print(f"speed-up fiberlut / hair: {res['hair'] / res['fiberlut']:.2f}x")


if __name__ == "__main__":
    main()
