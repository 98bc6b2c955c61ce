# A 20 x 20 x 10 m industrial hall (x, y in [-10, 10], z in [0, 10]) like EuRoC's
# machine hall: concrete floor, brick and panel walls, machines, tanks, pipes,
# columns, shelves and a gantry.
name: machine_hall
light_direction: [0.4, 0.1, 1.0]
ambient: 0.5
primitives:
  - {type: quad, origin: [-10, -10, 0], u: [20, 0, 0], v: [0, 20, 0],
     texture: {type: noise, scale: 0.8, color: [0.55, 0.55, 0.52], color2: [0.25, 0.25, 0.24], seed: 1}}
  - {type: quad, origin: [-10, -10, 10], u: [20, 0, 0], v: [0, 20, 0],
     texture: {type: panels, scale: 3.0, color: [0.6, 0.6, 0.62], color2: [0.2, 0.2, 0.2], seed: 2}}
  - {type: quad, origin: [-10, -10, 0], u: [20, 0, 0], v: [0, 0, 10],
     texture: {type: bricks, scale: 2.0, color: [0.55, 0.3, 0.22], color2: [0.7, 0.68, 0.6], seed: 3}}
  - {type: quad, origin: [-10, 10, 0], u: [20, 0, 0], v: [0, 0, 10],
     texture: {type: panels, scale: 2.0, color: [0.5, 0.55, 0.5], color2: [0.15, 0.15, 0.15], seed: 4}}
  - {type: quad, origin: [-10, -10, 0], u: [0, 20, 0], v: [0, 0, 10],
     texture: {type: bricks, scale: 2.0, color: [0.5, 0.5, 0.5], color2: [0.75, 0.75, 0.75], seed: 5}}
  - {type: quad, origin: [10, -10, 0], u: [0, 20, 0], v: [0, 0, 10],
     texture: {type: panels, scale: 2.5, color: [0.45, 0.5, 0.6], color2: [0.2, 0.2, 0.25], seed: 6}}
  # floor markings and doors
  - {type: quad, origin: [-8, -0.1, 0.005], u: [16, 0, 0], v: [0, 0.2, 0],
     texture: {type: noise, scale: 0.3, color: [0.9, 0.8, 0.1], color2: [0.6, 0.5, 0.05], seed: 7}}
  - {type: quad, origin: [-2, 9.99, 0], u: [4, 0, 0], v: [0, 0, 5],
     texture: {type: door, scale: 2.0, size: [4, 5], color: [0.4, 0.45, 0.5], color2: [0.1, 0.1, 0.1], seed: 8}}
  - {type: quad, origin: [9.99, -3, 2], u: [0, 2, 0], v: [0, 0, 1.5],
     texture: {type: poster, size: [2, 1.5], color: [0.95, 0.95, 0.9], color2: [0.6, 0.05, 0.05], seed: 9}}
  - {type: quad, origin: [-6, -9.99, 1.5], u: [1.5, 0, 0], v: [0, 0, 1.0],
     texture: {type: poster, size: [1.5, 1.0], color: [0.95, 0.85, 0.1], color2: [0.05, 0.05, 0.05], seed: 10},
     repeat: {count: 5, step: [3, 0, 0]}}
  # machines
  - {type: box, center: [-5, -5, 1.5], size: [4, 3, 3],
     texture: {type: panels, scale: 0.6, color: [0.3, 0.45, 0.6], color2: [0.1, 0.1, 0.1], seed: 11}}
  - {type: box, center: [-5, -5, 3.3], size: [2, 1.5, 0.6],
     texture: {type: stripes, scale: 1.0, color: [0.3, 0.3, 0.3], color2: [0.9, 0.6, 0.1], seed: 12}}
  - {type: box, center: [5, -6, 1.0], size: [3, 2, 2], yaw_deg: 20,
     texture: {type: panels, scale: 0.4, color: [0.6, 0.55, 0.2], color2: [0.15, 0.15, 0.1], seed: 13}}
  - {type: box, center: [6, 5, 2.0], size: [2.5, 5, 4],
     texture: {type: panels, scale: 0.8, color: [0.55, 0.55, 0.58], color2: [0.1, 0.1, 0.1], seed: 14}}
  - {type: box, center: [-6, 6, 0.75], size: [1.2, 1.2, 1.5],
     texture: {type: noise, scale: 0.2, color: [0.6, 0.45, 0.3], color2: [0.3, 0.2, 0.1], seed: 15},
     repeat: {count: 3, step: [1.5, 0, 0]}}
  # tanks and columns
  - {type: cylinder, base: [0, 6, 0], axis: [0, 0, 6], radius: 1.2,
     texture: {type: panels, scale: 0.8, color: [0.7, 0.7, 0.72], color2: [0.3, 0.3, 0.3], seed: 16}}
  - {type: cylinder, base: [-8, -1, 0], axis: [0, 0, 10], radius: 0.3,
     texture: {type: stripes, scale: 5.0, color: [0.75, 0.75, 0.7], color2: [0.8, 0.3, 0.05], seed: 17},
     repeat: {count: 3, step: [8, 0, 0]}}
  # pipes (horizontal runs) with brackets
  - {type: cylinder, base: [-10, 9.4, 4], axis: [20, 0, 0], radius: 0.2,
     texture: {type: stripes, scale: 4.0, color: [0.2, 0.45, 0.2], color2: [0.8, 0.8, 0.8], seed: 18}}
  - {type: cylinder, base: [-10, 9.0, 3.2], axis: [20, 0, 0], radius: 0.1,
     texture: {type: noise, scale: 0.2, color: [0.7, 0.7, 0.7], color2: [0.4, 0.4, 0.4], seed: 19}}
  - {type: cylinder, base: [9.4, -10, 5], axis: [0, 20, 0], radius: 0.15,
     texture: {type: stripes, scale: 4.0, color: [0.75, 0.2, 0.1], color2: [0.8, 0.8, 0.8], seed: 20}}
  - {type: box, center: [-9, 9.3, 3.6], size: [0.1, 1.2, 0.1],
     texture: {type: noise, scale: 0.1, color: [0.25, 0.25, 0.25], color2: [0.1, 0.1, 0.1], seed: 21},
     repeat: {count: 10, step: [2, 0, 0]}}
  # shelves (strong horizontal edges)
  - {type: box, center: [-9.5, -6, 0.05], size: [0.8, 4, 0.05],
     texture: {type: wood, scale: 0.5, color: [0.6, 0.5, 0.35], seed: 22},
     repeat: {count: 5, step: [0, 0, 0.6]}}
  - {type: box, center: [-9.5, -5.5, 1.0], size: [0.6, 0.5, 0.4],
     texture: {type: poster, size: [0.5, 0.4], color: [0.8, 0.7, 0.5], color2: [0.1, 0.1, 0.1], seed: 23},
     repeat: {count: 6, step: [0, -0.6, 0]}}
  # gantry crane
  - {type: box, center: [0, 0, 8], size: [20, 0.5, 0.6],
     texture: {type: stripes, scale: 2.0, color: [0.9, 0.7, 0.1], color2: [0.1, 0.1, 0.1], seed: 24}}
  - {type: box, center: [0, -9.7, 8], size: [20, 0.4, 0.4],
     texture: {type: noise, scale: 0.3, color: [0.4, 0.4, 0.4], color2: [0.2, 0.2, 0.2], seed: 25}}
