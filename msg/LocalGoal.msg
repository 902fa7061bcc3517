# The navigator's order to a local planner that runs outside it (the LocalPlanner nodelet),
# sent every control cycle while the navigator drives through it, and once when it stops
# doing so. `action` says what to do; `target` is read for FOLLOW only.
uint8 STOP = 0                # stop now and hold: the goal ended, or the navigator itself drives (recovery)
uint8 FOLLOW = 1              # drive toward `target`
Header header                 # stamp: when sent (the local planner stops when FOLLOW goes stale); frame_id: the frame of `target`
uint8 action
geometry_msgs/Point target    # [m] the sub-goal along the global plan (FOLLOW)
bool localization_doubtful    # FOLLOW on a pose the mode switcher doubts ((RL)^2 recovery): the planner also stops short of what its lidar sees
