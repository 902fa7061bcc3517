# Supermarket (40 m x 30 m): shoppers up and down the aisles, a loop around the store,
# a checkout stream from the entrance to the tills, the produce section.
name: supermarket
map: supermarket
pedestrians: 100
seed: 2
flows:
  - {name: aisle_a, mode: pingpong, spread: 0.5, weight: 1, waypoints: [[6.1, 8.0], [6.1, 28.0]]}
  - {name: aisle_c, mode: pingpong, spread: 0.5, weight: 1, waypoints: [[12.5, 8.0], [12.5, 28.0]]}
  - {name: aisle_f, mode: pingpong, spread: 0.5, weight: 1, waypoints: [[22.1, 8.0], [22.1, 28.0]]}
  - {name: aisle_h, mode: pingpong, spread: 0.5, weight: 1, waypoints: [[28.5, 8.0], [28.5, 28.0]]}
  - {name: store_loop, mode: loop, spread: 0.8, weight: 3, waypoints: [[3.0, 8.0], [32.8, 8.0], [32.8, 28.0], [3.0, 28.0]]}
  - {name: checkout, mode: respawn, spread: 1.0, weight: 2, waypoints: [[33.0, 3.0], [32.8, 12.0], [18.9, 17.2], [9.9, 7.8], [9.9, 2.6]]}
  - {name: produce, mode: pingpong, spread: 0.6, weight: 1, waypoints: [[32.8, 9.0], [39.1, 27.0]]}
robot:
  start: {center: [33.0, 3.5], size: [3.0, 1.5], yaw: 1.5708}
  goal: {center: [6.1, 28.0], size: [1.0, 1.5]}
