# A contact of a simulated robot (crowd_sim, on `collisions`): with a wall, a pedestrian
# or another robot, at header.stamp. Simulation and evaluation only.
Header header
uint32 robot                   # index of the robot
string kind                    # wall | pedestrian | robot
int32 other                    # pedestrian id / robot index (-1 for walls)
bool by_robot                  # the robot moved into it (false: it walked into a robot not moving into it)
geometry_msgs/Point position   # [m] map frame
