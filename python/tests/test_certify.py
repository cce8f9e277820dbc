"""relsafe.certify and relsafe.verify from Python, against the command line."""
import numpy as np
import pytest

import relsafe
from conftest import read_json

CLAIMS = ["assumption.kb_ball", "assumption.weights", "cor1.boundary", "prop2.boundary"]


def comparable(cert):
    """The certificate without its timings."""
    drop = {"seconds", "per_claim_seconds"}

    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k not in drop}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x

    return strip(cert)


def test_certify_matches_the_command_line(tmp_path, thesis_params, cli):
    got = relsafe.certify(thesis_params, CLAIMS, seed=3, threads=1)
    run = cli("certify", thesis_params, "--claims", ",".join(CLAIMS), "--seed", 3, "--threads", 1, "--json",
              tmp_path / "c.json", "--quiet", check=False)
    assert run.returncode == 1  # cor1.boundary is falsified on this set
    want = read_json(tmp_path / "c.json")
    assert comparable(got) == comparable(want)
    assert any(e["id"] == "cor1.boundary" and e["status"] == "falsified" for e in got["claims"])


def test_certify_of_a_loaded_set_and_bad_claims(thesis_params):
    ps = relsafe.load_parameter_set(thesis_params)
    cert = relsafe.certify(ps, ["assumption.kb_ball"])
    assert cert["schema"] == "relsafe.certificate/1"
    with pytest.raises(ValueError, match="no.such"):
        relsafe.certify(ps, ["no.such"])
    assert "cor1.boundary" in relsafe.certificate_claim_ids()


def test_observability_map(thesis_params):
    ps = relsafe.load_parameter_set(thesis_params)
    m = relsafe.observability_map(ps, "x=-2:2:21,y=-2:2:11,psi=0:90:2", threads=2)
    assert m["lambda1"].shape == (2, 11, 21)
    assert np.all(m["lambda1"] <= m["lambda2"]) and np.all(m["lambda2"] <= m["lambda3"])
    i = np.arange(21)
    np.testing.assert_array_equal(m["x"], (-2.0 * (20 - i) + 2.0 * i) / 20)  # GridAxis::at
    one = relsafe.observability_map(ps, "x=-2:2:21,y=-2:2:11,psi=0:90:2", threads=1)
    np.testing.assert_array_equal(m["lambda1"], one["lambda1"])
    with pytest.raises(ValueError, match="--grid"):
        relsafe.observability_map(ps, "x=2:1:5")


def test_falsify_matches_the_command_line(tmp_path, thesis_params, cli):
    got = relsafe.falsify(thesis_params, ["cor1.boundary", "prop2.boundary"], budget=600, seed=2, threads=1)
    cli("falsify", thesis_params, "--claims", "cor1.boundary,prop2.boundary", "--budget", 600, "--seed", 2,
        "--threads", 1, "--json", tmp_path / "f.json", "--quiet", check=False)
    want = read_json(tmp_path / "f.json")
    assert comparable(got) == comparable(want)
    verdicts = {c["id"]: c["verdict"] for c in got["claims"]}
    assert verdicts["cor1.boundary"] == "falsified"


def test_counterexample_matches_the_command_line(tmp_path, source_dir, cli):
    params = str(source_dir / "examples" / "params" / "example1.yaml")
    got = relsafe.counterexample(params, "cor1.boundary", budget=2000, seed=4)
    cli("counterexample", params, "--claim", "cor1.boundary", "--budget", 2000, "--seed", 4, "--replay",
        tmp_path / "cx", "--no-plots")
    want = read_json(tmp_path / "cx" / "counterexample.json")
    want.pop("replay")
    description = got.pop("description")
    assert comparable(got) == comparable(want)
    assert got["found"]
    assert description == (tmp_path / "cx" / "counterexample.txt").read_text()
    with pytest.raises(ValueError, match="claims: expected claim ids from"):
        relsafe.counterexample(params, "cor1.nowhere")
