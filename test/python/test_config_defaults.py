"""Each default lives in its settings struct or dataclass: the YAML files under config/ set only
what differs from it (issue 37, point 4). A key whose value equals the default, or that names
nothing, fails here."""

import os

import pytest
import yaml

from conftest import REPO
from rl2 import _core
from rl2.nav import localization, navigation_config
from rl2.nav.recovery_points import RecoveryPointSettings

CONFIG = os.path.join(REPO, "config")


def dump(obj, depth=0):
    """Every public field of a settings object (bound C++ struct or dataclass), nested ones flattened."""
    if isinstance(obj, (bool, int, float, str)) or obj is None:
        return obj
    if depth > 4:
        return repr(obj)
    if isinstance(obj, (tuple, list)):
        return [dump(v, depth + 1) for v in obj]
    out = {}
    for name in dir(obj):
        if name.startswith("_"):
            continue
        v = getattr(obj, name)
        if callable(v):
            continue
        out[name] = dump(v, depth + 1)
    return out


def load(name):
    with open(os.path.join(CONFIG, name)) as f:
        return yaml.safe_load(f) or {}


def leaves(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from leaves(v, f"{prefix}{k}/")
        else:
            yield f"{prefix}{k}", v


def nest(path, value):
    out = {}
    cur = out
    *parents, last = path.split("/")
    for p in parents:
        cur = cur.setdefault(p, {})
    cur[last] = value
    return out


def assert_each_key_changes_something(parse, d, what):
    base = dump(parse({}))
    assert base, f"{what}: the settings dump is empty"
    items = list(leaves(d))
    for key, value in items:
        assert dump(parse(nest(key, value))) != base, f"{what}: {key}: {value!r} is the default; leave it out"


def test_navigation_yaml_sets_only_what_differs():
    d = load("navigation.yaml")
    navigation_config.from_dict(d, "navigation.yaml")  # every name known, every value valid
    assert_each_key_changes_something(lambda x: navigation_config.from_dict(x), d, "navigation.yaml")


def test_local_planner_yaml_sets_only_what_differs():
    d = load("local_planner.yaml")
    unknown = set(d) - set(_core.CONTROLLER_PARAM_NAMES)
    assert not unknown, f"local_planner.yaml: unknown {sorted(unknown)}"
    assert_each_key_changes_something(lambda x: _core.controller_params(x), d, "local_planner.yaml")


def test_localizer_yaml_sets_only_what_differs():
    d = load("localizer.yaml")
    filter_keys = {k: v for k, v in d.items() if k in _core.LOCALIZER_PARAM_NAMES}
    localization.settings_from_dict(d, "localizer.yaml")  # every name known
    assert_each_key_changes_something(lambda x: _core.localizer_params(x), filter_keys, "localizer.yaml")
    # the node's frame names default to rl2/frames.h: the file must not repeat them
    frames = {"global_frame_id": _core.FRAMES["global"], "odom_frame_id": _core.FRAMES["odom"],
              "base_frame_id": _core.FRAMES["base"]}
    repeated = [k for k, v in frames.items() if d.get(k) == v]
    assert not repeated, f"localizer.yaml repeats the frame defaults {repeated}"


def test_recovery_yaml_sets_only_what_differs():
    d = load("recovery.yaml")
    assert set(d) == {"recovery_points"}, sorted(d)
    assert_each_key_changes_something(lambda x: RecoveryPointSettings.from_dict(x), d["recovery_points"],
                                      "recovery.yaml")


@pytest.mark.parametrize("bad, words", [({"dwa": {"max_vel_y": 1.0}}, "dwa/max_vel_y"),
                                         ({"costmap": {"inflation": 0.5}}, "costmap/inflation"),
                                         ({"plannr_frequency": 1.0}, "plannr_frequency"),
                                         ({"dwa": {"max_vel_x": "fast"}}, "dwa/max_vel_x"),
                                         ({"costmap": {"inflation_radius": 0.1}}, "inflation_radius"),
                                         ({"scan_timeout": 0}, "scan_timeout")])
def test_navigation_config_refuses_bad_names_and_values(bad, words):
    with pytest.raises(ValueError, match=words):
        navigation_config.from_dict(bad, "test")


def test_one_default_for_the_local_window_and_the_frames():
    # the navigator's local window and the Costmap nodelet's come from rl2/costmap.h
    cfg = navigation_config.from_dict({})
    assert cfg.navigator.local_window == cfg.costmap.local_window == _core.DEFAULT_LOCAL_WINDOW
    assert cfg.costmap.global_frame == _core.FRAMES["global"]
    assert cfg.node.base_frame == _core.FRAMES["base"]
    both = navigation_config.from_dict({"local_window": 4.0})
    assert both.navigator.local_window == both.costmap.local_window == 4.0
