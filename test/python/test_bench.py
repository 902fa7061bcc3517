"""rl2.eval.bench: episode specs, determinism, statistics, the table and the plots from a tiny run."""

import json
import math
import os

import numpy as np
import pytest

from rl2.eval import bench
from rl2.eval.bench import BENCH_SEED_BASE, DEV_SEED_BASE, Spec, init_worker, markdown_table, run_spec, specs, summarize
from rl2.sim.episode import PfLocalization


def test_specs_share_seeds_across_methods_and_densities_and_reject_bad_input():
    js = specs(["baseline", "rl2"], ["corridor", "airport"], [100, 150], 3)
    assert len(js) == 2 * 2 * 2 * 3
    seeds = {(j.method, j.scenario, j.pedestrians): [] for j in js}
    for j in js:
        seeds[(j.method, j.scenario, j.pedestrians)].append(j.seed)
    assert all(v == [BENCH_SEED_BASE, BENCH_SEED_BASE + 1, BENCH_SEED_BASE + 2] for v in seeds.values())
    with pytest.raises(ValueError, match="unknown methods"):
        specs(["dwa"], ["corridor"], [100], 1)
    with pytest.raises(ValueError, match="unknown scenarios"):
        specs(["rl"], ["mall"], [100], 1)
    with pytest.raises(ValueError):
        specs(["rl"], ["corridor"], [100], 0)


def test_same_seed_same_outcome_same_path():
    init_worker(None)
    spec = Spec("baseline", "supermarket", 20, DEV_SEED_BASE + 3, 20.0)
    a, ta = run_spec(spec)
    b, tb = run_spec(spec)
    a.pop("wall_s"), b.pop("wall_s")
    assert a == b
    assert ta.shape == tb.shape and len(ta) >= 10 and np.array_equal(ta, tb)
    assert a["path_length"] > 1.0  # it drove
    # another seed is another episode
    c, tc = run_spec(Spec("baseline", "supermarket", 20, DEV_SEED_BASE + 4, 20.0))
    assert not (len(tc) == len(ta) and np.array_equal(tc, ta))


def test_rl_methods_need_a_model():
    init_worker(None)
    with pytest.raises(RuntimeError, match="model"):
        run_spec(Spec("rl", "corridor", 0, DEV_SEED_BASE, 5.0))


def test_every_method_has_its_planner_and_rl2_runs_under_the_crowd_shield():
    model = os.path.join(os.path.dirname(__file__), "..", "..", "models", "ppo", "model.pt")
    init_worker(model)
    for method, (planner, recovery) in bench.METHODS.items():
        assert planner in bench._FACTORIES, method
        assert recovery.split(":")[0] in ("none", "rotate", "rl2"), method
    assert bench.METHODS["rl2"] == ("rl-crowd", "rl2") and bench.METHODS["rl"] == ("rl", "none")
    row, tr = run_spec(Spec("rl2", "supermarket", 20, DEV_SEED_BASE, 8.0))
    assert row["method"] == "rl2" and row["path_length"] > 1.0 and len(tr) >= 5


def _rows():
    rows = []
    for i in range(10):
        rows.append({"method": "rl2", "scenario": "corridor", "pedestrians": 100, "seed": i,
                     "outcome": "success" if i < 8 else "lost", "time": 50.0, "path_length": 40.0,
                     "speed": 0.8 if i < 8 else 0.3, "recoveries": 1, "recovery_time": 2.0})
        rows.append({"method": "baseline", "scenario": "corridor", "pedestrians": 100, "seed": i,
                     "outcome": "frozen" if i < 5 else "success", "time": 100.0, "path_length": 20.0,
                     "speed": 0.5, "recoveries": 0, "recovery_time": 0.0})
    return rows


def test_summary_rates_intervals_and_paper_layout_table():
    s = summarize(_rows())
    d = s["rl2/corridor/100"]
    assert d["episodes"] == 10 and d["success"]["rate"] == 0.8 and d["lost"]["rate"] == 0.2
    assert d["success"]["lo"] == pytest.approx(0.4902, abs=1e-3) and d["success"]["hi"] == pytest.approx(0.9433, abs=1e-3)
    assert d["velocity"] == pytest.approx(0.8)  # successful runs only
    assert s["baseline/corridor/100"]["frozen"]["rate"] == 0.5
    md = markdown_table(s, 100)
    lines = md.splitlines()
    assert lines[0].startswith("| method | corridor Lost | corridor Frozen | corridor Success | corridor Velocity")
    # methods in the paper's order: baseline first, then rl2
    assert lines[2].startswith("| baseline |") and lines[3].startswith("| rl2 |")
    assert "| 80 (49–94) |" in lines[3] and "0.80" in lines[3]
    with pytest.raises(ValueError):
        markdown_table(s, 250)


def test_collisions_are_split_by_fault():
    rows = _rows()
    for i, by_robot in enumerate((True, False, False, "True", "False")):  # bools in-process, text from a CSV
        rows.append({"method": "rl", "scenario": "airport", "pedestrians": 100, "seed": i, "outcome": "collision",
                     "collision_by_robot": by_robot, "time": 10.0, "path_length": 5.0, "speed": 0.5,
                     "recoveries": 0, "recovery_time": 0.0})
    for i in range(5, 10):
        rows.append({"method": "rl", "scenario": "airport", "pedestrians": 100, "seed": i, "outcome": "success",
                     "collision_by_robot": False, "time": 10.0, "path_length": 5.0, "speed": 0.5,
                     "recoveries": 0, "recovery_time": 0.0})
    s = summarize(rows)
    d = s["rl/airport/100"]
    assert d["collision"]["rate"] == 0.5
    assert d["collision_robot"]["rate"] == 0.2 and d["collision_person"]["rate"] == 0.3
    assert s["rl2/corridor/100"]["collision_robot"]["rate"] == 0.0  # no collisions: known, zero
    line = [ln for ln in markdown_table(s, 100).splitlines() if ln.startswith("| rl |")][0]
    assert "| 50 (24–76) | 20 / 30 |" in line
    # a file that does not say who was at fault gives no split rather than a wrong one
    for r in rows:
        r.pop("collision_by_robot", None)
    s = summarize(rows)
    assert s["rl/airport/100"]["collision_robot"] is None
    assert "| 50 (24–76) | – |" in markdown_table(s, 100)


def test_tiny_run_writes_table_csv_json_and_plots(tmp_path):
    out = tmp_path / "b"
    rc = bench.main(["--methods", "baseline", "--scenarios", "supermarket", "--pedestrians", "10,20",
                     "--episodes", "2", "--max-time", "15", "--workers", "1", "--out", str(out), "--progress", "false"])
    assert rc == 0
    for f in ("episodes.csv", "episodes.json", "summary.json", "table.md", "sweep.png", "trajectories.png",
              "trajectories.npz"):
        assert (out / f).stat().st_size > 0, f
    doc = json.loads((out / "episodes.json").read_text())
    assert len(doc["episodes"]) == 4 and doc["meta"]["episodes_per_s"] > 0
    assert doc["meta"]["seeds"] == f"{BENCH_SEED_BASE}..{BENCH_SEED_BASE + 1}"
    table = (out / "table.md").read_text()
    assert "10 pedestrians" in table and "20 pedestrians" in table and "| baseline |" in table
    cells = json.loads((out / "summary.json").read_text())["cells"]
    assert set(cells) == {"baseline/supermarket/10", "baseline/supermarket/20"}
    z = np.load(out / "trajectories.npz")
    assert len(z.files) == 4 and z["ep_0"].shape[1] == 6
    # every results file says where it came from (rl2.provenance), the CSV in its sidecar
    prov = doc["provenance"]
    assert prov["argv"][:3] == ["python", "-m", "rl2.eval.bench"] and "--pedestrians 10,20" in prov["command"]
    assert len(prov["code_fingerprint"]) == 64 and isinstance(prov["git_dirty"], bool) and prov["machine"]["cpu"]
    assert json.loads((out / "summary.json").read_text())["provenance"] == prov
    side = json.loads((out / "episodes.csv.provenance.json").read_text())
    assert side["file"] == "episodes.csv" and side["provenance"] == prov and side["meta"]["seeds"]
    assert doc["meta"]["model_sha256"] == "" and len(doc["meta"]["code_sha256"]) == 64  # the resume check's
    assert f"code fingerprint {prov['code_fingerprint']}" in table and f"`{prov['command']}`" in table
    from PIL import Image
    assert json.loads(Image.open(out / "sweep.png").text["Comment"].split(" ", 2)[2]) == prov
    # the PNGs are images with content (not blank)
    import matplotlib.image as mpimg
    img = mpimg.imread(out / "sweep.png")
    assert img.shape[0] > 100 and img[..., :3].std() > 0.05


def test_ray_executor_runs_the_same_episodes_as_local_processes():
    ray = pytest.importorskip("ray")  # setup.sh installs it; the skip only serves other setups
    jobs = [Spec("baseline", "supermarket", 10, DEV_SEED_BASE + i, 8.0) for i in range(3)]
    try:
        got = sorted(bench.run_ray(jobs, "", None, progress=False, chunk=2), key=lambda x: x[0])
    finally:
        ray.shutdown()
    local = sorted(bench.run_process(jobs, 1, None, progress=False), key=lambda x: x[0])
    assert [i for i, _, _ in got] == [0, 1, 2]
    for (_, a, ta), (_, b, tb) in zip(got, local):
        a.pop("wall_s"), b.pop("wall_s")
        assert a == b and np.array_equal(ta, tb)


def test_kidnap_runs_report_relocalization():
    init_worker(None)
    spec = Spec("baseline", "supermarket", 0, DEV_SEED_BASE, 40.0, kidnap=(5.0, 4.0))
    row, _ = run_spec(spec)
    assert row["recoveries"] >= 1 and 0 <= row["relocalized_after"] < 20.0
    s = summarize([row])
    assert s["baseline/supermarket/0"]["relocalized"]["rate"] == 1.0
    assert "Re-localized" in markdown_table(s, 0)
    with pytest.raises(ValueError, match="kidnap"):
        specs(["baseline"], ["corridor"], [0], 1, kidnap=(5.0, -1.0))


def test_resume_runs_only_the_missing_episodes_and_matches_a_full_run(tmp_path):
    args = ["--methods", "baseline", "--scenarios", "supermarket", "--pedestrians", "10", "--max-time", "8",
            "--workers", "1", "--progress", "false"]
    full = tmp_path / "full"
    assert bench.main(args + ["--episodes", "3", "--out", str(full)]) == 0
    part = tmp_path / "part"
    assert bench.main(args + ["--episodes", "2", "--out", str(part)]) == 0
    # an interrupted run: the partial log ends with a torn line
    with open(part / bench.PARTIAL, "a") as f:
        f.write('{"key": "torn')
    assert bench.main(args + ["--episodes", "3", "--out", str(part), "--resume"]) == 0
    meta = json.loads((part / "episodes.json").read_text())["meta"]
    assert meta["resumed_episodes"] == 2 and meta["episodes"] == 3
    assert "--episodes 2" in meta["resumed_from"]["command"]  # the kept episodes' run's provenance
    assert "torn" not in (part / bench.PARTIAL).read_text()
    assert bench.main(args + ["--episodes", "3", "--out", str(part), "--resume"]) == 0  # nothing left to run
    meta = json.loads((part / "episodes.json").read_text())["meta"]
    assert meta["resumed_episodes"] == 3 and "--episodes 2" in meta["resumed_from"]["command"]

    def rows(d):
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in json.loads((d / "episodes.json").read_text())["episodes"]]
    assert rows(part) == rows(full)
    # a log written with another model, or by other code, is refused, not mixed in
    log = (part / bench.PARTIAL).read_text().split("\n")
    header = json.loads(log[0])
    assert header["code_sha256"] == bench.code_sha256()
    for bad in ({**header, "model_sha256": "0" * 64}, {**header, "code_sha256": "0" * 64},
                {"model_sha256": header["model_sha256"]}):
        log[0] = json.dumps(bad)
        (part / bench.PARTIAL).write_text("\n".join(log))
        with pytest.raises(SystemExit):
            bench.main(args + ["--episodes", "3", "--out", str(part), "--resume"])


def test_eta_c_override_reaches_the_switcher_and_is_part_of_the_episode_key(monkeypatch):
    with pytest.raises(ValueError, match="eta_c"):
        bench.specs(["baseline"], ["corridor"], [10], 1, eta_c=-1.0)
    a, b = bench.specs(["baseline"], ["corridor"], [10], 1)[0], bench.specs(["baseline"], ["corridor"], [10], 1, eta_c=0.4)[0]
    assert bench.spec_key(a) != bench.spec_key(b)  # a resume log never mixes the two
    seen = []
    real = bench.run_episode  # the episode run_spec calls

    def spy(*args, **kw):
        seen.append(kw.get("switcher_settings"))
        return real(*args, **kw)
    monkeypatch.setattr(bench, "run_episode", spy)
    bench.init_worker(None)
    bench.run_spec(bench.Spec("baseline", "corridor", 5, bench.DEV_SEED_BASE, 3.0, None, 0.4))
    assert seen[-1] is not None and seen[-1].eta_c == 0.4


def test_switcher_overrides_reach_the_switcher_and_are_part_of_the_episode_key(monkeypatch):
    with pytest.raises(ValueError, match="unknown mode switcher"):
        bench.specs(["baseline"], ["corridor"], [10], 1, switcher={"etta": 1.5})
    with pytest.raises(ValueError, match="eta"):
        bench.specs(["baseline"], ["corridor"], [10], 1, switcher={"eta": -1.0})
    with pytest.raises(ValueError, match="eta_rc"):  # eta_rc must stay below eta_c
        bench.specs(["baseline"], ["corridor"], [10], 1, switcher={"eta_rc": 0.3})
    plain = bench.specs(["baseline"], ["corridor"], [10], 1)[0]
    (low,) = bench.specs(["baseline"], ["corridor"], [10], 1, switcher={"eta": 1.5})
    assert bench.spec_key(plain) != bench.spec_key(low)
    assert "switcher" not in json.loads(bench.spec_key(plain))  # default episodes keep their earlier keys
    assert bench.switcher_settings(None) is None
    both = bench.switcher_settings(0.4, low.switcher)
    assert (both.eta, both.eta_c, both.eta_rc) == (1.5, 0.4, 0.08)
    seen = []
    real = bench.run_episode  # the episode run_spec calls

    def spy(*args, **kw):
        seen.append(kw.get("switcher_settings"))
        return real(*args, **kw)
    monkeypatch.setattr(bench, "run_episode", spy)
    bench.init_worker(None)
    bench.run_spec(bench.Spec("baseline", "corridor", 5, bench.DEV_SEED_BASE, 3.0, switcher=(("eta", 1.5),)))
    assert seen[-1] is not None and seen[-1].eta == 1.5 and seen[-1].eta_c == 0.2


def test_only_the_privileged_references_read_the_world():
    """The ref- methods are headroom studies: ref-crowd alone takes a knowledge that reads the
    World, and a run that mixes it with a navigation method is refused (the settings would reach
    both); ref-vetoed and ref-oracle-world have no recovery."""
    assert all(m.startswith(bench.REFERENCE_PREFIX) for m in ("ref-vetoed", "ref-oracle-world", "ref-crowd"))
    assert bench.METHODS["ref-crowd"] == (bench.SHIELDED, "none")
    assert bench.METHODS["ref-vetoed"][1] == bench.METHODS["ref-oracle-world"][1] == "none"
    (ref,) = bench.specs(["ref-crowd"], ["corridor"], [10], 1, shield={"knowledge": "true+heading"})
    assert ref.shield == (("knowledge", "true+heading"),)
    with pytest.raises(ValueError, match="ref-crowd"):
        bench.specs(["rl2", "ref-crowd"], ["corridor"], [10], 1, shield={"knowledge": "true+heading"})
    assert bench.shield_settings((("knowledge", "true"),), allow_privileged=True).privileged()
    with pytest.raises(ValueError, match="reads the simulator's people"):
        bench.shield_settings((("knowledge", "true"),))
    # on the command line "knowledge=true" reads as a YAML boolean: it is still the name "true"
    given = bench.parse_assignments("knowledge=true")
    assert given == {"knowledge": True}
    assert bench.shield_settings(tuple(given.items()), allow_privileged=True).knowledge == "true"


def test_a_privileged_reference_runs_an_episode_on_a_crowd_variant():
    init_worker(os.path.join(os.path.dirname(__file__), "..", "..", "models", "ppo", "model.pt"))
    row, _ = run_spec(Spec("ref-vetoed", "corridor", 20, DEV_SEED_BASE, 6.0, localization="truth", crowd="orca"))
    assert row["method"] == "ref-vetoed" and row["crowd"] == "orca" and row["path_length"] > 1.0
    assert row["recoveries"] == 0


def test_shield_overrides_reach_the_shield_and_are_part_of_the_episode_key():
    with pytest.raises(ValueError, match="unknown crowd shield"):
        bench.specs(["rl2"], ["corridor"], [10], 1, shield={"regard": 1.0})
    with pytest.raises(ValueError, match="robot_regard"):
        bench.specs(["rl2"], ["corridor"], [10], 1, shield={"robot_regard": 2.0})
    with pytest.raises(ValueError, match="knowledge"):
        bench.specs(["rl2"], ["corridor"], [10], 1, shield={"knowledge": "psychic"})
    for k in ("true", "visible+speed", "tracked+intent"):   # the simulator's people: evaluation only
        with pytest.raises(ValueError, match="evaluate_planner"):
            bench.specs(["rl2"], ["corridor"], [10], 1, shield={"knowledge": k})
    with pytest.raises(ValueError, match="need a method with the shield"):
        bench.specs(["baseline", "rl"], ["corridor"], [10], 1, shield={"robot_regard": 1.0})
    plain = bench.specs(["rl2"], ["corridor"], [10], 1)[0]
    base, full = bench.specs(["baseline", "rl2"], ["corridor"], [10], 1, shield={"robot_regard": 1.0})
    assert base.shield == () and full.shield == (("robot_regard", 1.0),)   # only the shielded methods carry them
    assert bench.spec_key(plain) != bench.spec_key(full)
    assert "shield" not in json.loads(bench.spec_key(plain))  # default episodes keep their earlier keys
    assert bench.shield_settings(()) is None
    ranked = bench.shield_settings((("shallow_contact_first", True), ("margin", 0.05)))  # the ranking's flag
    assert ranked.ranking.shallow_contact_first is True and ranked.margin == 0.05
    assert bench.shield_settings((("margin", 0.05),)).ranking.shallow_contact_first is False  # the default
    with pytest.raises(ValueError, match="true or false"):
        bench.shield_settings((("shallow_contact_first", 1.0),))
    passive = bench.shield_settings((("passive_safety", True),)).ranking  # the other ranking flag
    assert passive.passive_safety is True and passive.shallow_contact_first is False
    assert bench.shield_settings((("margin", 0.05),)).ranking.passive_safety is False  # the default
    fitted = bench.shield_settings((("tracker.fit_bodies", True), ("tracker.split_cost", 8), ("tracker.min_points", 3)))
    assert fitted.tracker.fit_bodies is True and fitted.tracker.split_cost == 8.0 and fitted.tracker.min_points == 3
    assert bench.shield_settings((("margin", 0.05),)).tracker.fit_bodies is False  # the default
    assert bench.shield_settings((("heading_spread", 0.5),)).heading_spread == 0.5
    judged = bench.shield_settings((("horizon", 2.0), ("veto_horizon", 1.5)))
    assert judged.horizon == 2.0 and judged.veto_horizon == 1.5 and judged.core().veto_horizon == 1.5
    assert bench.shield_settings((("margin", 0.05),)).veto_horizon == 0.0  # the default: the whole horizon
    with pytest.raises(ValueError, match="veto_horizon must be in"):
        bench.shield_settings((("veto_horizon", 2.5),))  # beyond the default 2 s horizon
    spread = bench.shield_settings((("spread_rate", 0.15),))
    assert spread.spread_rate == 0.15 and spread.core().spread_rate == 0.15
    with pytest.raises(ValueError, match="spread_rate must be >= 0"):
        bench.shield_settings((("spread_rate", -0.1),))
    assert bench.shield_settings((("margin", 0.05),)).heading_spread == 0.0  # the default
    with pytest.raises(ValueError, match="heading_spread must be in"):
        bench.shield_settings((("heading_spread", -0.5),))
    for bad, message in (((("tracker.fit_bodies", 1),), "true or false"), ((("tracker.min_points", 2.5),), "integer"),
                         ((("tracker.gate", "wide"),), "a number"), ((("tracker.speed", 1.0),), "unknown"),
                         ((("tracker.gate", -1.0),), "gate must be positive")):
        with pytest.raises(ValueError, match=message):
            bench.shield_settings(bad)
    model = os.path.join(os.path.dirname(__file__), "..", "..", "models", "ppo", "model.pt")
    bench.init_worker(model)
    built = []
    real = bench._FACTORIES["rl-crowd"]
    try:
        bench._FACTORIES["rl-crowd"] = lambda settings=None: built.append(settings) or real(settings)
        bench.run_spec(bench.Spec("rl2", "corridor", 5, bench.DEV_SEED_BASE, 2.0, shield=full.shield))
        bench.run_spec(bench.Spec("rl2", "corridor", 5, bench.DEV_SEED_BASE, 2.0))
    finally:
        bench._FACTORIES["rl-crowd"] = real
    assert built[0].robot_regard == 1.0 and built[0].horizon == 2.0 and built[1] is None
    assert real(built[0]).shield_settings.robot_regard == 1.0 and real().shield_settings.robot_regard == 0.0


def test_repeated_set_flags_are_joined_and_a_name_given_twice_is_refused(capsys):
    base = ["--methods", "rl2", "--scenarios", "corridor", "--episodes", "1", "--progress", "false"]
    with pytest.raises(SystemExit):  # both flags are read: the second names horizon again
        bench.main(base + ["--shield-set", "horizon=2", "--shield-set", "veto_horizon=1,horizon=3"])
    assert "horizon is given twice" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # joined, the veto horizon is judged against the first flag's horizon
        bench.main(base + ["--shield-set", "horizon=2", "--shield-set", "veto_horizon=2.5"])
    assert "veto_horizon must be in [0, horizon = 2" in capsys.readouterr().err


def test_localizer_overrides_reach_the_filter_and_are_part_of_the_episode_key(monkeypatch):
    assert bench.parse_assignments("do_beamskip=false, beam_skip_distance=0.4") == \
        {"do_beamskip": False, "beam_skip_distance": 0.4}
    for bad in ("do_beamskip", "=1"):
        with pytest.raises(ValueError, match="NAME=VALUE"):
            bench.parse_assignments(bad)
    with pytest.raises(ValueError, match="do_beamskip is given twice"):
        bench.parse_assignments("do_beamskip=false,do_beamskip=true")
    with pytest.raises(ValueError, match="unknown localizer parameter"):
        bench.specs(["baseline"], ["corridor"], [10], 1, localizer={"no_such": 1})
    a = bench.specs(["baseline"], ["corridor"], [10], 1)[0]
    b = bench.specs(["baseline"], ["corridor"], [10], 1, localizer={"do_beamskip": False})[0]
    assert bench.spec_key(a) != bench.spec_key(b) and b.localizer == (("do_beamskip", False),)
    seen = []
    real = PfLocalization.__init__

    def spy(self, *args, **kw):
        real(self, *args, **kw)
        seen.append(self.settings.do_beamskip)
    monkeypatch.setattr(PfLocalization, "__init__", spy)
    bench.init_worker(None)
    bench.run_spec(bench.Spec("baseline", "corridor", 5, bench.DEV_SEED_BASE, 2.0, localizer=b.localizer))
    bench.run_spec(bench.Spec("baseline", "corridor", 5, bench.DEV_SEED_BASE, 2.0))
    assert seen == [False, True]  # the override, then config/localizer.yaml's beam skipping


def test_navigation_overrides_reach_costmap_and_dwa_and_are_part_of_the_episode_key(monkeypatch):
    with pytest.raises(ValueError, match="not a costmap parameter"):
        bench.specs(["baseline"], ["corridor"], [10], 1, navigation={"costmap/no_such": 1})
    with pytest.raises(ValueError, match="footprint_padding"):
        bench.specs(["baseline"], ["corridor"], [10], 1, navigation={"costmap/footprint_padding": -0.1})
    a = bench.specs(["baseline"], ["corridor"], [10], 1)[0]
    b = bench.specs(["baseline"], ["corridor"], [10], 1,
                    navigation={"costmap/footprint_padding": 0.07, "dwa/occdist_scale": 0.5})[0]
    assert bench.spec_key(a) != bench.spec_key(b)
    assert b.navigation == (("costmap/footprint_padding", 0.07), ("dwa/occdist_scale", 0.5))
    seen = []
    real_nav, real_dwa = bench.run_episode, bench.DwaLocalPlanner

    def spy_episode(*args, navigation=None, **kw):
        seen.append(None if navigation is None else navigation.costmap.costmap.footprint_padding)
        return real_nav(*args, navigation=navigation, **kw)

    def spy_dwa(settings):
        seen.append(settings.occdist_scale)
        return real_dwa(settings)
    monkeypatch.setattr(bench, "run_episode", spy_episode)
    monkeypatch.setattr(bench, "DwaLocalPlanner", spy_dwa)
    bench.init_worker(None)
    bench.run_spec(bench.Spec("baseline", "corridor", 5, bench.DEV_SEED_BASE, 2.0, navigation=b.navigation))
    bench.run_spec(bench.Spec("baseline", "corridor", 5, bench.DEV_SEED_BASE, 2.0))
    assert seen[:2] == [0.07, 0.5] and seen[2] is None  # the overrides, then config/navigation.yaml


def test_static_contacts_are_listed_with_their_localization_error():
    row = dict(method="baseline", scenario="airport", pedestrians=100, seed=7, time=5.5, outcome="collision",
               collision_with="wall", collision_by_robot=True, loc_error=0.12)
    others = [dict(row, collision_with="pedestrian"), dict(row, outcome="success", collision_with="")]
    assert bench.static_contacts(others) == []
    assert "none" in bench.static_contacts_text(others)
    hits = bench.static_contacts([row, *others, dict(row, seed=8, loc_error="")])
    assert [(h["seed"], h["loc_error"]) for h in hits] == [(7, 0.12), (8, None)]
    text = bench.static_contacts_text([row])
    assert "seed 7" in text and "0.12 m" in text and "crowd" not in text
    assert "100 pedestrians, crowd orca, seed 7" in bench.static_contacts_text([dict(row, crowd="orca")])
    assert hits[0]["crowd"] == "default"


def test_a_users_scenario_file_runs_and_bad_ones_name_the_file(tmp_path):
    from rl2.sim.scenario import MAP_DIR, SCENARIO_DIR
    text = open(os.path.join(SCENARIO_DIR, "corridor.yaml")).read()
    mine = tmp_path / "my_corridor.yaml"
    mine.write_text(text.replace("map: corridor", f"map: {os.path.join(MAP_DIR, 'corridor.yaml')}"))
    js = specs(["baseline"], [str(mine)], [5], 1, max_time=2.0)
    assert js[0].scenario == str(mine)
    init_worker(None)
    row, _ = run_spec(js[0])
    assert row["scenario"] == str(mine) and row["outcome"] == "timeout"
    summary = summarize([row, dict(row, scenario="corridor")])
    assert bench.scenario_order(summary.values()) == ["corridor", str(mine)]
    assert str(mine) in markdown_table(summary, 5)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("pedestrians: 100", "pedestrians: many"))
    with pytest.raises(ValueError, match="bad.yaml"):
        specs(["baseline"], [str(bad)], [5], 1)
    with pytest.raises(ValueError, match="not found"):
        specs(["baseline"], [str(tmp_path / "none.yaml")], [5], 1)
    with pytest.raises(ValueError, match="unknown scenarios"):
        specs(["baseline"], ["mall"], [5], 1)


def test_validation_and_dev_seeds_are_not_the_tables():
    t = bench.specs(["baseline"], ["corridor"], [10], 1000)
    for base in (bench.VALIDATION_SEED_BASE, bench.DEV_SEED_BASE):
        v = bench.specs(["baseline"], ["corridor"], [10], 1000, seed_base=base)
        assert [s.seed for s in v][:3] == [base + i for i in range(3)]
        assert not {s.seed for s in v} & {s.seed for s in t}
    assert bench.SEED_BASES == {"bench": bench.BENCH_SEED_BASE, "validation": bench.VALIDATION_SEED_BASE,
                                "dev": bench.DEV_SEED_BASE}


def test_code_fingerprint_covers_the_parameter_files(tmp_path, monkeypatch):
    """A changed config/*.yaml (a localizer parameter) or module of any subpackage must change the
    resume fingerprint."""
    import shutil
    pkg = tmp_path / "src" / "rl2"
    src = os.path.dirname(os.path.dirname(bench.__file__))  # the package, every subpackage
    shutil.copytree(src, pkg, ignore=shutil.ignore_patterns("__pycache__", "*.so"))
    shutil.copytree(os.path.join(src, "..", "..", "config"), tmp_path / "config")
    monkeypatch.setattr(bench, "__file__", str(pkg / "eval" / "bench.py"))
    before = bench.code_sha256()
    with open(tmp_path / "config" / "localizer.yaml", "a") as f:
        f.write("\nbeam_skip_distance: 0.4\n")
    changed = bench.code_sha256()
    assert changed != before
    with open(pkg / "nav" / "navigator.py", "a") as f:  # a subpackage's module
        f.write("\n# changed\n")
    assert bench.code_sha256() != changed


def test_code_fingerprint_covers_the_core_library(tmp_path):
    """The compiled module links librl2_core.so dynamically: a change in the core (git bf6ceac's
    pedestrian field) left _core's own file, and so the fingerprint, unchanged. The libraries
    the process loaded are hashed too."""
    from rl2 import _core  # noqa: F401  (loads librl2_core.so)
    libs = bench.rl2_libraries()
    assert any(os.path.basename(p).startswith("librl2_core") for p in libs), libs
    maps = tmp_path / "maps"
    fake = tmp_path / "librl2_core.so"
    fake.write_bytes(b"core")
    maps.write_text(f"7f00-7f01 r-xp 00000000 08:01 1234 {fake}\n7f01-7f02 rw-p 00000000 00:00 0\n"
                    f"7f02-7f03 r-xp 00000000 08:01 99 /usr/lib/libm.so.6\n")
    assert bench.rl2_libraries(str(maps)) == [str(fake)]
    assert bench.rl2_libraries(str(tmp_path / "missing")) == []


def test_reference_settings_reach_the_world_model_oracle_only():
    """--reference-set gives the privileged references' world-model oracle its settings (a headroom
    study's horizon): typed as OracleSettings, carried only by ref-vetoed and ref-oracle-world, part of
    their episode key, and refused when unknown, badly typed, or with no such method in the run."""
    from rl2.learn.oracle_planner import world_model_settings
    assert world_model_settings().horizon == 1.0 and world_model_settings(horizon=2).horizon == 2.0
    assert world_model_settings(v_samples=3).v_samples == 3
    with pytest.raises(ValueError, match="unknown oracle settings"):
        world_model_settings(horizn=2.0)
    with pytest.raises(ValueError, match="v_samples must be an integer"):
        world_model_settings(v_samples=2.5)
    with pytest.raises(ValueError, match="horizon must be a number"):
        world_model_settings(horizon="long")
    with pytest.raises(ValueError, match="horizon"):
        world_model_settings(horizon=0.05)
    with pytest.raises(ValueError, match="world_model"):
        world_model_settings(world_model=False)
    rl2, vet, orc = specs(["rl2", "ref-vetoed", "ref-oracle-world"], ["corridor"], [10], 1, reference={"horizon": 2.0})
    assert rl2.reference == () and vet.reference == orc.reference == (("horizon", 2.0),)
    assert bench.spec_key(vet) != bench.spec_key(specs(["ref-vetoed"], ["corridor"], [10], 1)[0])
    with pytest.raises(ValueError, match="world-model oracle"):
        specs(["rl2"], ["corridor"], [10], 1, reference={"horizon": 2.0})
    with pytest.raises(ValueError, match="unknown oracle"):
        specs(["ref-vetoed"], ["corridor"], [10], 1, reference={"horizn": 2.0})


def test_a_reference_with_a_longer_horizon_runs_an_episode(monkeypatch):
    """The oracle a run_spec builds from the spec's reference settings is the one that drives."""
    from rl2.learn import oracle_planner
    made = []
    real = oracle_planner.OraclePlanner.__init__

    def spy(self, settings=None):
        made.append(settings)
        real(self, settings)

    monkeypatch.setattr(oracle_planner.OraclePlanner, "__init__", spy)
    init_worker(None)
    row, _ = run_spec(Spec("ref-oracle-world", "corridor", 10, DEV_SEED_BASE, 3.0, localization="truth",
                           reference=(("horizon", 1.5),)))
    assert row["method"] == "ref-oracle-world" and row["path_length"] > 0.5
    assert made and all(s is not None and s.horizon == 1.5 and s.world_model for s in made)
