# A 12 x 12 x 4 m hall (x, y in [-6, 6], z in [0, 4]) for replaying TUM fr2's Pioneer
# runs (pioneer_360: x -2.0..2.2, y -2.1..2.3; pioneer_slam: x -3.3..2.2, y -2.7..3.2):
# tiled floor, shelving, crates and pillars along three walls, posters and doors; the
# fourth wall (x = +6) is plain plaster with a few fixtures, a texture-poor view.
name: hall
light_direction: [0.25, -0.35, 1.0]
ambient: 0.5
primitives:
  - {type: quad, origin: [-6, -6, 0], u: [12, 0, 0], v: [0, 12, 0],
     texture: {type: tiles, scale: 1.2, color: [0.5, 0.5, 0.47], color2: [0.22, 0.22, 0.2], seed: 1}}
  - {type: quad, origin: [-6, -6, 4], u: [12, 0, 0], v: [0, 12, 0],
     texture: {type: panels, scale: 1.5, color: [0.75, 0.75, 0.72], color2: [0.35, 0.35, 0.35], seed: 2}}
  # walls: y = -6 bricks, y = +6 metal panels, x = -6 concrete, x = +6 plain plaster
  - {type: quad, origin: [-6, -6, 0], u: [12, 0, 0], v: [0, 0, 4],
     texture: {type: bricks, scale: 1.2, color: [0.58, 0.36, 0.27], color2: [0.78, 0.75, 0.7], seed: 3}}
  - {type: quad, origin: [-6, 6, 0], u: [12, 0, 0], v: [0, 0, 4],
     texture: {type: panels, scale: 0.8, color: [0.5, 0.56, 0.62], color2: [0.18, 0.2, 0.24], seed: 4}}
  - {type: quad, origin: [-6, -6, 0], u: [0, 12, 0], v: [0, 0, 4],
     texture: {type: noise, scale: 0.5, color: [0.68, 0.66, 0.6], color2: [0.32, 0.31, 0.28], seed: 5}}
  - {type: quad, origin: [6, -6, 0], u: [0, 12, 0], v: [0, 0, 4],
     texture: {type: noise, scale: 1.5, color: [0.8, 0.79, 0.75], color2: [0.72, 0.71, 0.67], seed: 6}}
  # the plain wall's few fixtures: a door, a fire extinguisher sign, a switch box
  - {type: quad, origin: [5.99, -1.0, 0], u: [0, 1.0, 0], v: [0, 0, 2.1],
     texture: {type: door, size: [1.0, 2.1], color: [0.45, 0.32, 0.22], color2: [0.12, 0.12, 0.12], seed: 7}}
  - {type: quad, origin: [5.99, 2.5, 1.4], u: [0, 0.4, 0], v: [0, 0, 0.4],
     texture: {type: poster, size: [0.4, 0.4], color: [0.9, 0.15, 0.1], color2: [0.95, 0.95, 0.9], seed: 8}}
  - {type: box, center: [5.9, -3.5, 1.3], size: [0.2, 0.5, 0.7],
     texture: {type: panels, scale: 0.3, color: [0.6, 0.6, 0.62], color2: [0.25, 0.25, 0.25], seed: 9}}
  # posters and doors on the other walls
  - {type: quad, origin: [-5, -5.99, 1.0], u: [1.2, 0, 0], v: [0, 0, 1.6],
     texture: {type: poster, size: [1.2, 1.6], color: [0.9, 0.9, 0.88], color2: [0.1, 0.1, 0.3], seed: 10},
     repeat: {count: 5, step: [2.2, 0, 0]}}
  - {type: quad, origin: [-4.5, 5.99, 0], u: [1.0, 0, 0], v: [0, 0, 2.1],
     texture: {type: door, size: [1.0, 2.1], color: [0.3, 0.4, 0.55], color2: [0.15, 0.15, 0.15], seed: 11},
     repeat: {count: 3, step: [3.5, 0, 0]}}
  - {type: quad, origin: [-5.99, -4, 1.2], u: [0, 2, 0], v: [0, 0, 1.2],
     texture: {type: poster, size: [2.0, 1.2], color: [0.85, 0.9, 0.95], color2: [0.3, 0.05, 0.05], seed: 12},
     repeat: {count: 3, step: [0, 3, 0]}}
  - {type: quad, origin: [-5.99, 4.3, 0.8], u: [0, 1.4, 0], v: [0, 0, 1.0],
     texture: {type: checker, scale: 0.1, color: [0.95, 0.95, 0.95], color2: [0.05, 0.05, 0.05], detail: 0.03, seed: 13}}
  # shelving along y = +6 and crates along y = -6 and x = -6
  - {type: box, center: [-2.5, 5.4, 1.0], size: [3.0, 0.8, 2.0],
     texture: {type: stripes, scale: 0.5, color: [0.3, 0.35, 0.6], color2: [0.8, 0.55, 0.2], seed: 14},
     repeat: {count: 2, step: [5.0, 0, 0]}}
  - {type: box, center: [-3.5, -5.2, 0.45], size: [1.2, 1.0, 0.9], yaw_deg: 8,
     texture: {type: noise, scale: 0.15, color: [0.7, 0.55, 0.35], color2: [0.4, 0.3, 0.2], seed: 15},
     repeat: {count: 3, step: [3.2, 0, 0]}}
  - {type: box, center: [-3.5, -5.2, 1.15], size: [0.6, 0.6, 0.5], yaw_deg: -12,
     texture: {type: poster, size: [0.6, 0.6], color: [0.8, 0.7, 0.5], color2: [0.1, 0.1, 0.1], seed: 16},
     repeat: {count: 3, step: [3.2, 0, 0]}}
  - {type: box, center: [-5.3, 1.5, 0.6], size: [1.0, 2.0, 1.2], yaw_deg: 5,
     texture: {type: panels, scale: 0.4, color: [0.35, 0.5, 0.35], color2: [0.12, 0.2, 0.12], seed: 17}}
  # pillars in the corners of the free floor
  - {type: cylinder, base: [-4.7, -4.7, 0], axis: [0, 0, 4], radius: 0.25,
     texture: {type: stripes, scale: 0.6, color: [0.85, 0.8, 0.2], color2: [0.1, 0.1, 0.1], seed: 18}}
  - {type: cylinder, base: [4.7, -4.7, 0], axis: [0, 0, 4], radius: 0.25,
     texture: {type: noise, scale: 0.2, color: [0.7, 0.7, 0.7], color2: [0.4, 0.4, 0.4], seed: 19}}
  - {type: cylinder, base: [-4.7, 4.7, 0], axis: [0, 0, 4], radius: 0.25,
     texture: {type: noise, scale: 0.2, color: [0.7, 0.7, 0.7], color2: [0.4, 0.4, 0.4], seed: 20}}
  - {type: cylinder, base: [4.7, 4.7, 0], axis: [0, 0, 4], radius: 0.25,
     texture: {type: stripes, scale: 0.6, color: [0.85, 0.8, 0.2], color2: [0.1, 0.1, 0.1], seed: 21}}
