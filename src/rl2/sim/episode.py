"""One in-process navigation episode (run_episode): the run-time stack in the simulated World,
as the evaluation (rl2.eval.evaluation), the benchmark (rl2.eval.bench) and DAgger's data
collection (rl2.learn.imitation) run it.

Each episode is one robot in a fresh World built from the episode's seed, driven by
rl2.nav.navigator.Navigator (global plan, sub-goals, recovery) with the chosen local planner
and ground-truth localization, at the simulator's 10 Hz. Both planners see the same
initial world (same seed); the worlds then differ as the pedestrians react to the robot.

Outcomes, first that applies: success (the navigator believes it arrived, within its
xy_goal_tolerance 0.3 m, and the true position is within the paper's r_arrive 0.5 m of the
goal), collision (any contact with a wall, pedestrian or robot; the
episode ends there), lost (with the particle filter in the loop: estimate more than 3 m
from the truth for all of 10 s, the paper's definition), wrong_place (the navigator
believed it arrived but the robot is elsewhere), frozen (the paper's definition: forward
speed below v_frozen 0.2 m/s for all of dt_frozen 10 s), aborted (the navigator gave up),
timeout. Speed is the mean
velocity (path length / time) of successful episodes, as in the paper's table.

Tasks: `open_crossing` (12 m across an empty 14 m room through 50 pedestrians on 8
crossing flows) and the scenario maps (their start and goal regions, N pedestrians).
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from typing import Callable, List, Optional, Tuple

import numpy as np

from rl2 import _core
from rl2.nav.localization import load_settings as localizer_settings
from rl2.nav import navigation_config
from rl2.nav.mode_switcher import ModeSwitcher, SwitcherSettings, compose, inverse
from rl2.nav.navigator import Navigator, NavigatorSettings, Observation, Status
from rl2.nav.recovery_points import compute_recovery_points, load_settings as point_settings, recovery_points_for_map
from rl2.nav.recovery_selector import NORMALIZATIONS, RecoveryTargetSelector, SelectorSettings
from rl2.sim import crowd_variants, replay_scene
from rl2.sim.arena import make_arena
from rl2.sim.metrics import R_ARRIVE, HeldFor
from rl2.sim.sampling import sample_points
from rl2.sim.scenario import load_scenario, sample_free_points


@dataclass
class Task:
    name: str               # "open_crossing" or a scenario name
    pedestrians: int
    max_time: float         # [s] then the episode is a timeout
    v_frozen: float = 0.2   # [m/s] the paper's frozen speed
    dt_frozen: float = 10.0  # [s] the paper's frozen window
    r_arrive: float = R_ARRIVE  # [m] the paper's success radius: the true position this close to the goal
    crowd: str = crowd_variants.DEFAULT  # crowd variant (rl2.sim.crowd_variants: config/crowds.yaml or a file)


def default_tasks(pedestrians: int = 100) -> List[Task]:
    return [Task("open_crossing", 50, 60.0)] + [Task(n, pedestrians, 240.0) for n in ("corridor", "supermarket", "airport")]


@dataclass
class EpisodeResult:
    task: str
    planner: str
    seed: int
    outcome: str            # success | collision | frozen | aborted | timeout
    time: float             # [s]
    path_length: float      # [m]
    speed: float            # [m/s] path_length / time
    hit: str = ""           # what a collision hit (wall | pedestrian | robot)
    by_robot: bool = False  # the robot moved into it (False: a pedestrian walked into the robot)
    recoveries: int = 0     # times the mode switcher entered recovery (localization pf)
    recovery_time: float = 0.0  # [s] spent in recovery
    relocalized_after: float = -1.0  # [s] from the kidnap to error < 0.5 m in normal mode (-1: never / none)
    vetoes: int = 0         # deviation alarms the mode switcher vetoed (the scan fit the localizer better)
    alarms: str = ""        # every deviation alarm the veto judged, ";"-separated: fit ratio (localizer's /
                            # prediction's likelihood) / localizer error / prediction error [m] (by the
                            # truth) / largest one-update step since the fix [m], "v" appended where
                            # vetoed (rl2.eval.lost_roc.alarm_fits reads it)
    loc_error: float = 0.0  # [m] the estimate's distance from the truth as the episode ended (at a contact:
                            # what the planners believed; 0 with localization "truth")
    crowd_params: str = ""  # the crowd variant's settings this episode ("name=value;...", its draws included)


def _open_crossing(seed: int, pedestrians: int):
    """Grid, flows, start pose and goal of one open-crossing episode: start and goal 12 m
    apart on opposite sides of the room (random side, lateral offset up to 3 m)."""
    rng = np.random.default_rng(seed)
    size = 14.0
    grid = make_arena(size, 0, rng)  # free square [0.5, 14.5]^2
    df = _core.DistanceField(grid)
    flows = []
    for k in range(8):
        pts = sample_points(df, lambda: tuple(rng.uniform(1.0, size, size=2)), 2, 0.8, size / 2)
        flows.append(_core.Flow(pts, spread=1.0, weight=1.0, mode=_core.FlowMode.PINGPONG, name=f"flow{k}"))
    mid = 0.5 + size / 2
    offset = rng.uniform(-3.0, 3.0)
    along = math.sqrt(12.0 ** 2 - offset ** 2)
    c = rng.uniform(mid - 3.0, mid + 3.0)
    start, goal = np.array([mid - along / 2, c - offset / 2]), np.array([mid + along / 2, c + offset / 2])
    side = int(rng.integers(4))          # which wall the robot starts at
    if side & 1:
        start, goal = 2 * mid - start, 2 * mid - goal  # mirror: start on the other side
    if side & 2:
        start, goal = start[::-1].copy(), goal[::-1].copy()  # swap axes: cross the other way
    yaw = math.atan2(goal[1] - start[1], goal[0] - start[0])
    return grid, flows, (float(start[0]), float(start[1]), yaw), (float(goal[0]), float(goal[1]))


def _scenario_setup(task: Task, seed: int):
    """Grid, flows, start pose, goal, WorldSettings (with the task's crowd variant) and what the
    variant and the scenario's ranges drew, of one scenario episode."""
    sc = load_scenario(task.name, pedestrians=task.pedestrians)
    rng = np.random.default_rng(seed)
    st, drawn = crowd_variants.scenario_settings(sc, task.crowd, seed)
    start = sample_free_points(sc, sc.start, 1, st.robot.radius + 0.3, 0.0, rng)[0]
    goal = sample_free_points(sc, sc.goal, 1, 0.5, 0.0, rng)[0]
    return sc.grid, sc.core_flows(), (start[0], start[1], sc.start.yaw), (goal[0], goal[1]), st, drawn


def _scenario_episode(task: Task, seed: int):
    """Grid, flows, start pose, goal and WorldSettings of one scenario episode (the studies' tools)."""
    return _scenario_setup(task, seed)[:5]


class PfLocalization:
    """The particle filter in the loop, as the ROS localizer runs it: updates from odometry
    and the scan when the robot moved enough; between updates the estimate follows the
    odometry from the last update (amcl's map -> odom transform)."""

    def __init__(self, grid, lidar, true_pose, odom_pose, initial_cov=(0.1, 0.1, 0.05), overrides=None):
        self.settings = localizer_settings(overrides=overrides)
        self.pf = _core.ParticleFilter(grid, self.settings)
        self.grid = grid
        self.lidar = lidar
        self.pf.set_pose(tuple(true_pose), np.diag(initial_cov))
        self.anchor = (tuple(self.pf.mean), tuple(odom_pose))
        self.scan = None  # the last scan given to update()

    def update(self, odom_pose, scan) -> bool:
        lid = self.lidar
        self.scan = scan
        ok = self.pf.update(tuple(odom_pose), scan, -lid.fov / 2, lid.fov / lid.beams, lid.range_min, lid.range_max)
        if ok:
            self.anchor = (tuple(self.pf.mean), tuple(odom_pose))
        return ok

    def score(self, poses: np.ndarray) -> np.ndarray:
        """The last scan's likelihood at [N, 3] poses, by the filter's beam model (the mode
        switcher's veto); the filter itself is left as it was."""
        lid = self.lidar
        return self.pf.likelihoods(np.ascontiguousarray(poses, dtype=np.float64), self.scan, -lid.fov / 2,
                                   lid.fov / lid.beams, lid.range_min, lid.range_max)

    def pose(self, odom_pose):
        est, odom_at = self.anchor
        return compose(est, compose(inverse(odom_at), tuple(odom_pose)))

    def restart(self, pose, odom_pose, std_xy: float, std_yaw: float) -> bool:
        """Restarts the filter around `pose`; a pose in an obstacle or unknown space (an
        odometry prediction that drifted through a wall) moves to the nearest known free
        cell within the filter's initial_pose_snap (1.5 m), as the ROS localizer does.
        Returns False (filter unchanged) when there is none."""
        p = nearest_free(self.grid, pose, self.settings.initial_pose_snap)
        if p is None:
            return False
        self.pf.set_pose(p, np.diag([std_xy ** 2, std_xy ** 2, std_yaw ** 2]))
        self.anchor = (p, tuple(odom_pose))
        return True


def run_episode(task: Task, seed: int, planner_name: str, make_planner: Callable[[], object],
                nav_settings: Optional[NavigatorSettings] = None, localization: str = "truth",
                recovery: str = "none", kidnap: Optional[Tuple[float, float, float]] = None,
                lost_distance: float = 3.0, lost_time: float = 10.0,
                trace: Optional[list] = None, trajectory: Optional[list] = None,
                switcher_settings: Optional[SwitcherSettings] = None,
                localizer_overrides: Optional[dict] = None,
                navigation: Optional[navigation_config.NavigationConfig] = None) -> EpisodeResult:
    """One episode. localization "truth" (ground truth, the default) or "pf" (the particle
    filter in the loop, judged by the mode switcher); recovery rotate | rl2 | none when
    the switcher says localization is doubtful ("rl2:minmax", "rl2:none", "rl2:nocritic":
    the selector's critic normalization, or no critic term, for ablations); kidnap = (time [s], dx, dy): at that time
    the localizer is told, with confidence, that the robot is (dx, dy) from where it is.
    trace (pf only): a list that gets one row per localizer update, (t, odom x, y, yaw,
    estimate x, y, yaw, cov_xx, cov_yy, match score, true x, y): what the mode switcher saw
    and the truth (rl2.eval.lost_roc replays it). trajectory: a list that gets one row per
    control cycle, (t, true x, y, estimated x, y, 1 if in recovery else 0). switcher_settings:
    the mode switcher's (pf only; None: its defaults). localizer_overrides: localizer
    parameters (amcl names) over config/localizer.yaml (pf only). navigation: the navigation
    settings (None: config/navigation.yaml, as nav.launch runs it)."""
    if localization not in ("truth", "pf"):
        raise ValueError(f"localization must be truth or pf, got {localization!r}")
    replay = replay_scene.parse(task.name)
    if task.name == "open_crossing":
        grid, flows, start, goal = _open_crossing(seed, task.pedestrians)
        settings = _core.WorldSettings()
        drawn = crowd_variants.draw(task.crowd, settings, seed)
    elif replay is not None:  # recorded people (rl2.sim.replay_scene): the recording's open ground
        scene = replay_scene.scene(task.name)
        start, goal, replay_start = replay_scene.episode(scene, seed)
        grid, flows, settings, drawn = scene.grid, [], _core.WorldSettings(), {}
    else:
        grid, flows, start, goal, settings, drawn = _scenario_setup(task, seed)  # with the crowd variant
    if replay is not None and task.crowd != crowd_variants.DEFAULT:
        raise ValueError(f"crowd {task.crowd}: recorded people ({task.name}) take no crowd variant")
    crowd_params = crowd_variants.describe(drawn)
    world = _core.World(grid, settings, flows, 0 if replay else task.pedestrians, np.array([start], dtype=float), seed)
    if replay is not None:
        world.set_recording(scene.tracks, scene.mode, replay_start)
    recovery, _, variant = recovery.partition(":")
    if variant and recovery != "rl2":
        raise ValueError(f"recovery {recovery}:{variant}: only rl2 has variants")
    config = navigation or navigation_config.load()  # config/navigation.yaml, as nav.launch runs it
    ns = nav_settings or config.navigator
    ns = NavigatorSettings(**{**asdict(ns), "recovery": recovery})
    planner = make_planner()
    if hasattr(planner, "attach_world"):  # read only by privileged references (rl2.learn.oracle_planner,
        planner.attach_world(world)         # rl2.nav.crowd_shield's "true..." knowledge)
    if hasattr(planner, "set_routes"):  # the scene's pedestrian routes, known like its map
        planner.set_routes(flows)
    target = None
    if recovery == "rl2":
        target = _rl2_target(task, grid, planner, variant or "share")
    nav = Navigator(grid, ns, planner, costmap_settings=config.costmap.costmap, planner_settings=config.costmap.planner,
                    recovery_target=target, local_costmap_settings=config.costmap.local_costmap)
    nav.set_goal(goal[0], goal[1], 0.0, now=0.0)
    dt = settings.dt
    steps_per_cycle = max(1, round(1.0 / (ns.controller_frequency * dt)))
    t, length = 0.0, 0.0
    frozen, lost = HeldFor(task.dt_frozen), HeldFor(lost_time)
    frozen.update(0.0, True)  # the robot starts at rest
    cmd = np.zeros((1, 2))
    # the graph's output stage (the CmdLimiter nodelet): every command within the robot's
    # velocity limits and changing no faster than its acceleration limits
    limits = _core.CommandLimiterSettings()
    limits.robot = settings.robot
    limits.frequency = ns.controller_frequency
    limiter = _core.CommandLimiter(limits)
    outcome, hit, by_robot = "timeout", "", False
    lidar = settings.lidar
    inc = lidar.fov / lidar.beams
    loc = PfLocalization(grid, lidar, world.true_poses[0], world.odom_poses[0],
                         overrides=localizer_overrides) if localization == "pf" else None
    switcher = ModeSwitcher(switcher_settings) if loc is not None else None
    if switcher is not None:  # the start pose the localizer is given is a trusted fix (as /initialpose in ROS)
        switcher.trust(tuple(world.true_poses[0]), tuple(world.odom_poses[0]))
    recoveries, recovery_time, relocalized_at = 0, 0.0, None
    err = 0.0
    alarms: List[str] = []
    kidnapped = False
    while t < task.max_time:
        truth = world.true_poses[0]
        odom = world.odom_poses[0]
        if loc is not None:
            if kidnap is not None and not kidnapped and t >= kidnap[0]:
                kidnapped = True
                loc.restart(_free_offset(grid, truth, kidnap[1], kidnap[2]), odom, 0.1, 0.05)
            if loc.update(odom, world.scans[0]):
                cov = loc.pf.covariance
                if trace is not None:
                    m = loc.pf.mean
                    trace.append((t, *odom[:3], m[0], m[1], m[2], cov[0, 0], cov[1, 1], loc.pf.match_score,
                                  truth[0], truth[1]))
                changed = switcher.update(t, tuple(odom), tuple(loc.pf.mean), cov[0, 0], cov[1, 1],
                                          loc.pf.match_score, score=loc.score)
            else:  # no update this cycle: the last estimate stands, its enter hold runs on the clock
                changed = switcher.tick(t, tuple(odom), score=loc.score)
            while len(alarms) < len(switcher.alarm_fits):  # judged by the veto this cycle: the truth beside it
                f = switcher.alarm_fits[len(alarms)]
                alarms.append(f"{f.at_pose / f.at_predicted:.2f}/{math.hypot(f.pose[0] - truth[0], f.pose[1] - truth[1]):.2f}"
                              f"/{math.hypot(f.predicted[0] - truth[0], f.predicted[1] - truth[1]):.2f}"
                              f"/{f.max_step:.2f}" + ("v" if f.vetoed else ""))
            if changed and switcher.mode == ModeSwitcher.RECOVERY:
                recoveries += 1
                if recovery != "none" and switcher.restart_pose is not None:
                    loc.restart(switcher.restart_pose, odom, 0.5, 0.3)
            pose = loc.pose(odom)
            err = math.hypot(pose[0] - truth[0], pose[1] - truth[1])
            if lost.update(t, err > lost_distance):
                outcome = "lost"
                break
            if kidnapped and relocalized_at is None and err < 0.5 and switcher.mode == ModeSwitcher.NORMAL:
                relocalized_at = t
        else:
            pose = tuple(truth)
        doubtful = switcher is not None and switcher.mode == ModeSwitcher.RECOVERY
        if trajectory is not None:
            trajectory.append((t, float(truth[0]), float(truth[1]), float(pose[0]), float(pose[1]), float(doubtful)))
        vel = world.odom_twists[0]  # what the robot measures (its odometry), as the ROS graph's planners get it
        obs = Observation(pose=tuple(pose), velocity=(float(vel[0]), float(vel[1])), scan=world.scans[0],
                          angle_min=-lidar.fov / 2, angle_increment=inc, time=t, localization_doubtful=doubtful)
        v, w = nav.step(obs)
        if nav.status == Status.SUCCEEDED:
            # the navigator believes it arrived: judged against the true position
            outcome = "success" if math.hypot(truth[0] - goal[0], truth[1] - goal[1]) <= task.r_arrive \
                else "wrong_place"
            break
        if nav.status == Status.ABORTED:
            outcome = "aborted"
            break
        cmd[0] = limiter.command(v, w, t)
        collided = False
        for _ in range(steps_per_cycle):
            before = world.true_poses[0]
            world.step(cmd)
            t += dt
            if doubtful:
                recovery_time += dt
            after = world.true_poses[0]
            length += math.hypot(after[0] - before[0], after[1] - before[1])
            cols = world.collisions
            if cols:
                outcome, hit, by_robot, collided = "collision", cols[0]["kind"], bool(cols[0]["by_robot"]), True
                break
            is_frozen = frozen.update(t, world.velocities[0][0] < task.v_frozen)
        if collided:
            break
        if is_frozen:
            outcome = "frozen"
            break
    return EpisodeResult(task.name, planner_name, seed, outcome, round(t, 2), round(length, 3),
                         round(length / t, 4) if t > 0 else 0.0, hit, by_robot, recoveries, round(recovery_time, 2),
                         -1.0 if relocalized_at is None else round(relocalized_at - kidnap[0], 2),
                         switcher.vetoes if switcher is not None else 0, ";".join(alarms), round(err, 3),
                         crowd_params)


def _known_free(grid, data: np.ndarray, cx: int, cy: int) -> bool:
    """Cell (cx, cy) is on the map and known free (data: the grid as [height, width])."""
    return 0 <= cx < grid.width and 0 <= cy < grid.height and data[cy, cx] == 0


def nearest_free(grid, pose, max_r: float):
    """pose, or the nearest known-free cell centre (same yaw) within max_r [m]; None if none
    (OccupancyGrid::nearestFree, which the ROS localizer applies to its initial poses too)."""
    p = grid.nearest_free(float(pose[0]), float(pose[1]), max_r)
    return None if p is None else (p[0], p[1], float(pose[2]))


def kidnap_for(seed: int, time: float, distance: float) -> Tuple[float, float, float]:
    """The (time, dx, dy) kidnap of an episode: `distance` metres in a direction drawn from
    the episode seed (the same for every method run on that seed)."""
    a = np.random.default_rng(seed + 77).uniform(-math.pi, math.pi)
    return (time, distance * math.cos(a), distance * math.sin(a))


def _free_offset(grid, truth, dx: float, dy: float):
    """truth moved by (dx, dy), or by the same distance in the nearest direction (10 degree
    steps, either way) that lands in known free space with 0.3 m clearance. (45 degree steps left
    none in the corridor, 4 m from (13.9, 5.9): a direction along its axis was never tried.)"""
    df = _core.DistanceField(grid)
    data = np.asarray(grid.data).reshape(grid.height, grid.width)
    r, a0 = math.hypot(dx, dy), math.atan2(dy, dx)
    for k in [0] + [s * i for i in range(1, 19) for s in (1, -1)][:-1]:
        a = a0 + k * math.pi / 18
        p = (truth[0] + r * math.cos(a), truth[1] + r * math.sin(a))
        cx, cy = grid.world_to_cell(np.array([p]))[0]
        if _known_free(grid, data, cx, cy) and df.at(np.array([p]))[0] >= 0.3:  # unknown space is no place to be
            return (p[0], p[1], float(truth[2]))
    raise ValueError(f"no free spot {r:.1f} m from ({truth[0]:.1f}, {truth[1]:.1f}) to kidnap the localizer to")


@functools.lru_cache(maxsize=8)
def _replay_recovery_points(name: str):
    return compute_recovery_points(replay_scene.scene(name).grid, point_settings())


def _rl2_target(task: Task, grid, planner, variant: str = "share"):
    """The (RL)^2 recovery target for a scenario map: its cached recovery points and the
    planner's critic (the RL planner's policy; without one, the critic term is zero).
    variant: the critic normalization (share | minmax | none) or nocritic (w_rl = 0)."""
    if variant not in NORMALIZATIONS + ("nocritic",):
        raise ValueError(f"recovery rl2:{variant}: use one of {NORMALIZATIONS + ('nocritic',)}")
    settings = SelectorSettings(w_rl=0.0) if variant == "nocritic" else SelectorSettings(normalization=variant)
    if task.name == "open_crossing":
        raise ValueError("recovery rl2 needs a scenario map (its recovery points)")
    if replay_scene.parse(task.name) is not None:  # a generated map (no file to cache beside): once per process
        rp = _replay_recovery_points(task.name)
    else:
        rp = recovery_points_for_map(load_scenario(task.name).map_yaml, point_settings())
    policy = getattr(planner, "policy", None)
    score = policy.score_goals if policy is not None else (lambda g, v: np.zeros(len(g)))
    return RecoveryTargetSelector(rp.points, rp.weights, score, settings)
