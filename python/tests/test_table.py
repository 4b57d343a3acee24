"""Tables: loading, metadata, eval/pdf/albedo/sample on arrays, world forms, errors, and
round trips against `fiberlut eval --lut ... --json`."""

import os
import shutil

import numpy as np
import pytest

import fiberlut
from conftest import LUTS, TABLES

BLONDE = LUTS / "blonde.flut"
TEXTURED = LUTS / "brown_textured.flut"
F = np.float32


def test_shipped_tables_open_and_describe_themselves():
    assert len(TABLES) >= 6
    for p in TABLES:
        t = fiberlut.Table(p)
        assert t.file_len == os.path.getsize(p)
        assert t.metadata["provenance"]["baker"].startswith("fiberlut-bake")
        for m in t.materials:
            assert set(m.lobes) <= set(fiberlut.LOBES) and m.lobes
            assert m.representation in ("lobe", "dense")
            assert m.table_bytes > 0
            assert t[m.name] is m
    tex = fiberlut.open(TEXTURED).material()
    assert "beta" in tex.axes
    lo, hi, nodes = tex.axes["beta"]
    assert lo == pytest.approx(0.05) and hi == pytest.approx(0.3) and nodes == 4


def test_eval_broadcasts_and_matches_elementwise(rng):
    m = fiberlut.Table(BLONDE).material()
    ti = rng.uniform(-1.5, 1.5, (5, 1)).astype(F)
    to = rng.uniform(-1.5, 1.5, (1, 7)).astype(F)
    e = m.eval(ti, to, F(0.4))
    assert e.total.shape == (5, 7, 3) and e.total.dtype == np.float32
    assert set(e.lobes) == set(m.lobes)
    for i in range(5):
        for j in range(7):
            one = m.eval(float(ti[i, 0]), float(to[0, j]), 0.4)
            assert one.total.shape == (3,)
            np.testing.assert_array_equal(one.total, e.total[i, j])
    s = sum(e.lobes.values()) + e.isotropic
    np.testing.assert_allclose(s, e.total, rtol=1e-6, atol=1e-7)
    only = m.eval(ti, to, F(0.4), lobes=["r"])
    assert list(only.lobes) == ["r"]


def test_eval_round_trips_with_cli_json(cli):
    cases = [(BLONDE, {}), (LUTS / "mc_medium_brown.flut", {}), (TEXTURED, {"beta": 0.17})]
    pts = [(30.0, -20.0, 40.0), (-60.0, 55.0, 170.0), (0.0, 0.0, 0.0), (85.0, -85.0, -90.0)]
    for path, params in cases:
        m = fiberlut.Table(path).material()
        for ti, to, phi in pts:
            extra = [a for k, v in params.items() for a in ("--param", f"{k}={v}")]
            j = cli.json("eval", "--lut", path, *extra, "--theta-i", ti, "--theta-o", to, "--phi", phi)
            # The CLI converts degrees to radians in f64 and then to f32, as here.
            e = m.eval(*(F(np.radians(x)) for x in (ti, to, phi)), params=params)
            np.testing.assert_allclose(e.total, j["total"], rtol=2e-6, atol=1e-30)
            for name, lobe in j["lobes"].items():
                np.testing.assert_allclose(e.lobes[name], lobe["value"], rtol=2e-6, atol=1e-30)


def test_pdf_is_mean_s_over_mean_albedo(rng):
    for path in TABLES:
        m = fiberlut.Table(path).material()
        params = {k: (lo + hi) / 2 for k, (lo, hi, _) in m.axes.items()}
        ti = rng.uniform(-1.5, 1.5, 200).astype(F)
        to = rng.uniform(-1.5, 1.5, 200).astype(F)
        phi = rng.uniform(-3.1, 3.1, 200).astype(F)
        p = m.pdf(ti, to, phi, params=params)
        s = m.eval(ti, to, phi, params=params).total.mean(axis=-1)
        a = m.albedo(ti, params=params).total.mean(axis=-1)
        np.testing.assert_allclose(p * a, s, rtol=1e-4, atol=1e-12)


def test_albedo_and_lod():
    m = fiberlut.Table(BLONDE).material()
    ti = np.linspace(-1.5, 1.5, 11, dtype=F)
    full = m.albedo(ti)
    np.testing.assert_allclose(sum(full.lobes.values()), full.total, rtol=1e-6)
    assert np.all(full.isotropic == 0)
    lod = fiberlut.Lod(keep=("r",))
    part = m.albedo(ti, lod=lod)
    np.testing.assert_allclose(part.total, full.total, rtol=1e-6)
    np.testing.assert_allclose(part.isotropic, full.total - full.lobes["r"], rtol=1e-5, atol=1e-7)
    # The LOD keeps ∫ S dωo: a residual-only table still integrates to the albedo.
    blurred = m.eval(F(0.3), F(-0.2), F(0.5), lod=fiberlut.Lod(blur=0.2))
    assert np.all(np.isfinite(blurred.total))


def test_sample_consistency(rng):
    for path in TABLES:
        m = fiberlut.Table(path).material()
        params = {k: lo for k, (lo, hi, _) in m.axes.items()}
        n = 2000
        ti = rng.uniform(-1.5, 1.5, n).astype(F)
        u = rng.random((n, 3), dtype=F)
        s = m.sample(ti, u, params=params)
        ok = s.lobe != -2
        assert ok.all()
        np.testing.assert_allclose(s.weight * s.pdf[:, None], s.value, rtol=1e-5, atol=1e-12)
        np.testing.assert_allclose(m.pdf(ti, s.theta_o, s.phi, params=params), s.pdf, rtol=1e-4)
        a = m.albedo(ti, params=params).total.mean(axis=-1)
        np.testing.assert_allclose(s.weight.mean(axis=-1), a, rtol=1e-4)
        stored = [fiberlut.LOBES.index(x) for x in m.lobes]
        assert set(np.unique(s.lobe)) <= set(stored)
        assert np.all(np.abs(s.theta_o) <= np.pi / 2 + 1e-6) and np.all(np.abs(s.phi) <= np.pi + 1e-6)


def test_widened_tables_give_identical_results(rng):
    n = 3000
    ti = rng.uniform(-1.5, 1.5, n).astype(F)
    to = rng.uniform(-1.5, 1.5, n).astype(F)
    phi = rng.uniform(-3.1, 3.1, n).astype(F)
    u = rng.random((n, 3), dtype=F)
    for path in TABLES:
        plain, wide = fiberlut.Table(path), fiberlut.Table(path, widen=True)
        assert plain.widened_bytes == 0
        lobe_form = [m for m in wide.materials if m.representation == "lobe"]
        assert (wide.widened_bytes > 0) == bool(lobe_form)
        for a, b in zip(plain.materials, wide.materials):
            params = {k: 0.5 * (lo + hi) for k, (lo, hi, _) in a.axes.items()}
            ea, eb = a.eval(ti, to, phi, params=params), b.eval(ti, to, phi, params=params)
            np.testing.assert_array_equal(ea.total, eb.total)
            for lobe in ea.lobes:
                np.testing.assert_array_equal(ea.lobes[lobe], eb.lobes[lobe])
            np.testing.assert_array_equal(a.pdf(ti, to, phi, params=params), b.pdf(ti, to, phi, params=params))
            sa, sb = a.sample(ti, u, params=params), b.sample(ti, u, params=params)
            for field in ("theta_o", "phi", "pdf", "value", "weight", "lobe"):
                np.testing.assert_array_equal(getattr(sa, field), getattr(sb, field))
    assert fiberlut.open(BLONDE, widen=True).widened_bytes == 64 * 65 * 80


def _world(ti, to, phi):
    """Vectors for the angles with tangent u = +z and ωi's normal-plane part along +x."""
    wi = np.stack([np.cos(ti), np.zeros_like(ti), np.sin(ti)], -1)
    wo = np.stack([np.cos(to) * np.cos(phi), np.cos(to) * np.sin(phi), np.sin(to)], -1)
    u = np.broadcast_to(np.array([0, 0, 1], F), wi.shape)
    return u.astype(F), wi.astype(F), wo.astype(F)


def test_world_forms_match_angle_forms(rng):
    m = fiberlut.Table(BLONDE).material()
    n = 500
    ti = rng.uniform(-1.4, 1.4, n).astype(F)
    to = rng.uniform(-1.4, 1.4, n).astype(F)
    phi = rng.uniform(-3.0, 3.0, n).astype(F)
    u, wi, wo = _world(ti, to, phi)
    ew = m.eval_world(u, 3 * wi, wo)
    ea = m.eval(ti, to, phi)
    np.testing.assert_allclose(ew.total, ea.total, rtol=2e-3, atol=1e-6)
    np.testing.assert_allclose(m.pdf_world(u, wi, wo), m.pdf(ti, to, phi), rtol=2e-3, atol=1e-6)
    rnd = rng.random((n, 3), dtype=F)
    sw = m.sample_world(u, wi, rnd)
    sa = m.sample(ti, rnd)
    np.testing.assert_allclose(np.linalg.norm(sw.wo, axis=-1), 1.0, rtol=1e-5)
    np.testing.assert_allclose(np.arcsin(np.clip(sw.wo[:, 2], -1, 1)), sa.theta_o, atol=2e-3)
    # The world form's θi differs from ti in the last bits; a sample drawn from a mixture
    # component of small weight moves with θi by several 1e-4 rad (its rescaled u₀ follows
    # the weight), so the pdfs at the two directions are not comparable to 1e-3. What does not
    # move: the mean-channel weight, which is the interpolated albedo Ā(θi) for every sample
    # of a lobe-form table, and value = weight · pdf.
    np.testing.assert_allclose(sw.weight.mean(axis=-1), sa.weight.mean(axis=-1), rtol=1e-4)
    np.testing.assert_allclose(sw.weight * sw.pdf[:, None], sw.value, rtol=1e-5, atol=1e-12)
    np.testing.assert_array_equal(sw.lobe, sa.lobe)


def test_gil_released_threads_agree(rng):
    """Concurrent calls from Python threads give the same results as one call."""
    import threading

    m = fiberlut.Table(BLONDE).material()
    ti = rng.uniform(-1.5, 1.5, 50000).astype(F)
    ref = m.eval(ti, -ti, F(1.0)).total
    out = [None] * 4

    def work(k):
        out[k] = m.eval(ti, -ti, F(1.0)).total

    th = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in th:
        t.start()
    for t in th:
        t.join()
    for o in out:
        np.testing.assert_array_equal(o, ref)


# ----------------------------------------------------------------------------- errors


def test_missing_file_is_oserror(tmp_path):
    with pytest.raises(OSError, match="cannot read table"):
        fiberlut.Table(tmp_path / "nope.flut")


def test_corrupted_file_is_loaderror(tmp_path, cli):
    bad = tmp_path / "bad.flut"
    data = bytearray(BLONDE.read_bytes())
    data[len(data) // 2] ^= 0x40
    bad.write_bytes(bytes(data))
    with pytest.raises(fiberlut.LoadError, match="is not a valid fiberlut table") as e:
        fiberlut.Table(bad)
    assert isinstance(e.value, ValueError)
    r = cli("inspect", bad, check=False)
    assert r.returncode != 0 and str(e.value) in r.stderr
    short = tmp_path / "short.flut"
    short.write_bytes(BLONDE.read_bytes()[:20])
    with pytest.raises(fiberlut.LoadError, match="too short"):
        fiberlut.Table(short)
    notflut = tmp_path / "x.flut"
    shutil.copy(LUTS / "blonde.exr", notflut)
    with pytest.raises(fiberlut.LoadError, match="bad magic"):
        fiberlut.Table(notflut)


def test_wrong_dtype_and_shape():
    m = fiberlut.Table(BLONDE).material()
    with pytest.raises(ValueError, match="float32"):
        m.eval(np.zeros(3), F(0), F(0))
    with pytest.raises(ValueError, match="float32"):
        m.pdf(np.zeros(3, np.int32), F(0), F(0))
    with pytest.raises(ValueError, match="do not broadcast"):
        m.eval(np.zeros(3, F), np.zeros(4, F), F(0))
    with pytest.raises(ValueError, match=r"expected shape \(\.\.\., 3\)"):
        m.sample(np.zeros(3, F), np.zeros((3, 2), F))
    with pytest.raises(ValueError, match=r"expected shape \(\.\.\., 3\)"):
        m.eval_world(np.zeros((3, 2), F), np.ones(3, F), np.ones(3, F))
    with pytest.raises(ValueError, match="expected a number"):
        m.eval("x", F(0), F(0))


def test_out_of_range_and_non_finite():
    m = fiberlut.Table(BLONDE).material()
    with pytest.raises(ValueError, match=r"invalid theta_i: 2 at index 1"):
        m.eval(np.array([0, 2], F), F(0), F(0))
    with pytest.raises(ValueError, match="invalid theta_o"):
        m.pdf(F(0), F(-1.6), F(0))
    with pytest.raises(ValueError, match="invalid phi: NaN at index 0"):
        m.eval(F(0), F(0), F(np.nan))
    with pytest.raises(ValueError, match="invalid u"):
        m.sample(F(0), np.array([0.5, 1.5, 0.5], F))
    with pytest.raises(ValueError, match="invalid wi: the zero vector"):
        m.pdf_world(np.array([0, 0, 1], F), np.zeros(3, F), np.ones(3, F))
    with pytest.raises(ValueError, match="invalid blur"):
        m.eval(F(0), F(0), F(0), lod=fiberlut.Lod(blur=-1))
    with pytest.raises(ValueError, match="unknown lobe 'x'"):
        m.eval(F(0), F(0), F(0), lod=fiberlut.Lod(keep=("x",)))


def test_selection_errors_match_cli(cli):
    t = fiberlut.Table(TEXTURED)
    m = t.material()
    with pytest.raises(ValueError) as e:
        m.eval(F(0), F(0), F(0))
    r = cli("eval", "--lut", TEXTURED, "--theta-i", 0, "--theta-o", 0, "--phi", 0, check=False)
    assert "give --param beta=VALUE" in str(e.value) and str(e.value) in r.stderr
    with pytest.raises(ValueError) as e:
        m.eval(F(0), F(0), F(0), params={"beta": 0.9})
    r = cli("eval", "--lut", TEXTURED, "--param", "beta=0.9", "--theta-i", 0, "--theta-o", 0, "--phi", 0, check=False)
    assert "the table covers" in str(e.value) and str(e.value) in r.stderr
    with pytest.raises(ValueError, match="no parameter axis 'eta'"):
        m.eval(F(0), F(0), F(0), params={"beta": 0.1, "eta": 1.5})
    with pytest.raises(ValueError, match="no material 'nope'"):
        t.material("nope")
