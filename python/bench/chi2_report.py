"""Mitsuba's χ² test (ChiSquareTest, SphericalDomain, BSDFAdapter, default significance) on
the fiberlut plugin for every shipped table and on Mitsuba's own `hair` at its default
parameters, at the same incident directions (those of python/tests/test_mitsuba.py).
Prints one line per run: BSDF, direction, res, accepted, p-value.

    python python/bench/chi2_report.py [hair|fiberlut|all] [res ...]
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import conftest  # noqa: E402,F401  (DRJIT_LIBLLVM_PATH)
import mitsuba as mi  # noqa: E402

mi.set_variant("llvm_ad_rgb")
import fiberlut.mitsuba as fm  # noqa: E402
from test_mitsuba import DIRECTIONS, _chi2, _props  # noqa: E402

from conftest import TABLES  # noqa: E402


def main():
    which = sys.argv[1] if len(sys.argv) > 1 else "all"
    ress = [int(r) for r in sys.argv[2:]] or [101, 301]
    fm.register()
    runs = []
    if which in ("hair", "all"):
        runs.append(("hair (defaults)", {"type": "hair"}, "hair"))
    if which in ("fiberlut", "all"):
        runs += [(p.stem, _props(p), "fiberlut") for p in TABLES]
    for name, props, kind in runs:
        for k, wi in enumerate(DIRECTIONS):
            for res in ress:
                ok, t = _chi2(props, wi, res, kind)
                print(f"{name:18s} wi{k} ({wi[0]:+.3f},{wi[1]:+.3f},{wi[2]:+.3f}) res {res}: "
                      f"{'accepted' if ok else 'REJECTED'}  p = {t.p_value:.3g}", flush=True)


if __name__ == "__main__":
    main()
