"""Analytic models on arrays against `fiberlut eval --model ... --json`, and their errors."""

import numpy as np
import pytest

import fiberlut

F = np.float32
PTS = [(30.0, -20.0, 40.0), (-60.0, 55.0, 170.0), (0.0, 0.0, 0.0), (80.0, -75.0, -120.0)]


@pytest.mark.parametrize("model", ["marschner03", "deon11", "chiang16", "deon14"])
def test_model_eval_matches_cli(cli, model):
    kw = dict(eta=1.6, alpha=3.0, eumelanin=0.4, pheomelanin=0.1)
    flags = ["--eta", "1.6", "--alpha", "3", "--eumelanin", "0.4", "--pheomelanin", "0.1"]
    if model == "deon14":
        kw["beta"] = 0.2
        flags += ["--beta", "0.2"]
    else:
        kw.update(beta_m=0.25, beta_n=0.4)
        flags += ["--beta-m", "0.25", "--beta-n", "0.4"]
    ti, to, phi = (np.radians(np.array(c)).astype(F) for c in zip(*PTS))
    e = fiberlut.model_eval(model, ti, to, phi, **kw)
    assert e.total.shape == (len(PTS), 3)
    for k, (a, b, c) in enumerate(PTS):
        j = cli.json("eval", "--model", model, *flags, "--theta-i", a, "--theta-o", b, "--phi", c)
        # f32 angles and f32 output against the CLI's f64: a few f32 ulps of relative error.
        np.testing.assert_allclose(e.total[k], j["total"], rtol=1e-5, atol=1e-30)
        for name, lobe in j["lobes"].items():
            np.testing.assert_allclose(e.lobes[name][k], lobe["value"], rtol=1e-5, atol=1e-30)


def test_near_field_and_broadcast(cli):
    e = fiberlut.model_eval("chiang16", F(0.3), np.linspace(-1, 1, 4, dtype=F)[:, None], F(0.2), h=0.5)
    assert e.total.shape == (4, 1, 3)
    j = cli.json("eval", "--model", "chiang16", "--h", "0.5", "--theta-i", np.degrees(F(0.3)), "--theta-o", np.degrees(F(-1)), "--phi", np.degrees(F(0.2)))
    np.testing.assert_allclose(e.total[0, 0], j["total"], rtol=1e-4)


def test_model_errors_match_cli(cli):
    with pytest.raises(ValueError) as e:
        fiberlut.model_eval("phong", F(0), F(0), F(0))
    r = cli("eval", "--model", "phong", "--theta-i", 0, "--theta-o", 0, "--phi", 0, check=False)
    assert str(e.value) in r.stderr and "expected one of" in str(e.value)
    with pytest.raises(ValueError) as e:
        fiberlut.model_eval("chiang16", F(0), F(0), F(0), eta=0.9)
    r = cli("eval", "--model", "chiang16", "--eta", "0.9", "--theta-i", 0, "--theta-o", 0, "--phi", 0, check=False)
    assert str(e.value) in r.stderr and "invalid eta" in str(e.value)
    with pytest.raises(ValueError) as e:
        fiberlut.model_eval("deon14", F(0), F(0), F(0), alpha=40)
    r = cli("eval", "--model", "deon14", "--alpha", "40", "--theta-i", 0, "--theta-o", 0, "--phi", 0, check=False)
    assert str(e.value) in r.stderr
    with pytest.raises(ValueError, match="no near field"):
        fiberlut.model_eval("deon14", F(0), F(0), F(0), h=0.2)
    with pytest.raises(ValueError, match="unknown parameter 'bet'"):
        fiberlut.model_eval("deon14", F(0), F(0), F(0), bet=0.2)
    with pytest.raises(ValueError, match="invalid theta_o"):
        fiberlut.model_eval("deon14", F(0), F(3), F(0))
    with pytest.raises(ValueError, match="one way only"):
        fiberlut.model_eval("deon14", F(0), F(0), F(0), sigma_a=(1, 1, 1), color=(0.5, 0.5, 0.5))


def test_model_names_and_resolve_params():
    assert fiberlut.model_names() == ("marschner03", "deon11", "chiang16", "deon14")
    p = fiberlut.resolve_params()
    assert p["eta"] == 1.55 and p["alpha"] == pytest.approx(2.0) and p["sigma_a"] == [0, 0, 0]
    m = fiberlut.resolve_params(eumelanin=1.0)
    assert m["sigma_a"][0] > 0 and m["sigma_a"][2] > m["sigma_a"][0]
