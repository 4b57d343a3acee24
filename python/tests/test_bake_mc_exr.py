"""Bakes, the Monte Carlo and EXR exports, against the CLI on the same inputs."""

import json

import numpy as np
import pytest

import fiberlut
from conftest import LUTS

MANIFEST = """
[output]
dir = "out"
formats = ["flut", "exr"]

[[material]]
name = "small"
model = "deon14"
beta = 0.2
alpha = 2.0
eumelanin = 0.5
resolution = { theta_i = 8, phi = 9 }
"""


def test_bake_matches_cli_and_caches(tmp_path, cli):
    man = tmp_path / "scene.toml"
    man.write_text(MANIFEST)
    r = fiberlut.bake(man, progress=False)
    assert [m["status"] for m in r["materials"]] == ["baked"]
    assert r["materials"][0]["resolution"] == "8x9"
    flut = tmp_path / "out" / "small.flut"
    again = fiberlut.bake(man, progress=False)
    assert [m["status"] for m in again["materials"]] == ["cached"]
    # The CLI bakes the same bytes.
    j = cli.json("bake", man, "--out", tmp_path / "cli")
    assert j["materials"][0]["status"] == "baked"
    assert (tmp_path / "cli" / "small.flut").read_bytes() == flut.read_bytes()
    m = fiberlut.Table(flut).material("small")
    assert m.model == "deon14" and m.params["beta"] == pytest.approx(0.2)
    out2 = fiberlut.bake(man, tmp_path / "other", progress=True)
    assert (tmp_path / "other" / "small.flut").read_bytes() == flut.read_bytes()
    assert out2["out_dir"].endswith("other")


def test_bad_manifest_errors_match_cli(tmp_path, cli):
    with pytest.raises(OSError, match="cannot read manifest"):
        fiberlut.bake(tmp_path / "missing.toml")
    man = tmp_path / "bad.toml"
    man.write_text('[[material]]\nname = "a"\nmodel = "deon14"\nbetta = 0.1\n')
    with pytest.raises(ValueError) as e:
        fiberlut.bake(man, progress=False)
    r = cli("bake", man, check=False)
    assert r.returncode != 0 and str(e.value) in r.stderr
    man.write_text('[[material]]\nname = "a"\nmodel = "deon14"\neta = 0.9\n')
    with pytest.raises(ValueError, match="eta"):
        fiberlut.bake(man, progress=False)


def test_mc_tallies_match_cli(cli):
    r = fiberlut.mc(np.radians(30.0), paths=6400, beta=0.2, alpha=2.0, eumelanin=0.3, bins_theta_o=16, bins_phi=12)
    j = cli.json("mc", "--theta-i", 30, "--paths", 6400, "--beta", 0.2, "--alpha", 2, "--eumelanin", 0.3, "--bins-theta-o", 16, "--bins-phi", 12)
    for k, name in enumerate(fiberlut.LOBES):
        np.testing.assert_allclose(r.albedo[k], j["lobes"][name]["albedo"], rtol=1e-12)
        np.testing.assert_allclose(r.albedo_stderr[k], j["lobes"][name]["stderr"], rtol=1e-12)
        w = [b["weight"] for b in j["phi_moments"][name]]
        np.testing.assert_allclose(r.phi_weight[k].mean(axis=-1), w, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(r.lost, j["lost"], rtol=1e-12)
    assert r.hist.shape == (4, 16, 12, 3) and r.hist_stderr.shape == (4, 16, 12)
    # The histogram integrates to each lobe's albedo: bins have solid angle 2·(2π/K)·... .
    d_omega = (2.0 / 16) * (np.pi / 12) * 2
    np.testing.assert_allclose(r.hist.sum(axis=(1, 2)) * d_omega, r.albedo, rtol=1e-9, atol=1e-15)
    # Deterministic.
    r2 = fiberlut.mc(np.radians(30.0), paths=6400, beta=0.2, alpha=2.0, eumelanin=0.3, bins_theta_o=16, bins_phi=12)
    np.testing.assert_array_equal(r.hist, r2.hist)


def test_mc_errors():
    with pytest.raises(ValueError, match="invalid paths"):
        fiberlut.mc(0.1, paths=10)
    with pytest.raises(ValueError, match="theta_i"):
        fiberlut.mc(2.0, paths=6400)
    with pytest.raises(ValueError, match="projection"):
        fiberlut.mc(0.1, paths=6400, projection="micro")
    with pytest.raises(ValueError, match="scattering"):
        fiberlut.mc(0.1, paths=6400, scattering="double")
    with pytest.raises(ValueError, match="bins_phi"):
        fiberlut.mc(0.1, paths=6400, bins_phi=0)


def test_read_exr_export(tmp_path):
    f = fiberlut.read_exr(LUTS / "blonde.exr")
    assert f.parts and isinstance(f.metadata, dict)
    for p in f.parts:
        for name, a in p.channels.items():
            assert a.shape == (p.height, p.width) and a.dtype == np.float32
            assert np.all(np.isfinite(a))
    with pytest.raises(OSError, match="cannot read"):
        fiberlut.read_exr(tmp_path / "none.exr")
    with pytest.raises(fiberlut.LoadError):
        fiberlut.read_exr(LUTS / "blonde.flut")
