"""The planners, the checker, missions and AIS from Python: the same answers as the command line
(the same library underneath), scenarios from dicts, AIS against pyais, bad input named."""

import json
import pathlib
import shutil
import subprocess
import tomllib

import numpy as np
import pytest

from dgpmp2.colregs import check
from dgpmp2.planning import Scenario, plan
from dgpmp2.sim import decode_ais, run_mission

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


def cli(*args):
    """`dgpmp2 ARGS --json` from the workspace's release build (built if it is not there)."""
    exe = ROOT / "target" / "release" / "dgpmp2"
    cmd = [str(exe)] if exe.exists() else [shutil.which("cargo") or "cargo", "run", "-q", "--release", "--"]
    out = subprocess.run(cmd + list(args) + ["--json"], cwd=ROOT, capture_output=True, text=True, check=False)
    return json.loads(out.stdout)


def without_times(d):
    if isinstance(d, dict):
        return {k: without_times(v) for k, v in d.items() if k not in ("timings_ms", "replan_latency_ms", "dense", "support", "log")}
    if isinstance(d, list):
        return [without_times(v) for v in d]
    return d


@pytest.mark.parametrize(
    "path,colregs",
    [("lake.toml", False), ("anchors/p1.toml", False), ("colregs/crossing_timed.toml", True), ("charts/drobak_head_on.toml", True)],
)
def test_plan_is_the_command_lines(path, colregs):
    ours = plan(Scenario.from_file(SCENARIOS / path), colregs=colregs)
    theirs = cli("plan", f"scenarios/{path}", *(["--colregs"] if colregs else []), "--allow-infeasible")
    assert without_times(ours) == without_times(theirs)
    dense, support = ours["dense"], ours["support"]
    assert dense.shape[1] == 5 and support.shape == (ours["support_states"], 5)
    assert np.all(np.diff(dense[:, 0]) > 0)
    # the path length is the dense trajectory's
    assert np.sum(np.hypot(*np.diff(dense[:, 1:3], axis=0).T)) == pytest.approx(ours["path_length_m"], rel=1e-6)


def test_a_dict_is_the_file():
    spec = tomllib.loads((SCENARIOS / "colregs" / "head_on.toml").read_text())
    from_dict = plan(Scenario.from_dict(spec, base_dir=str(SCENARIOS / "colregs"), name="colregs-head-on"), colregs=True)
    from_file = plan(Scenario.from_file(SCENARIOS / "colregs" / "head_on.toml"), colregs=True)
    assert without_times(from_dict) == without_times(from_file)
    np.testing.assert_array_equal(from_dict["dense"], from_file["dense"])


def test_the_checker_on_a_plan_and_on_a_straight_line():
    s = Scenario.from_file(SCENARIOS / "colregs" / "crossing_timed.toml")
    r = plan(s, colregs=True)
    verdicts = check(r["dense"], s)["verdicts"]
    assert [v["encounter"] for v in verdicts] == [t["encounter"] for t in r["targets"]]
    assert [v["compliant"] for v in verdicts] == [t["compliant"] for t in r["targets"]]
    # the straight line at cruise speed through the crossing target is not
    start, goal, T = s.start, s.goal, s.total_time_s
    t = np.linspace(0.0, T, 201)
    v = (goal[:2] - start[:2]) / T
    straight = np.column_stack([t, start[0] + v[0] * t, start[1] + v[1] * t, np.full_like(t, v[0]), np.full_like(t, v[1])])
    report = check(straight, s)
    assert not report["compliant"] and report["verdicts"][0]["cpa_m"] < s.targets[0]["safe_radius_m"]


@pytest.mark.parametrize("args", [("colregs/head_on.toml", "wamv", True), ("manoeuvring/give_way_target.toml", "telemetron", True), ("lake.toml", "perfect", False)])
def test_run_mission_is_the_command_lines(args):
    path, model, colregs = args
    ours = run_mission(Scenario.from_file(SCENARIOS / path), model=model, colregs=colregs)
    theirs = cli("sim", f"scenarios/{path}", "--model", model, *(["--colregs"] if colregs else []), "--allow-collision")
    assert without_times(ours) == without_times(theirs)
    log = ours["log"]
    n = len(log["t"])
    assert log["own"].shape == (n, 4) and log["speed_mps"].shape == (n,)
    # the closest approach recomputed from the log: the targets' positions at the same times
    if log["targets"].shape[1]:
        d = np.hypot(*(log["own"][:, None, :2] - log["targets"]).transpose(2, 0, 1))
        assert np.nanmin(d) == pytest.approx(ours["min_separation_m"], abs=0.5)


def test_ais_decodes_as_pyais():
    pyais = pytest.importorskip("pyais")
    path = ROOT / "data" / "ais" / "dma_stream_example.nmea"
    ours, stats = decode_ais(path.read_text())
    assert decode_ais(path)[1] == stats  # a file's path reads the file
    theirs = []
    for msg in pyais.stream.FileReaderStream(str(path)):
        try:
            m = msg.decode()
        except Exception:
            continue
        if m.msg_type in (1, 2, 3, 18, 19, 5, 24):
            theirs.append(m)
    by_key = {}
    for m in theirs:
        by_key.setdefault((m.msg_type, m.mmsi), []).append(m)
    checked = 0
    for o in ours:
        candidates = by_key.get((o["msg_type"], o["mmsi"]))
        assert candidates, o
        m = candidates.pop(0)
        if "lat" in o and o["lat"] is not None and o["msg_type"] in (1, 2, 3, 18, 19):
            assert o["lat"] == pytest.approx(m.lat, abs=1e-5) and o["lon"] == pytest.approx(m.lon, abs=1e-5)
            if o["sog"] is not None:
                assert o["sog"] == pytest.approx(m.speed, abs=0.051)
            checked += 1
        if o["msg_type"] == 5 and o["name"]:
            assert o["name"] == m.shipname.rstrip("@ ").strip()
            assert (o["to_bow"], o["to_stern"]) == (m.to_bow, m.to_stern)
            checked += 1
    assert checked > 1000 and stats["decoded"] == len(ours)
    assert stats["lines"] == 8551


@pytest.mark.parametrize(
    "call,exc,words",
    [
        (lambda: Scenario.from_dict({"map": {"width_m": -1.0, "height_m": 100.0, "cell_m": 1.0}, "start": {"x_m": 1.0, "y_m": 1.0}, "goal": {"x_m": 5.0, "y_m": 5.0}}), ValueError, "width_m"),
        (lambda: Scenario.from_dict({"map": {"width_m": 100.0, "height_m": 100.0, "cell_m": 1.0}}), ValueError, "scenario dict: missing field `start`"),
        (lambda: Scenario.from_dict({"map": {"width_m": 100.0, "height_m": 100.0, "cell_m": 1.0}, "start": {"x_m": float("nan"), "y_m": 0.0}, "goal": {"x_m": 50.0, "y_m": 50.0}}), ValueError, "start"),
        (lambda: Scenario.from_dict({"map": [1, object()]}), TypeError, "is not a TOML value"),
        (lambda: Scenario.from_file(SCENARIOS / "nothing.toml"), ValueError, "nothing.toml"),
        (lambda: plan(Scenario.from_file(SCENARIOS / "lake.toml"), colregs=True, seeds=0), ValueError, "seeds = 0"),
        (lambda: run_mission(Scenario.from_file(SCENARIOS / "lake.toml"), model="boat"), ValueError, "model"),
        (lambda: run_mission(Scenario.from_file(SCENARIOS / "lake.toml"), replan_hz=-2.0), ValueError, "replan"),
        (lambda: run_mission(Scenario.from_file(SCENARIOS / "lake.toml"), interval_s=50.0, horizon_s=40.0), ValueError, "horizon_s"),
        (lambda: check(np.zeros((3, 4)), Scenario.from_file(SCENARIOS / "lake.toml")), ValueError, "shape of trajectory"),
        (lambda: check(np.zeros((3, 5)), Scenario.from_file(SCENARIOS / "lake.toml")), ValueError, "must increase"),
        (lambda: decode_ais(3), TypeError, "a string, a list of strings or a file's path"),
        (lambda: decode_ais(pathlib.Path("/nothing/here.nmea")), OSError, "here.nmea"),
    ],
)
def test_bad_input_is_named(call, exc, words):
    with pytest.raises(exc) as e:
        call()
    assert words in str(e.value)
