"""relsafe.sim from Python: loaders and their messages, campaigns against `relsafe simulate`, Ctrl-C."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import relsafe
from conftest import read_json

SCENARIO = "examples/scenarios/s442_cor1_vs_prop2.yaml"
SHORT = ["simulation.duration=20"]


def test_parameter_set_values(thesis_params):
    ps = relsafe.load_parameter_set(thesis_params)
    assert ps.R == 0.5 and list(ps.w) == [0.5, 0.5]
    np.testing.assert_array_equal(ps.v_box, [[-0.5, 0.5], [-0.5, 0.5]])
    c = ps.condition_params(1)
    assert c.w == ps.w[1] and c.gamma == ps.gamma[1]
    ps2 = relsafe.load_parameter_set(thesis_params, ["safety.R=0.25"])
    assert ps2.R == 0.25


def test_bad_parameter_file_raises_the_command_line_message(tmp_path, thesis_params, cli):
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(thesis_params).read().replace("R: 0.5", "R: -1"))
    with pytest.raises(ValueError) as err:
        relsafe.load_parameter_set(str(bad))
    message = str(err.value)
    assert str(bad) in message and "key 'safety.R'" in message
    assert isinstance(err.value, relsafe.InputError)
    run = cli("certify", bad, "--json", tmp_path / "c.json", check=False)
    assert run.returncode == 2
    assert f"relsafe: error: {message}" in run.stderr


def test_bad_scenario_override_raises(source_dir):
    with pytest.raises(ValueError, match="key 'filter.family'"):
        relsafe.load_scenario(str(source_dir / SCENARIO), ["filter.family=cor9"])
    with pytest.raises(ValueError, match="runs: expected an integer from 1 to 1000000"):
        relsafe.simulate(str(source_dir / SCENARIO), runs=0)


def test_load_scenario_expands_the_variants(source_dir):
    scs = relsafe.load_scenario(str(source_dir / SCENARIO))
    assert [s.variant for s in scs] == ["cor1", "prop2"]
    assert [s.family for s in scs] == ["cor1", "prop2"]
    only = relsafe.load_scenario(str(source_dir / SCENARIO), variant="prop2")
    assert len(only) == 1 and only[0].family == "prop2"


def without_timing(summary):
    return {k: v for k, v in summary.items() if k not in ("figures",)}


def test_simulate_matches_the_command_line(tmp_path, source_dir, cli):
    path = str(source_dir / SCENARIO)
    got = relsafe.simulate(path, SHORT, runs=3, seed=11, series=2)
    cli("simulate", path, "--set", SHORT[0], "--runs", 3, "--seed", 11, "--series", 2, "--no-plots", "--quiet",
        "--out", tmp_path / "sim")
    want = read_json(tmp_path / "sim" / "summary.json")
    s = got["summary"]
    assert s["seed"] == 11 and s["runs"] == 3
    for v in want["variants"]:
        v.pop("runs_table")
    assert s["variants"] == want["variants"]
    assert without_timing(s) == without_timing(want)


def test_simulate_series_and_determinism(source_dir):
    path = str(source_dir / SCENARIO)
    a = relsafe.simulate(path, SHORT, runs=4, seed=5, series=1, threads=1, variant="prop2")
    b = relsafe.simulate(path, SHORT, runs=4, seed=5, series=1, threads=2, variant="prop2")
    assert a["summary"] == b["summary"]
    runs = a["series"]["prop2"]
    assert len(runs) == 1
    r = runs[0]
    n = len(r["t"])
    assert n == 81 and r["pose"].shape == (n, 2, 3) and r["v"].shape == (n, 2, 2) and r["active"].dtype == bool
    np.testing.assert_array_equal(r["t"], b["series"]["prop2"][0]["t"])
    np.testing.assert_array_equal(r["v"], b["series"]["prop2"][0]["v"])
    # the series agrees with the run's summary entry
    entry = a["summary"]["variants"][0]["runs"][0]
    assert entry["min_distance"] == pytest.approx(r["distance"].min(), rel=0, abs=0)


def test_simulate_a_loaded_scenario(source_dir):
    sc = relsafe.load_scenario(str(source_dir / SCENARIO), SHORT, variant="cor1")[0]
    sc.runs = 2
    got = relsafe.simulate(sc, seed=3)
    want = relsafe.simulate(str(source_dir / SCENARIO), SHORT, runs=2, seed=3, variant="cor1")
    assert got["summary"]["variants"] == want["summary"]["variants"]


SWARM = "examples/scenarios/swarm8_circle_swap.yaml"
SWARM_SHORT = ["simulation.duration=15"]


def read_csv(path):
    """The columns of a CSV file the command line wrote, as float arrays (an empty field is NaN)."""
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=float, missing_values="", filling_values=np.nan)
    return {name: data[name] for name in data.dtype.names}


def test_swarm_series_matches_the_command_line(tmp_path, source_dir, cli):
    path = str(source_dir / SWARM)
    got = relsafe.simulate(path, SWARM_SHORT, runs=2, seed=8, series=1, variant="prop2")
    cli("simulate", path, "--set", SWARM_SHORT[0], "--variant", "prop2", "--runs", 2, "--seed", 8, "--series", 1,
        "--no-plots", "--quiet", "--out", tmp_path / "sim")
    runs = got["swarm_series"]["prop2"]
    assert len(runs) == 1 and got["series"]["prop2"][0]["t"].shape == (0,)  # eight robots: no two-robot record
    r = runs[0]
    n, N = len(r["t"]), 8
    assert n == 61 and r["pose"].shape == (n, N, 3) and r["v"].shape == (n, N, 2) and r["stalled"].dtype == bool
    rows = read_csv(tmp_path / "sim" / "prop2" / "runs" / "run_000_robots.csv")
    assert len(rows["t"]) == n * N  # one row per robot per step, robots numbered from 1

    def column(name):
        return rows[name].reshape(n, N)

    np.testing.assert_array_equal(column("robot"), np.tile(np.arange(1, N + 1), (n, 1)))
    close = dict(rtol=1e-8, atol=1e-12)  # the CSV has 9 significant digits
    for i, key in enumerate(("x", "y", "psi")):
        np.testing.assert_allclose(r["pose"][:, :, i], column(key), **close)
    np.testing.assert_allclose(r["v"][:, :, 0], column("v_x"), **close)
    np.testing.assert_allclose(r["v_ref"][:, :, 1], column("vref_y"), **close)
    np.testing.assert_allclose(r["constraint_value"], column("constraint"), **close)
    np.testing.assert_allclose(r["goal_error"], column("goal_error"), **close)
    np.testing.assert_array_equal(r["neighbours"][:-1], column("neighbours")[:-1])
    np.testing.assert_array_equal(r["active"][:-1], column("active")[:-1] == 1)
    assert np.isnan(r["v"][-1]).all() and (r["neighbours"][-1] == -1).all()  # the final step has no input
    swarm = read_csv(tmp_path / "sim" / "prop2" / "runs" / "run_000_swarm.csv")
    np.testing.assert_allclose(r["min_distance"], swarm["min_distance"], **close)
    np.testing.assert_array_equal(r["closest_pair"] + 1, np.stack([swarm["closest_i"], swarm["closest_j"]], axis=1))
    # the series agrees with the run's summary entry
    entry = got["summary"]["variants"][0]["runs"][0]
    assert entry["min_distance"] == r["min_distance"].min()


def test_swarm_series_does_not_depend_on_the_threads(source_dir):
    path = str(source_dir / SWARM)
    a = relsafe.simulate(path, SWARM_SHORT, runs=3, seed=4, series=2, threads=1, variant="thm6")
    b = relsafe.simulate(path, SWARM_SHORT, runs=3, seed=4, series=2, threads=2, variant="thm6")
    assert a["summary"] == b["summary"]
    for ra, rb in zip(a["swarm_series"]["thm6"], b["swarm_series"]["thm6"], strict=True):
        for key in ra:
            np.testing.assert_array_equal(ra[key], rb[key], err_msg=key)


def test_two_robots_have_both_series_and_they_agree(source_dir):
    got = relsafe.simulate(str(source_dir / SCENARIO), SHORT, runs=1, seed=5, variant="prop2")
    two, every = got["series"]["prop2"][0], got["swarm_series"]["prop2"][0]
    np.testing.assert_array_equal(two["t"], every["t"])
    np.testing.assert_array_equal(two["pose"], every["pose"])
    np.testing.assert_array_equal(two["v"][:-1], every["v"][:-1])
    np.testing.assert_array_equal(two["distance"], every["min_distance"])


def test_parse_scenario_builds_a_swarm_from_python(source_dir):
    path = source_dir / SWARM
    text = path.read_text()
    # the file's text parsed with the file's name gives the file's scenario
    a = relsafe.simulate(relsafe.parse_scenario(text, str(path), SWARM_SHORT, variant="cor1"), runs=1, seed=2)
    b = relsafe.simulate(str(path), SWARM_SHORT, runs=1, seed=2, variant="cor1")
    assert a["summary"]["variants"] == b["summary"]["variants"]
    # six robots on two rows swapping sides, written from numpy instead of the generator
    xs = np.linspace(-5.0, 5.0, 3)
    robots = [f"  - {{start: [{x:g}, {y:g}, 0], goal: [{x:g}, {-y:g}, 0]}}" for y in (-4.0, 4.0) for x in xs]
    mine = text.replace("swarm: {layout: circle_swap, count: 8, radius: 4.0}", "robots:\n" + "\n".join(robots))
    scs = relsafe.parse_scenario(mine, str(path.parent / "six.yaml"), SWARM_SHORT, variant="prop2")
    r = relsafe.simulate(scs, runs=1, seed=2)["swarm_series"]["prop2"][0]
    assert r["pose"].shape[1] == 6
    np.testing.assert_allclose(r["pose"][0, :, 1], [-4, -4, -4, 4, 4, 4], atol=0.2)  # start_jitter 0.05 m
    with pytest.raises(relsafe.InputError, match="six.yaml: key 'robots'"):
        one = text.replace("swarm: {layout: circle_swap, count: 8, radius: 4.0}", "robots:\n" + robots[0])  # N = 1
        relsafe.parse_scenario(one, str(path.parent / "six.yaml"))
    with pytest.raises(relsafe.InputError, match="six.yaml: key 'params': .*'../params/thesis-4.4.yaml'"):
        relsafe.parse_scenario(mine, "six.yaml")  # params: is relative to the scenario's directory


def interrupt_after(code, delay, limit):
    """Runs `code` in a new interpreter, sends SIGINT `delay` s after it printed 'started'; returns its stderr."""
    proc = subprocess.Popen([sys.executable, "-c", "import relsafe\nprint('started', flush=True)\n" + code +
                             "\nprint('finished', flush=True)\n"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    assert proc.stdout.readline().strip() == "started"
    time.sleep(delay)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:  # not interrupted: kill it rather than leave it running after the test
        proc.kill()
        proc.communicate()
        pytest.fail(f"SIGINT did not stop the interpreter within 60 s: {code}")
    assert time.monotonic() - t0 < limit
    assert "finished" not in out
    assert proc.returncode != 0
    return err


def test_ctrl_c_interrupts_a_campaign(source_dir):
    err = interrupt_after(f"relsafe.simulate({str(source_dir / SCENARIO)!r}, runs=100000, threads=2)", 1.0, 5.0)
    assert "KeyboardInterrupt" in err


def test_ctrl_c_interrupts_a_swarm_campaign(source_dir):
    err = interrupt_after(f"relsafe.simulate({str(source_dir / SWARM)!r}, runs=100000, threads=2)", 1.0, 5.0)
    assert "KeyboardInterrupt" in err


def test_ctrl_c_interrupts_a_falsification(thesis_params):
    # 21 claims x 2 robots of at most a second each on one thread: stopped after the claim under way
    err = interrupt_after(f"relsafe.falsify({thesis_params!r}, threads=1)", 0.5, 10.0)
    assert "KeyboardInterrupt" in err


def test_the_monte_carlo_example_runs(tmp_path, source_dir, python_exe):
    out = tmp_path / "mc.png"
    run = subprocess.run([python_exe, str(source_dir / "examples" / "python" / "monte_carlo.py"), "--runs", "3",
                          "--duration", "20", "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert out.stat().st_size > 10000
    assert "collisions" in run.stdout


def test_the_swarm_example_runs(tmp_path, source_dir, python_exe):
    out = tmp_path / "swarm.png"
    run = subprocess.run([python_exe, str(source_dir / "examples" / "python" / "swarm_study.py"), "--robots", "6",
                          "--runs", "1", "--duration", "20", "--out", str(out)], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    assert out.stat().st_size > 10000
    data = np.genfromtxt(out.with_suffix(".csv"), delimiter=",", names=True)
    assert data.dtype.names == ("t", "prop2_min_distance", "thm6_min_distance") and len(data) == 81
    assert "prop2" in run.stdout and "thm6" in run.stdout


def test_replay_matches_the_command_line(tmp_path, source_dir, cli):
    path = str(source_dir / SCENARIO)
    cli("simulate", path, "--set", SHORT[0], "--variant", "prop2", "--runs", 1, "--log", "--no-plots", "--quiet",
        "--out", tmp_path / "sim")
    log = str(tmp_path / "sim" / "prop2" / "logs" / "run_000.uwb.csv")
    got = relsafe.replay(log, gate_sigma=3, V=0.083)
    cli("replay", log, "--gate", 3, "--V", 0.083, "--no-plots", "--quiet", "--out", tmp_path / "rep")
    want = read_json(tmp_path / "rep" / "replay.json")
    rep = got["report"]
    # the command line's own: its figures, its options (Python takes them as arguments) and its views
    # (Python replays robot 1's view, the document's top level)
    for key in ("figures", "figure_rows", "views"):
        want.pop(key)
    assert rep.pop("options")["robots"] == want.pop("options")["robots"] == {"model": "holonomic"}
    assert rep == want
    steps = got["steps"]
    assert len(steps["t"]) == rep["rows"] == 81
    assert steps["v"].shape == (81, len(got["families"]), 2)
    err = steps["pos_error"][np.isfinite(steps["pos_error"])]
    assert err.max() == pytest.approx(rep["error_bound"]["max"], rel=1e-12)
    with pytest.raises(ValueError, match="V: expected a finite number > 0"):
        relsafe.replay(log, V=-1.0)


def test_replay_of_unicycles_matches_the_command_line(tmp_path, source_dir, cli):
    path = str(source_dir / SCENARIO)
    cli("simulate", path, "--set", SHORT[0], "--set", "model={kind: unicycle, offset: 0.1}", "--variant", "prop2",
        "--runs", 1, "--log", "--no-plots", "--quiet", "--out", tmp_path / "sim")
    log = str(tmp_path / "sim" / "prop2" / "logs" / "run_000.uwb.csv")
    for option, args, offset, source in ((None, (), 0.1, "the log's '# unicycle:' line"),
                                         (0.2, ("--unicycle", 0.2), 0.2, "option")):
        got = relsafe.replay(log, unicycle=option)
        out = tmp_path / f"rep_{offset}"
        cli("replay", log, *args, "--no-plots", "--quiet", "--out", out)
        want = read_json(out / "replay.json")
        rep = got["report"]
        for key in ("figures", "figure_rows", "views"):
            want.pop(key)
        robots = rep.pop("options")["robots"]
        assert robots == want.pop("options")["robots"]
        assert robots == {"model": "unicycle", "offset": offset, "offset_source": source}
        assert rep == want
        assert rep["unicycle"]["offset"] == offset
        assert got["steps"]["unicycle"].shape == (rep["rows"], len(got["families"]), 2)
    with pytest.raises(ValueError, match="unicycle: expected the offset l > 0"):
        relsafe.replay(log, unicycle=0.0)
    with pytest.raises(ValueError, match="0 < l < R"):
        relsafe.replay(log, unicycle=5.0)
