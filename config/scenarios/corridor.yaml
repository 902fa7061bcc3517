# Long corridor (60 m x 4 m): two-way pedestrian traffic, side-room visitors and alcove
# loiterers; few features along its middle. Coordinates in metres, map frame.
name: corridor
map: corridor
pedestrians: 100
seed: 1
flows:
  - {name: through_traffic, mode: pingpong, spread: 1.2, weight: 4, waypoints: [[3.5, 6.0], [60.5, 6.0]]}
  - {name: west_room, mode: pingpong, spread: 0.8, weight: 1, waypoints: [[5.0, 9.8], [4.6, 6.0], [30.0, 6.0]]}
  - {name: east_room, mode: pingpong, spread: 0.8, weight: 1, waypoints: [[59.0, 9.8], [58.6, 6.0], [34.0, 6.0]]}
  - {name: alcoves_west, mode: pingpong, spread: 0.5, weight: 0.5, waypoints: [[11.2, 3.4], [17.2, 3.4]]}
  - {name: alcoves_east, mode: pingpong, spread: 0.5, weight: 0.5, waypoints: [[45.2, 3.4], [51.2, 3.4]]}
robot:
  start: {center: [4.5, 6.0], size: [2.0, 2.0], yaw: 0.0}
  goal: {center: [59.0, 6.0], size: [2.0, 2.0]}
