"""Scenario files (config/scenarios/<name>.yaml): the map, the crowd and the robot's task.

A scenario names a map, a pedestrian count (default 100, at most 300), pedestrian flows
(routes between waypoints, each with a spread radius, a weight and a mode: loop,
pingpong or respawn = source to sink), the robot's start and goal regions (centre and
size in metres, start yaw in radians) and a seed. An optional `sim:` section overrides
simulator settings by component (lidar, crowd, robot, odometry, and dt); the defaults
and units live in the C++ settings structs (include/rl2/*.h).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import yaml

from rl2 import _core
from rl2.sim import crowd_variants
from rl2.sim.sampling import sample_points

PACKAGE_DIR = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
SCENARIO_DIR = os.path.join(PACKAGE_DIR, "config", "scenarios")
MAP_DIR = os.path.join(PACKAGE_DIR, "maps")
MAX_PEDESTRIANS = 300
MIN_ROUTE_LENGTH = 20.0  # [m] geodesic start -> goal distance the paper's routes need

_MODES = {"loop": _core.FlowMode.LOOP, "pingpong": _core.FlowMode.PINGPONG, "respawn": _core.FlowMode.RESPAWN}
_SIM_SECTIONS = ("lidar", "crowd", "robot", "odometry")


class ScenarioError(ValueError):
    """A scenario file or its contents are invalid; the message names the file and field."""


@dataclass
class Region:
    """Axis-aligned rectangle: centre (x, y) and size (w, h) in metres."""

    center: Tuple[float, float]
    size: Tuple[float, float] = (1.0, 1.0)
    yaw: float = 0.0  # [rad] heading for start regions

    def sample(self, rng: np.random.Generator) -> Tuple[float, float]:
        return (self.center[0] + rng.uniform(-0.5, 0.5) * self.size[0],
                self.center[1] + rng.uniform(-0.5, 0.5) * self.size[1])


@dataclass
class FlowSpec:
    name: str
    waypoints: List[Tuple[float, float]]
    spread: float = 1.0
    weight: float = 1.0
    mode: str = "pingpong"

    def to_core(self) -> "_core.Flow":
        return _core.Flow(np.asarray(self.waypoints, dtype=float), self.spread, self.weight, _MODES[self.mode], self.name)


@dataclass
class Scenario:
    name: str
    path: str
    map_yaml: str
    pedestrians: int
    seed: int
    flows: List[FlowSpec]
    start: Region
    goal: Region
    sim: Dict[str, Any] = field(default_factory=dict)
    _grid: Any = field(default=None, repr=False)

    @property
    def grid(self) -> "_core.OccupancyGrid":
        if self._grid is None:
            self._grid = _core.load_map(self.map_yaml)
        return self._grid

    def world_settings(self) -> "_core.WorldSettings":
        """C++ defaults with this scenario's `sim:` overrides applied (crowd ranges at their low
        ends: an episode draws them, crowd_ranges)."""
        s = _core.WorldSettings()
        for section, values in self.sim.items():
            if section == "dt":
                s.dt = float(values)
                continue
            target = getattr(s, section)
            for key, value in values.items():
                if not hasattr(target, key):
                    raise ScenarioError(f"{self.path}: sim.{section} has no setting '{key}'")
                if isinstance(value, (list, tuple)):
                    if section != "crowd":
                        raise ScenarioError(f"{self.path}: sim.{section}.{key}: only crowd settings take a "
                                            f"[low, high] range")
                    value = value[0]
                try:
                    setattr(target, key, type(getattr(target, key))(value))
                except (TypeError, ValueError) as e:
                    raise ScenarioError(f"{self.path}: sim.{section}.{key}: {e}") from None
            setattr(s, section, target)  # pybind returns copies of nested structs
        try:
            s.validate()
        except ValueError as e:
            raise ScenarioError(f"{self.path}: {e}") from None
        return s

    @property
    def crowd_ranges(self) -> Optional["crowd_variants.Variant"]:
        """The `sim: crowd:` settings given as [low, high]: drawn per episode (rl2.sim.crowd_variants);
        None when there are none."""
        ranges = {k: v for k, v in (self.sim.get("crowd") or {}).items() if isinstance(v, (list, tuple))}
        if not ranges:
            return None
        try:
            return crowd_variants.from_mapping("sim.crowd", ranges, self.path)
        except crowd_variants.CrowdVariantError as e:
            raise ScenarioError(str(e)) from None

    def core_flows(self) -> List["_core.Flow"]:
        return [f.to_core() for f in self.flows]


def _fail(path: str, msg: str) -> None:
    raise ScenarioError(f"scenario '{path}': {msg}")


def _point(path: str, what: str, v: Any) -> Tuple[float, float]:
    if not (isinstance(v, (list, tuple)) and len(v) == 2):
        _fail(path, f"{what} must be [x, y]")
    try:
        x, y = float(v[0]), float(v[1])
    except (TypeError, ValueError):
        _fail(path, f"{what} must hold two numbers")
    if not (math.isfinite(x) and math.isfinite(y)):
        _fail(path, f"{what} must be finite")
    return x, y


def _region(path: str, what: str, d: Any) -> Region:
    if not isinstance(d, dict) or "center" not in d:
        _fail(path, f"{what} must be a mapping with 'center' (and optional 'size', 'yaw')")
    size = _point(path, f"{what}.size", d.get("size", [1.0, 1.0]))
    if size[0] < 0 or size[1] < 0:
        _fail(path, f"{what}.size must be >= 0")
    return Region(_point(path, f"{what}.center", d["center"]), size, float(d.get("yaw", 0.0)))


def resolve_scenario_path(name_or_path: str) -> str:
    if os.path.sep in name_or_path or name_or_path.endswith(".yaml"):
        return os.path.abspath(name_or_path)
    return os.path.join(SCENARIO_DIR, name_or_path + ".yaml")


def _read(name_or_path: str) -> Tuple[str, dict]:
    """The scenario file's path and its mapping; ScenarioError naming the file."""
    path = resolve_scenario_path(name_or_path)
    if not os.path.isfile(path):
        raise ScenarioError(f"unknown scenario '{name_or_path}' (no file {path}; known: {', '.join(available_scenarios())})")
    try:
        with open(path) as f:
            d = yaml.safe_load(f)
    except yaml.YAMLError as e:
        raise ScenarioError(f"scenario '{path}': malformed YAML: {e}") from None
    if not isinstance(d, dict):
        _fail(path, "expected a YAML mapping")
    return path, d


def _map_yaml(path: str, d: dict) -> str:
    if "map" not in d:
        _fail(path, "missing key 'map'")
    try:  # the rule the map publisher and the scan simulator use too (rl2/map_loader.h)
        return _core.scenario_map_file(path, MAP_DIR)
    except _core.MapLoadError as e:
        raise ScenarioError(str(e)) from None


def scenario_map_yaml(name_or_path: str) -> str:
    """The map YAML a scenario names (its 'map' key: a name in maps/, or a path relative to
    the scenario file), absolute: the launch files take it from here (scenario:=path).
    Raises ScenarioError naming the file and the key."""
    return _map_yaml(*_read(name_or_path))


def available_scenarios() -> List[str]:
    return sorted(f[:-5] for f in os.listdir(SCENARIO_DIR) if f.endswith(".yaml"))


def load_scenario(name_or_path: str, pedestrians: Optional[int] = None, seed: Optional[int] = None,
                  check_routes: bool = True) -> Scenario:
    """Loads and validates a scenario by name (config/scenarios/<name>.yaml) or path.
    `pedestrians` / `seed` override the file's values. Raises ScenarioError."""
    path, d = _read(name_or_path)
    for key in ("map", "flows", "robot"):
        if key not in d:
            _fail(path, f"missing key '{key}'")
    map_yaml = _map_yaml(path, d)

    count = d.get("pedestrians", 100) if pedestrians is None else pedestrians
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)):
        _fail(path, f"pedestrians must be an integer, got {count!r}")
    if count < 0:
        _fail(path, f"pedestrians must be >= 0, got {count}")
    if count > MAX_PEDESTRIANS:
        _fail(path, f"pedestrians must be <= {MAX_PEDESTRIANS}, got {count}")

    flows = []
    if not isinstance(d["flows"], list) or (count > 0 and not d["flows"]):
        _fail(path, "flows must be a non-empty list")
    for i, fd in enumerate(d["flows"]):
        if not isinstance(fd, dict) or "waypoints" not in fd:
            _fail(path, f"flow {i} must be a mapping with 'waypoints'")
        name = str(fd.get("name", f"flow{i}"))
        wps = fd["waypoints"]
        if not isinstance(wps, list) or len(wps) < 2:
            _fail(path, f"flow '{name}' needs at least two waypoints")
        mode = fd.get("mode", "pingpong")
        if mode not in _MODES:
            _fail(path, f"flow '{name}': mode must be one of {', '.join(_MODES)}, got '{mode}'")
        spread, weight = float(fd.get("spread", 1.0)), float(fd.get("weight", 1.0))
        if spread < 0 or weight <= 0:
            _fail(path, f"flow '{name}': spread must be >= 0 and weight > 0")
        flows.append(FlowSpec(name, [_point(path, f"flow '{name}' waypoint", w) for w in wps], spread, weight, mode))

    robot = d["robot"]
    if not isinstance(robot, dict) or "start" not in robot or "goal" not in robot:
        _fail(path, "robot must have 'start' and 'goal' regions")
    sim = d.get("sim", {}) or {}
    if not isinstance(sim, dict) or any(k not in _SIM_SECTIONS + ("dt",) for k in sim):
        _fail(path, f"sim sections must be among {', '.join(_SIM_SECTIONS + ('dt',))}")

    sc = Scenario(name=str(d.get("name", os.path.basename(path)[:-5])), path=path, map_yaml=map_yaml,
                  pedestrians=int(count), seed=int(d.get("seed", 0) if seed is None else seed), flows=flows,
                  start=_region(path, "robot.start", robot["start"]), goal=_region(path, "robot.goal", robot["goal"]),
                  sim=sim)
    try:
        sc.grid
    except _core.MapLoadError as e:
        _fail(path, str(e))
    _check_regions(sc, check_routes)
    return sc


def _check_regions(sc: Scenario, check_routes: bool) -> None:
    settings = sc.world_settings()
    sc.crowd_ranges  # bad ranges fail here, naming the file and the field
    df = _core.DistanceField(sc.grid)
    clearance = settings.robot.radius + 0.1
    for what, region in (("start", sc.start), ("goal", sc.goal)):
        cx, cy = region.center
        if df.at(np.array([[cx, cy]]))[0] < clearance:
            _fail(sc.path, f"robot {what} centre ({cx}, {cy}) is inside or next to a wall")
    if check_routes:
        nav = _core.NavigationField(df, sc.goal.center[0], sc.goal.center[1], 0.5, settings.robot.radius)
        d = nav.distance(*sc.start.center)
        if not math.isfinite(d):
            _fail(sc.path, "the robot goal cannot be reached from the start")
        if d < MIN_ROUTE_LENGTH:
            _fail(sc.path, f"the robot route is {d:.1f} m; at least {MIN_ROUTE_LENGTH} m expected")


def sample_free_points(sc: Scenario, region: Region, n: int, clearance: float, separation: float,
                       rng: np.random.Generator, tries: int = 5000) -> np.ndarray:
    """n points in `region` with `clearance` to walls and `separation` between them."""
    pts = sample_points(_core.DistanceField(sc.grid), lambda: region.sample(rng), n, clearance, separation, tries=tries)
    if len(pts) < n:
        raise ScenarioError(f"{sc.path}: only {len(pts)} of {n} free points fit in region {region}")
    return pts
