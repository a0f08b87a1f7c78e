# terrafit.diagnose on a bundled concealed pair: the same verdict as `terrafit diagnose --json`.
import re

import pytest

import terrafit
from conftest import read_json


@pytest.mark.parametrize("case", ["case_01", "case_02"])
def test_bundled_pair_gives_the_clis_verdict(src, cli, tmp_path, case):
    pair = src / "test_data/concealed/pairs" / case
    out = tmp_path / "d.json"
    code, stdout, err = cli("diagnose", "--sim", pair / "sim.csv", "--real", pair / "real.csv", "--json", out)
    assert code == 0, err
    want = read_json(out)["verdict"]
    d = terrafit.diagnose(pair / "sim.csv", str(pair / "real.csv"))
    v = d.verdict
    assert v.effect == want["effect"]
    assert v.effects == want["effects"]
    assert v.ambiguous_with == want["ambiguous_with"]
    assert v.text == want["text"]
    assert v.separating_measurement == want["separating_measurement"]
    assert v.delta_aicc_none == pytest.approx(want["delta_aicc_none"], rel=1e-9, abs=1e-9)
    assert sorted(v.parameters) == sorted(want["parameters"])
    assert d.to_json()["verdict"]["effect"] == want["effect"]
    # The summary is what the CLI prints (but for the wall time it reports).
    def untimed(text):
        return re.sub(r"took \d+ ms", "took _ ms", text)
    assert untimed(d.summary()) == untimed(stdout)


def test_the_foot_argument_and_bad_input():
    with pytest.raises(terrafit.InputError, match="/nonexistent/sim.csv"):
        terrafit.diagnose("/nonexistent/sim.csv", "/nonexistent/real.csv")
    with pytest.raises(terrafit.InputError, match="expected a curve CSV path"):
        terrafit.diagnose(3, 4)
    c = terrafit.Curve([0.001, 0.002, 0.003, 0.004], [1.0, 2.0, 3.0, 4.0])
    with pytest.raises(terrafit.InputError, match="expected foot="):
        terrafit.diagnose(c, c)
    with pytest.raises(terrafit.InputError, match="speed_m_per_s: expected a positive number"):
        terrafit.diagnose(c, c, foot="circular", speed_m_per_s=-1.0)


def test_joint_diagnosis_gives_the_clis_verdict(src, cli, tmp_path):
    pairs = tmp_path / "pairs.json"
    entries = [{"label": c, "sim": str(src / "test_data/concealed/pairs" / c / "sim.csv"),
                "real": str(src / "test_data/concealed/pairs" / c / "real.csv")} for c in ("case_01", "case_02")]
    pairs.write_text(__import__("json").dumps({"pairs": entries}))
    out = tmp_path / "j.json"
    code, stdout, err = cli("diagnose", "--pairs", pairs, "--json", out)
    assert code == 0, err
    want = read_json(out)
    d = terrafit.diagnose_joint(pairs)
    assert d.labels == ["case_01", "case_02"]
    assert d.effect == want["verdict"]["effect"]
    assert d.ambiguous_with == want["verdict"]["ambiguous_with"]
    assert d.text == want["verdict"]["text"]
    assert [c["id"] for c in d.candidates] == [c["id"] for c in want["candidates"]]
    assert d.candidates[0]["criterion"] == pytest.approx(want["candidates"][0]["criterion"], rel=1e-9)
    assert [x.verdict.effect for x in d.single] == [e["single_verdict"] for e in want["entries"]]
    assert "<svg" in d.html()
    with pytest.raises(terrafit.InputError, match="pairs"):
        bad = tmp_path / "bad.json"
        bad.write_text('{"pairs": []}')
        terrafit.diagnose_joint(bad)


def test_confirm_ladder_and_refusals_on_the_bundled_dem_pair(src):
    pair = src / "test_data/concealed/dem/pairs/dem_01"
    d = terrafit.diagnose(pair / "sim.csv", str(pair / "real.csv"))
    scenario = str(pair / "sim.scenario.json")
    ladder = terrafit.confirm_ladder(d, scenario, max_runs=3)
    if d.verdict.effect in ("none", "unexplained"):
        assert ladder == []
    else:
        assert 0 < len(ladder) <= 3
        for setting, sc in ladder:
            assert isinstance(setting, str) and setting
            assert "sand" in sc and "intrusion" in sc
    with pytest.raises(terrafit.InputError, match="max_runs|runs"):
        terrafit.confirm(d, pair / "real.csv", scenario=scenario, max_runs=0)
    with pytest.raises(terrafit.InputError, match="nonexistent"):
        terrafit.confirm_ladder(d, "/nonexistent/s.json")
