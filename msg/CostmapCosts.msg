# A costmap with its exact cost values, for a process that plans on it (the navigator's DWA
# reads the Costmap nodelet's local window on ~local_costmap_costs). costmap_2d's values:
# 0 free, 1..252 inflation, 253 inscribed, 254 lethal, 255 unknown. rviz shows the same
# costmap as nav_msgs/OccupancyGrid (costmap_2d's 0..100 translation) on ~local_costmap.
Header header                 # stamp: the latest scan it includes; frame_id: the global frame
nav_msgs/MapMetaData info     # resolution [m/cell], width, height [cells], origin (lower-left corner, no rotation)
uint8[] costs                 # row-major from the origin, width * height
