# Navigator (move_base equivalent) parameters, move_base / costmap_2d / global_planner /
# dwa_local_planner names. Units: m, s, rad. Defaults live in rl2/navigator.py
# (NavigatorSettings) and the C++ settings structs; this file only lists what rl2 sets.
planner_frequency: 1.0        # [Hz] global re-plans
controller_frequency: 10.0    # [Hz] local planner cycles (the simulator steps at 10 Hz)
xy_goal_tolerance: 0.3        # [m] inside the paper's r_arrive 0.5 m (the success radius), 0.2 m for localization error
planner_tolerance: 0.5        # [m] move a goal in an obstacle this far at most
subgoal_lookahead: 3.0        # [m] sub-goal distance along the path (inside the 6 m lidar range)
local_window: 6.0             # [m] rolling local costmap
stuck_timeout: 10.0           # [s] no progress -> recovery (the paper's frozen window)
stuck_progress: 0.3           # [m] progress that counts
rotate_speed: 1.0             # [rad/s] rotate-in-place recovery
backup_distance: 0.25         # [m] stuck next to something: turn the back to the open side, reverse this far (0: never)
backup_speed: 0.1             # [m/s] reversing speed
backup_near: 0.35             # [m] "next to": scan returns this close, any bearing
max_recoveries: 3             # then ABORTED
planner: dwa                  # dwa | rl
recovery: rotate              # rotate (in place) | rl2 (selector + mode switcher) | none
