"""Crowd variants (config/crowds.yaml): crowd settings over a scenario's own, fixed or drawn per
episode, for the benchmark's crowd axis and training across crowds.

A variant maps CrowdSettings names (include/rl2/crowd.h: units and defaults there) to a value or
to [low, high]; `draw` applies it to a WorldSettings for one episode, drawing each range uniformly
from a stream of its own fixed by the episode's seed (the scenario's start, goal and people are
drawn as without it), and returns what it set. A name is a variant of config/crowds.yaml or a path
to a YAML file holding one variant's mapping; bad names, values and ranges fail naming the file
and the field.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field
from typing import Dict, Tuple, Union

import numpy as np
import yaml

from rl2 import _core

PACKAGE_DIR = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
CROWDS_FILE = os.path.join(PACKAGE_DIR, "config", "crowds.yaml")
DEFAULT = "default"
STREAM = 0xC50D  # the variant's draws: np.random.default_rng([seed, STREAM]), apart from the episode's own

Value = Union[float, int, bool, str]


@dataclass(frozen=True)
class Variant:
    name: str
    source: str                                        # the file it came from
    fixed: Dict[str, Value] = field(default_factory=dict)
    ranges: Dict[str, Tuple[float, float]] = field(default_factory=dict)

    @property
    def randomized(self) -> bool:
        return bool(self.ranges)


class CrowdVariantError(ValueError):
    """A crowd variant or its file is invalid; the message names the file and the field."""


def _parse(name: str, body, source: str) -> Variant:
    if body is None:
        body = {}
    if not isinstance(body, dict):
        raise CrowdVariantError(f"{source}: crowd variant '{name}' must be a mapping of crowd settings")
    probe = _core.CrowdSettings()
    fixed, ranges = {}, {}
    for key, value in body.items():
        if not hasattr(probe, key):
            raise CrowdVariantError(f"{source}: crowd variant '{name}' has no crowd setting '{key}' "
                                    f"(include/rl2/crowd.h CrowdSettings)")
        kind = type(getattr(probe, key))
        if isinstance(value, (list, tuple)):
            if kind not in (float, int) or len(value) != 2:
                raise CrowdVariantError(f"{source}: {name}.{key}: a range is [low, high] of a numeric setting")
            try:
                lo, hi = float(value[0]), float(value[1])
            except (TypeError, ValueError):
                raise CrowdVariantError(f"{source}: {name}.{key}: range {value} is not two numbers") from None
            if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
                raise CrowdVariantError(f"{source}: {name}.{key}: range {value} needs finite low <= high")
            ranges[key] = (lo, hi)
        else:
            try:
                fixed[key] = value if kind is str else kind(value)
            except (TypeError, ValueError):
                raise CrowdVariantError(f"{source}: {name}.{key}: {value!r} is not a {kind.__name__}") from None
    v = Variant(name, source, fixed, ranges)
    for corner in (0.0, 1.0):  # both ends of every range must give valid settings
        s = _core.WorldSettings()
        try:
            _set(s, v, {k: lo + corner * (hi - lo) for k, (lo, hi) in v.ranges.items()})
        except ValueError as e:
            raise CrowdVariantError(f"{source}: crowd variant '{name}': {e}") from None
    return v


def _set(settings: "_core.WorldSettings", v: Variant, drawn: Dict[str, float]) -> None:
    c = settings.crowd  # pybind returns a copy of the nested struct
    for key, value in {**v.fixed, **drawn}.items():
        kind = type(getattr(c, key))
        setattr(c, key, value if kind in (str, bool) else kind(value))
    if c.speed_max < c.speed_min:  # ranges that overlap: the draw's order kept
        c.speed_min, c.speed_max = c.speed_max, c.speed_min
    if c.radius_max < c.radius_min:
        c.radius_min, c.radius_max = c.radius_max, c.radius_min
    settings.crowd = c
    settings.validate()


def _yaml(path: str, what: str):
    """The YAML document at `path`; CrowdVariantError naming `what` and the file."""
    if not os.path.isfile(path):
        raise CrowdVariantError(f"{what} {path} not found")
    try:
        with open(path) as f:
            return yaml.safe_load(f)
    except OSError as e:
        raise CrowdVariantError(f"{what} {path}: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise CrowdVariantError(f"{what} {path}: not YAML ({e})") from None


@functools.lru_cache(maxsize=None)
def _file(path: str) -> Dict[str, Variant]:
    data = _yaml(path, "crowd variants file") or {}
    if not isinstance(data, dict):
        raise CrowdVariantError(f"crowd variants file {path}: expected a mapping of variant names")
    return {str(k): _parse(str(k), v, path) for k, v in data.items()}


def known() -> Tuple[str, ...]:
    return tuple(_file(CROWDS_FILE))


def variant(name: str) -> Variant:
    """The variant `name` of config/crowds.yaml, or of a YAML file at that path (one mapping)."""
    if os.path.sep in name or name.endswith((".yaml", ".yml")):
        path = os.path.abspath(name)
        return _parse(name, _yaml(path, "crowd variant file"), path)
    variants = _file(CROWDS_FILE)
    if name not in variants:
        raise CrowdVariantError(f"unknown crowd '{name}' (known: {', '.join(variants)}; or a path to a "
                                f"variant YAML; see {CROWDS_FILE})")
    return variants[name]


def from_mapping(name: str, body: dict, source: str) -> Variant:
    """A variant from a mapping of crowd settings (a scenario's `sim: crowd:` ranges)."""
    return _parse(name, body, source)


def draw(name: Union[str, Variant], settings: "_core.WorldSettings", seed: int) -> Dict[str, Value]:
    """Applies crowd variant `name` (or a Variant) to `settings` for the episode of `seed`; returns
    the settings it set (fixed values and this episode's draws)."""
    v = name if isinstance(name, Variant) else variant(name)
    if not v.fixed and not v.ranges:
        return {}
    rng = np.random.default_rng([int(seed), STREAM])
    drawn = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in sorted(v.ranges.items())}
    _set(settings, v, drawn)
    c = settings.crowd
    return {k: getattr(c, k) for k in sorted({*v.fixed, *v.ranges})}


def scenario_settings(scenario, crowd: str, seed: int) -> Tuple["_core.WorldSettings", Dict[str, Value]]:
    """A scenario's WorldSettings for the episode of `seed`: its `sim:` overrides, its own crowd
    ranges drawn (Scenario.crowd_ranges), then crowd variant `crowd` over them; and what the draws
    set."""
    settings = scenario.world_settings()
    own = scenario.crowd_ranges  # (parsed and checked on each access)
    drawn = draw(own, settings, seed) if own is not None else {}
    return settings, {**drawn, **draw(crowd, settings, seed)}


def describe(values: Dict[str, Value]) -> str:
    """The draw as one row field: "name=value;..." (floats to 3 decimals)."""
    return ";".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in sorted(values.items()))
