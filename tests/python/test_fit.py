# terrafit.fit: the numbers of the C++ calibration tests, the CLI's fit on a bundled curve, and the errors.
import math

import numpy as np
import pytest

import terrafit
from conftest import read_json


def test_noiseless_power_law_recovers_k_and_n():
    # As CalibrationModels.RevisedFlatFootIsKAZn: a flat foot's F = K A Z^n, no noise.
    foot = terrafit.Foot.paper("rectangular")
    K, n = 2.3e5, 1.07
    z = np.linspace(0.06 / 200, 0.06, 200)
    f = K * foot.full_area_m2() * z**n
    for model in ("pressure-sinkage", "revised"):
        r = terrafit.fit(z, f, foot="rectangular", model=model)
        assert r.usable, r.unusable_reasons
        assert r.parameter_order == ["K", "n"]
        assert abs(r.parameters["K"].value / K - 1) < 1e-9, model
        assert abs(r["n"].value - n) < 1e-9, model
        assert r.statistics.converged and r.statistics.usable
        assert r.statistics.n_points == 200
        with pytest.raises(KeyError):
            r["k_phi"]


def test_bundled_curve_gives_the_clis_k_and_n(src, cli, tmp_path):
    data = src / "test_data/han2020/circular_quartz-sand-2.csv"
    out = tmp_path / "fit.json"
    code, _, err = cli("fit", data, "--foot", "circular", "--model", "pressure-sinkage", "--json", out)
    assert code == 0, err
    want = read_json(out)
    got = terrafit.fit(terrafit.read_curve_csv(data), foot="circular")
    for name in ("K", "n"):
        w = want["parameters"][name]
        p = got.parameters[name]
        assert p.value == pytest.approx(w["value"], rel=1e-12)
        assert p.stderr == pytest.approx(w["stderr"], rel=1e-9)
        assert p.ci95 == pytest.approx(tuple(w["ci95"]), rel=1e-9)
        assert p.unit == w["unit"]
    assert got.statistics.r2 == pytest.approx(want["statistics"]["r2"], rel=1e-12)
    assert got.statistics.usable is want["statistics"]["usable"] is True
    # Which solver path gave it, as the CLI's JSON says (a plain power law takes the fast path).
    assert got.statistics.fast_path is want["statistics"]["fast_path"] is True
    # The dict form carries the same document as the file (but for the context the CLI adds).
    d = got.to_json()
    assert d["parameter_order"] == want["parameter_order"]
    assert d["parameters"]["K"]["value"] == pytest.approx(want["parameters"]["K"]["value"], rel=1e-12)


def test_a_fit_that_is_not_usable_says_so_and_require_usable_raises():
    # A load that falls with depth: the law is meaningless (docs/statistics.md).
    z = np.linspace(0.001, 0.03, 40)
    f = 50.0 - 1000.0 * z
    r = terrafit.fit(z, f, foot="circular")
    assert not r.usable
    assert r.unusable_reasons and not r.statistics.usable
    assert r.to_json()["statistics"]["unusable_reasons"] == r.unusable_reasons
    with pytest.raises(terrafit.SolverError, match="the fit is not usable: "):
        terrafit.fit(z, f, foot="circular", require_usable=True)
    with pytest.raises(terrafit.SolverError, match="not usable"):
        terrafit.Predictor.from_fit(r)


def test_bad_input_raises_input_error_with_the_message():
    assert issubclass(terrafit.InputError, ValueError)
    assert issubclass(terrafit.SolverError, RuntimeError)
    with pytest.raises(terrafit.InputError, match=r"depth must increase, but point 2"):
        terrafit.fit([0.001, 0.002, 0.0015, 0.003], [1.0, 2.0, 3.0, 4.0], foot="circular")
    with pytest.raises(terrafit.InputError, match="triangle"):
        terrafit.fit([0.001, 0.002, 0.003], [1.0, 2.0, 3.0], foot="triangle")
    with pytest.raises(terrafit.InputError, match="foot is required"):
        terrafit.fit([0.001, 0.002, 0.003], [1.0, 2.0, 3.0])
    with pytest.raises(terrafit.InputError, match="no-such-file.csv"):
        terrafit.read_curve_csv("/nonexistent/no-such-file.csv")


def test_fit_json_round_trips_through_dict_text_and_file(tmp_path):
    z = np.linspace(0.0005, 0.03, 60)
    r = terrafit.fit(z, 1.4e5 * terrafit.Foot.paper("circular").full_area_m2() * z**0.9 * (1 + 0.01 * np.sin(z * 900)),
                     foot="circular")
    path = tmp_path / "fit.json"
    r.save(path)
    for back in (terrafit.FitResult.from_json(r.to_json()), terrafit.FitResult.from_json(r.to_json_text()),
                 terrafit.load_fit(path)):
        assert back.parameters["K"].value == r.parameters["K"].value
        assert back.parameters["n"].stderr == r.parameters["n"].stderr
        assert back.usable == r.usable
    assert not math.isnan(r.covariance[0, 1])


def test_a_foot_object_and_a_name_with_its_scale_give_the_same_fit():
    foot = terrafit.Foot.paper("circular", 0.25)
    z = np.linspace(0.0002, 0.01, 50)
    f = 1.2e5 * foot.full_area_m2() * z**0.95
    by_object = terrafit.fit(z, f, foot=foot)
    by_name = terrafit.fit(z, f, foot="circular", foot_scale=0.25)
    assert by_object.parameters["K"].value == by_name.parameters["K"].value
    assert abs(by_name.parameters["K"].value / 1.2e5 - 1) < 1e-9
    assert by_name.context["foot"]["radius_m"] == pytest.approx(foot.radius_m, rel=1e-15)
    with pytest.raises(terrafit.InputError, match="foot_scale: goes with a foot name"):
        terrafit.fit(z, f, foot=foot, foot_scale=0.25)
