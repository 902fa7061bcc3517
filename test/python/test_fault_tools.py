"""The verdicts of tools/soak and tools/fault_table (the scripts that run a live graph: their
own runs are test/ros/soak.test and docs/faults.md): a death, a memory change beyond the
tolerance, a stuck goal or a missing reaction each fail."""

import importlib.machinery
import importlib.util
import os
import subprocess
import sys
from types import SimpleNamespace

import pytest

from conftest import REPO

TOOLS = os.path.join(REPO, "tools")


def _load(name):
    sys.path.insert(0, TOOLS)
    loader = importlib.machinery.SourceFileLoader(f"rl2_tool_{name}", os.path.join(TOOLS, name))
    spec = importlib.util.spec_from_loader(loader.name, loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def soak():
    return _load("soak")


@pytest.fixture(scope="module")
def fault_table():
    return _load("fault_table")


def _run(soak, deaths=(), ref=None, end=None, goals=None, sim=300.0):
    a = soak.parse_args(["--duration", "300", "--warmup", "60"])
    run = SimpleNamespace(ref_rss=ref if ref is not None else {"/a": 1000, "/b": 2000},
                          end_rss=end if end is not None else {"/a": 1050, "/b": 2000},
                          goals=goals if goals is not None else [{"outcome": "SUCCEEDED", "defined": True}],
                          sim_elapsed=sim, watch=SimpleNamespace(deaths=list(deaths)))
    return soak.verdict(a, run, [])


def test_soak_passes_a_quiet_run(soak):
    nodes, outcomes, checks = _run(soak)
    assert all(checks.values()), checks
    assert nodes["/a"]["change"] == pytest.approx(0.05) and outcomes == {"SUCCEEDED": 1}


def test_soak_fails_on_growth_a_death_a_stuck_goal_or_a_short_run(soak):
    assert not _run(soak, end={"/a": 1101, "/b": 2000})[2]["memory_within_tolerance"]
    assert not _run(soak, deaths=[{"node": "/a"}])[2]["no_node_died"]
    assert not _run(soak, goals=[{"outcome": "STUCK", "defined": False}])[2]["every_goal_defined"]
    assert not _run(soak, goals=[])[2]["every_goal_defined"]
    assert not _run(soak, sim=200.0)[2]["ran_the_duration"]


def test_soak_lists_a_late_node_without_comparing_it(soak):
    nodes, _, checks = _run(soak, ref={"/a": 1000}, end={"/a": 1000, "/late": 5000})
    assert nodes["/late"]["within"] is None and checks["memory_within_tolerance"]


def test_graph_watch_tells_deaths_from_busy_nodes(soak, monkeypatch):
    gone = subprocess.Popen(["true"])
    gone.wait()
    alive = os.getpid()
    watch = soak.GraphWatch(None, {"/busy": alive, "/respawned": alive, "/gone": gone.pid})
    monkeypatch.setattr(soak, "node_pids", lambda master, skip=(): {"/busy": None, "/respawned": 1, "/late": 7})
    watch.poll(10.0)
    watch.poll(12.0)  # counted once
    assert sorted(d["node"] for d in watch.deaths) == ["/gone", "/respawned"]
    assert watch.pids["/respawned"] == 1 and watch.pids["/late"] == 7


def _sensor(**kw):
    rec = {"expected": "stop+recover", "time_to_stop_s": 1.2, "first_zero_cmd_s": 1.1, "first_zero_raw_cmd_s": 0.1,
           "time_to_drive_again_s": 0.5, "recovered": True, "min_speed_during": 0.0, "goal_state_after": "ACTIVE"}
    rec.update(kw)
    return rec


def test_fault_table_judges_sensor_faults(fault_table):
    ok, words = fault_table.judge(_sensor())
    assert ok and "stopped after 1.2 s" in words
    assert not fault_table.judge(_sensor(time_to_stop_s=None))[0]  # drove on through a NaN scan
    assert not fault_table.judge(_sensor(recovered=False, time_to_drive_again_s=None))[0]
    assert fault_table.judge(_sensor(expected="recover", time_to_stop_s=None, respawned_s=0.6))[0]
    assert not fault_table.judge(_sensor(expected="recover", respawned_s=None))[0]  # not respawned
    assert not fault_table.judge(_sensor(expected="recover", clock_advanced_while_paused_s=0.4))[0]


def test_fault_table_judges_goals_and_models(fault_table):
    goal = {"expected": "aborted", "goal_state_after": "ABORTED", "goal_text": "goal (1, 2) is outside the map",
            "time_to_end_s": 0.1, "time_to_stop_s": 1.3}
    assert fault_table.judge(goal)[0]
    assert not fault_table.judge({**goal, "goal_text": ""})[0]
    assert not fault_table.judge({**goal, "goal_state_after": "ACTIVE"})[0]
    model = {"expected": "refused", "manager_survived": True, "probe_nodes_left": [], "robot_drove_on": True,
             "probes": [{"probe": "nodelet", "exit_code": None, "wall_s": 3.0, "message": "weights file 'x' ..."},
                        {"probe": "node", "exit_code": 1, "wall_s": 3.0, "message": "weights file 'x' ..."}]}
    assert fault_table.judge(model)[0]
    assert not fault_table.judge({**model, "manager_survived": False})[0]
    assert not fault_table.judge({**model, "probes": [{**model["probes"][1], "exit_code": 0}]})[0]
    assert not fault_table.judge({**model, "probes": [{**model["probes"][1], "message": ""}]})[0]
    table = fault_table.markdown([{**goal, "fault": "goal_outside_map", "injected": "goal", "as_expected": True,
                                   "reaction": "ABORTED", "messages": []}], {"command": "tools/fault_table"})
    assert "| goal_outside_map | goal | ABORTED | 1.3 |" in table and "`tools/fault_table`" in table


def _contact(t, kind="wall", other=-1, by_robot=True):
    stamp = SimpleNamespace(to_sec=lambda: t)
    return SimpleNamespace(header=SimpleNamespace(stamp=stamp), kind=kind, other=other, by_robot=by_robot,
                           position=SimpleNamespace(x=1.0, y=2.0))


def test_soak_counts_a_contact_once_over_its_steps_with_its_fault_and_localization(soak):
    # the simulator reports every 0.1 s step in contact: a run of steps is one contact, a gap
    # over CONTACT_GAP starts another; the kind and fault are the first step's
    run = SimpleNamespace(collisions=0, contacts=[], in_contact={}, truth=(0.0, 0.0), estimate=(0.1, 0.0))
    for t in (10.0, 10.1, 10.2, 10.3):  # one wall contact of four steps, robot-at-fault
        soak.Soak.on_collision(run, _contact(t))
    soak.Soak.on_collision(run, _contact(10.2, "pedestrian", 7, by_robot=False))  # a person, meanwhile
    soak.Soak.on_collision(run, _contact(10.3, "pedestrian", 7, by_robot=True))  # the same contact going on
    run.estimate = (2.0, 0.0)  # lost by 2 m from here on
    soak.Soak.on_collision(run, _contact(12.0))  # the wall again after a gap: a second contact
    assert run.collisions == 7 and len(run.contacts) == 3
    assert [c["fault"] for c in run.contacts] == ["robot", "person", "robot"]
    assert run.contacts[0]["localization_error_m"] == pytest.approx(0.1)
    assert soak.Soak.contact_summary(run) == {"wall, robot-at-fault": [2, 1], "pedestrian, person-at-fault": [1, 1]}
