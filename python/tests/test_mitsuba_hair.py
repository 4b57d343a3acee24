"""Against Mitsuba's own `hair` BSDF (Chiang et al. 2016), and a white-furnace render.

Mitsuba's `hair` is near-field: h = sin γi comes from ωi's azimuth in its local frame. The
far field is its average over h ∈ [−1, 1]; here by Gauss–Legendre quadrature in h, with ωi
placed at each h and ωo rotated with it (Δφ fixed). docs/mitsuba.md gives the parameter
mapping used (`mitsuba_params`)."""

import numpy as np
import pytest

import conftest  # noqa: F401
from conftest import LUTS

mi = pytest.importorskip("mitsuba")
import drjit as dr  # noqa: E402

import fiberlut  # noqa: E402
import fiberlut.mitsuba as fm  # noqa: E402

F = np.float32
#: Mitsuba's exterior IOR (air); its eta is int_ior / ext_ior.
EXT_IOR = 1.000277

#: Three settings: Mitsuba's defaults, a light and a rough one (Mitsuba names).
SETTINGS = {
    "default": dict(longitudinal_roughness=0.3, azimuthal_roughness=0.3, scale_tilt=2.0, eumelanin=1.3, pheomelanin=0.2, int_ior=1.55),
    "light": dict(longitudinal_roughness=0.2, azimuthal_roughness=0.5, scale_tilt=3.0, eumelanin=0.3, pheomelanin=0.1, int_ior=1.55),
    "rough": dict(longitudinal_roughness=0.5, azimuthal_roughness=0.8, scale_tilt=1.0, eumelanin=0.8, pheomelanin=0.4, int_ior=1.6),
}


def fiberlut_params(m):
    """Mitsuba `hair` parameters as fiberlut chiang16 parameters (docs/mitsuba.md)."""
    return dict(
        beta_m=m["longitudinal_roughness"],
        beta_n=m["azimuthal_roughness"],
        alpha=m["scale_tilt"],
        eta=m["int_ior"] / EXT_IOR,
        eumelanin=m["eumelanin"],
        pheomelanin=m["pheomelanin"],
    )


def hair_far_field(setting, ti, to, phi, nodes=64):
    """Mitsuba's `hair` averaged over h at fiberlut angles (radians, float arrays)."""
    mi.set_variant("llvm_ad_rgb")
    hair = mi.load_dict({"type": "hair", **setting})
    x, w = np.polynomial.legendre.leggauss(nodes)
    n = ti.size
    h = np.repeat(x, n)
    t_i = np.tile(fm.THETA_SIGN * ti, nodes)
    t_o = np.tile(fm.THETA_SIGN * to, nodes)
    dphi = np.tile(phi, nodes)
    # ωi with h = −x/√(x²+z²) (Mitsuba's gamma()); its azimuth φi = atan2(z, x).
    phi_i = np.arctan2(np.sqrt(1 - h * h), -h)
    phi_o = phi_i + dphi
    wi = np.stack([np.cos(t_i) * np.cos(phi_i), np.sin(t_i), np.cos(t_i) * np.sin(phi_i)], 1).astype(F)
    wo = np.stack([np.cos(t_o) * np.cos(phi_o), np.sin(t_o), np.cos(t_o) * np.sin(phi_o)], 1).astype(F)
    si = dr.zeros(mi.SurfaceInteraction3f, n * nodes)
    si.wi = mi.Vector3f(*(mi.Float(wi[:, k].copy()) for k in range(3)))
    v = np.array(hair.eval(mi.BSDFContext(), si, mi.Vector3f(*(mi.Float(wo[:, k].copy()) for k in range(3)))))
    v = v.T if v.shape[0] == 3 else v
    v = v.reshape(nodes, n, 3)
    return 0.5 * np.tensordot(w, v, axes=(0, 0))


def regions(model, ti, to, phi, **params):
    """Index arrays of the points where one lobe carries more than half of S."""
    e = fiberlut.model_eval(model, ti, to, phi, **params)
    tot = e.total.mean(-1)
    out = {}
    for name in ("r", "tt", "trt", "res"):
        out[name] = np.nonzero(e.lobes[name].mean(-1) > 0.5 * tot)[0]
    return e, out


def rel_l1(a, b):
    return float(np.abs(a - b).sum() / np.abs(b).sum())


def _points(n, seed):
    rng = np.random.default_rng(seed)
    ti = rng.uniform(-1.3, 1.3, n).astype(F)
    to = rng.uniform(-1.3, 1.3, n).astype(F)
    phi = rng.uniform(-np.pi, np.pi, n).astype(F)
    return ti, to, phi


@pytest.mark.parametrize("name", list(SETTINGS))
def test_chiang16_model_matches_mitsuba_hair_far_field(name):
    """fiberlut's chiang16 far field and Mitsuba's `hair` averaged over h implement the
    same model (the formulas of Chiang et al. with pbrt's tilt placement): they agree to the
    h-quadrature and f32 error in every lobe-dominated region."""
    s = SETTINGS[name]
    ti, to, phi = _points(3000, 7)
    ours, reg = regions("chiang16", ti, to, phi, **fiberlut_params(s))
    theirs = hair_far_field(s, ti, to, phi)
    finer = hair_far_field(s, ti, to, phi, nodes=128)
    quad = rel_l1(theirs, finer)
    for lobe, idx in reg.items():
        if idx.size < 20:
            continue
        err = rel_l1(ours.total[idx], finer[idx])
        print(f"{name} {lobe}: {idx.size} points, relative L1 {err:.2e} (h quadrature {quad:.1e})")
        # Measured at most 1.8e-3 (TT of the default setting); f32 evaluation and Mitsuba's
        # 10-term I0 series account for it. The bound leaves a factor of about 3.
        assert err < 5e-3, (name, lobe, err)


WHITE = """
[output]
dir = "out"
formats = ["flut"]

[[material]]
name = "white"
model = "deon14"
beta = 0.2
alpha = 2.0
resolution = { theta_i = 16, phi = 17 }
"""

#: Two crossing B-spline fibers (x y z radius per control point, blank line between curves).
CURVES = """-0.5 -1.2 0 0.05
-0.3 -0.4 0.1 0.05
-0.4 0.4 -0.1 0.05
-0.5 1.2 0 0.05

0.5 -1.2 0 0.05
0.3 -0.4 -0.1 0.05
0.4 0.4 0.1 0.05
0.5 1.2 0 0.05
"""


def test_white_furnace_render(tmp_path):
    """σa = 0 fibers under a uniform environment of radiance 1 render to 1 within the noise:
    every pixel's expectation is 1 when the albedo is 1 at every θi."""
    (tmp_path / "m.toml").write_text(WHITE)
    fiberlut.bake(tmp_path / "m.toml", progress=False)
    flut = tmp_path / "out" / "white.flut"
    a = fiberlut.Table(flut).material().albedo(np.linspace(-1.5, 1.5, 61, dtype=F)).total
    dev = float(np.abs(a - 1).max())
    assert dev < 1e-3
    (tmp_path / "curves.txt").write_text(CURVES)
    mi.set_variant("llvm_ad_rgb")
    fm.register()
    scene = mi.load_dict({
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 64, "rr_depth": 64},
        "sensor": {
            "type": "perspective", "fov": 40,
            "to_world": mi.ScalarTransform4f().look_at(origin=[0, 0, 5], target=[0, 0, 0], up=[0, 1, 0]),
            "film": {"type": "hdrfilm", "width": 48, "height": 48, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": 64},
        },
        "env": {"type": "constant", "radiance": {"type": "rgb", "value": 1.0}},
        "hair": {"type": "bsplinecurve", "filename": str(tmp_path / "curves.txt"),
                 "bsdf": {"type": "fiberlut", "filename": str(flut)}},
    })
    img = np.array(mi.render(scene))[..., :3]
    # Pixels that missed the fibers are exactly 1, and so are many that hit them (a sample
    # weight of 1.0 in f32); the fibers must at least show as noise somewhere.
    assert (np.abs(img - 1).max(-1) > 0).sum() > 20
    px = img.mean(-1).ravel()
    se = px.std() / np.sqrt(px.size)
    # 4 standard errors of the mean, plus the albedo's deviation from 1 over ~10 bounces.
    assert abs(px.mean() - 1) < 4 * se + 10 * dev, (px.mean(), se, dev)
