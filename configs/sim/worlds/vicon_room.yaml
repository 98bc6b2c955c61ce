# An 8 x 8 x 4 m motion-capture room (x, y in [-4, 4], z in [0, 4]) cluttered like
# EuRoC's V1/V2 room: dark floor with mats, panelled walls with posters, boxes,
# mattresses, a checkerboard, columns and a truss.
name: vicon_room
light_direction: [0.3, -0.2, 1.0]
ambient: 0.5
primitives:
  - {type: quad, origin: [-4, -4, 0], u: [8, 0, 0], v: [0, 8, 0],
     texture: {type: noise, scale: 0.4, color: [0.35, 0.35, 0.38], color2: [0.12, 0.12, 0.14], seed: 1}}
  - {type: quad, origin: [-4, -4, 4], u: [8, 0, 0], v: [0, 8, 0],
     texture: {type: panels, scale: 1.5, color: [0.7, 0.7, 0.7], color2: [0.3, 0.3, 0.3], seed: 2}}
  - {type: quad, origin: [-4, -4, 0], u: [8, 0, 0], v: [0, 0, 4],
     texture: {type: panels, scale: 1.0, color: [0.62, 0.62, 0.6], color2: [0.2, 0.2, 0.2], seed: 3}}
  - {type: quad, origin: [-4, 4, 0], u: [8, 0, 0], v: [0, 0, 4],
     texture: {type: bricks, scale: 1.5, color: [0.55, 0.5, 0.45], color2: [0.8, 0.8, 0.78], seed: 4}}
  - {type: quad, origin: [-4, -4, 0], u: [0, 8, 0], v: [0, 0, 4],
     texture: {type: noise, scale: 0.5, color: [0.7, 0.68, 0.6], color2: [0.35, 0.33, 0.3], seed: 5}}
  - {type: quad, origin: [4, -4, 0], u: [0, 8, 0], v: [0, 0, 4],
     texture: {type: panels, scale: 0.7, color: [0.5, 0.55, 0.6], color2: [0.2, 0.2, 0.25], seed: 6}}
  # floor mats
  - {type: quad, origin: [-2.5, -2.5, 0.005], u: [2, 0, 0], v: [0, 2, 0],
     texture: {type: tiles, scale: 2.0, color: [0.15, 0.2, 0.35], color2: [0.05, 0.05, 0.05], seed: 7}}
  - {type: quad, origin: [0.5, 0.5, 0.005], u: [2, 0, 0], v: [0, 2, 0],
     texture: {type: tiles, scale: 2.0, color: [0.35, 0.15, 0.1], color2: [0.05, 0.05, 0.05], seed: 8}}
  # posters and a checkerboard on the walls
  - {type: quad, origin: [-3, -3.99, 1.0], u: [1.2, 0, 0], v: [0, 0, 1.6],
     texture: {type: poster, size: [1.2, 1.6], color: [0.9, 0.9, 0.88], color2: [0.1, 0.1, 0.3], seed: 9},
     repeat: {count: 4, step: [1.8, 0, 0]}}
  - {type: quad, origin: [3.99, -2, 0.8], u: [0, 1.4, 0], v: [0, 0, 1.0],
     texture: {type: checker, scale: 0.1, color: [0.95, 0.95, 0.95], color2: [0.05, 0.05, 0.05], detail: 0.03, seed: 10}}
  - {type: quad, origin: [-3.99, -1, 1.2], u: [0, 2, 0], v: [0, 0, 1.2],
     texture: {type: poster, size: [2.0, 1.2], color: [0.85, 0.9, 0.95], color2: [0.3, 0.05, 0.05], seed: 11}}
  - {type: quad, origin: [-2, 3.99, 0], u: [1.0, 0, 0], v: [0, 0, 2.1],
     texture: {type: door, size: [1.0, 2.1], color: [0.5, 0.5, 0.55], color2: [0.1, 0.1, 0.1], seed: 12}}
  # clutter: boxes, mattresses, a table
  - {type: box, center: [-3, 2.5, 0.4], size: [1.2, 1.6, 0.8], yaw_deg: 10,
     texture: {type: noise, scale: 0.15, color: [0.7, 0.55, 0.35], color2: [0.4, 0.3, 0.2], seed: 13}}
  - {type: box, center: [-3, 2.5, 1.0], size: [0.6, 0.6, 0.4], yaw_deg: -15,
     texture: {type: poster, size: [0.6, 0.6], color: [0.8, 0.7, 0.5], color2: [0.1, 0.1, 0.1], seed: 14}}
  - {type: box, center: [2.8, 2.8, 0.5], size: [2.0, 1.0, 1.0], yaw_deg: 40,
     texture: {type: tiles, scale: 0.4, color: [0.3, 0.45, 0.3], color2: [0.1, 0.15, 0.1], seed: 15}}
  - {type: box, center: [3.2, -3.2, 0.15], size: [1.4, 1.9, 0.3],
     texture: {type: noise, scale: 0.2, color: [0.2, 0.3, 0.6], color2: [0.1, 0.1, 0.25], seed: 16}}
  - {type: box, center: [1.5, -3.3, 0.75], size: [1.6, 0.8, 0.05],
     texture: {type: wood, scale: 1.0, color: [0.6, 0.45, 0.3], seed: 17}}
  - {type: box, center: [1.5, -3.3, 0.37], size: [1.5, 0.7, 0.7],
     texture: {type: panels, scale: 0.3, color: [0.3, 0.3, 0.3], color2: [0.1, 0.1, 0.1], seed: 18}}
  - {type: box, center: [-1.0, -3.4, 0.3], size: [0.6, 0.6, 0.6], yaw_deg: 25,
     texture: {type: bricks, scale: 0.5, color: [0.7, 0.6, 0.3], color2: [0.2, 0.2, 0.2], seed: 19}}
  # columns and an overhead truss with cameras
  - {type: cylinder, base: [-3.6, -3.6, 0], axis: [0, 0, 4], radius: 0.15,
     texture: {type: stripes, scale: 4.0, color: [0.8, 0.8, 0.8], color2: [0.2, 0.2, 0.2], seed: 20}}
  - {type: cylinder, base: [3.6, 3.6, 0], axis: [0, 0, 4], radius: 0.15,
     texture: {type: stripes, scale: 4.0, color: [0.8, 0.8, 0.8], color2: [0.2, 0.2, 0.2], seed: 21}}
  - {type: cylinder, base: [-4, 3.5, 3.6], axis: [8, 0, 0], radius: 0.05,
     texture: {type: noise, scale: 0.1, color: [0.3, 0.3, 0.3], color2: [0.1, 0.1, 0.1], seed: 22},
     repeat: {count: 3, step: [0, -3.5, 0]}}
  - {type: box, center: [-3, 3.5, 3.45], size: [0.15, 0.15, 0.15],
     texture: {type: noise, scale: 0.05, color: [0.1, 0.1, 0.1], color2: [0.5, 0.5, 0.5], seed: 23},
     repeat: {count: 4, step: [2, 0, 0]}}
