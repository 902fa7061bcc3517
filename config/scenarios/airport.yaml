# Airport departure hall (60 m x 40 m): passengers from the doors to the check-in queues
# and on through security, arrivals the other way, people crossing the concourse and
# browsing the shops.
name: airport
map: airport
pedestrians: 100
seed: 3
flows:
  - {name: checkin_west, mode: respawn, spread: 1.2, weight: 2, waypoints: [[10.0, 3.0], [10.0, 34.7], [54.5, 13.4], [59.5, 13.4]]}
  - {name: checkin_middle, mode: respawn, spread: 1.2, weight: 2, waypoints: [[30.0, 3.0], [26.0, 34.7], [54.5, 16.6], [59.5, 16.6]]}
  - {name: checkin_east, mode: respawn, spread: 1.2, weight: 2, waypoints: [[50.0, 3.0], [42.0, 34.7], [54.5, 10.2], [59.5, 10.2]]}
  - {name: arrivals, mode: respawn, spread: 0.8, weight: 1, waypoints: [[59.5, 19.8], [54.5, 19.8], [30.0, 22.0], [30.0, 3.0]]}
  - {name: crossing_a, mode: pingpong, spread: 2.0, weight: 1, waypoints: [[5.0, 12.0], [47.0, 26.0]]}
  - {name: crossing_b, mode: pingpong, spread: 2.0, weight: 1, waypoints: [[5.0, 26.0], [47.0, 12.0]]}
  - {name: shops, mode: pingpong, spread: 1.0, weight: 1, waypoints: [[19.0, 3.2], [39.0, 3.2]]}
robot:
  start: {center: [6.0, 6.0], size: [3.0, 3.0], yaw: 0.785}
  goal: {center: [44.0, 27.0], size: [3.0, 2.0]}
