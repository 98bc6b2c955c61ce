# A 60 m indoor inspection corridor (x from -2 to 62 m, y from -1.3 to 1.3 m, 2.8 m high):
# doors every 6 m on both walls (offset), signs between them, pilasters, ceiling
# lights, pipes, a cable tray and pipe brackets: repeated structure as in real plants.
name: corridor
light_direction: [0.2, 0.4, 1.0]
ambient: 0.55
primitives:
  - {type: quad, origin: [-2, -1.3, 0], u: [64, 0, 0], v: [0, 2.6, 0],
     texture: {type: tiles, scale: 1.0, color: [0.55, 0.55, 0.5], color2: [0.2, 0.2, 0.2], seed: 1}}
  - {type: quad, origin: [-2, -1.3, 2.8], u: [64, 0, 0], v: [0, 2.6, 0],
     texture: {type: panels, scale: 1.0, color: [0.75, 0.75, 0.72], color2: [0.3, 0.3, 0.3], seed: 2}}
  # left wall (y = +1.3): bricks below 1.2 m, plaster above
  - {type: quad, origin: [-2, 1.3, 0], u: [64, 0, 0], v: [0, 0, 1.2],
     texture: {type: bricks, scale: 1.0, color: [0.6, 0.35, 0.25], color2: [0.75, 0.72, 0.68], seed: 3}}
  - {type: quad, origin: [-2, 1.3, 1.2], u: [64, 0, 0], v: [0, 0, 1.6],
     texture: {type: noise, scale: 0.6, color: [0.8, 0.78, 0.7], color2: [0.45, 0.44, 0.4], seed: 4}}
  # right wall (y = -1.3): metal panels
  - {type: quad, origin: [-2, -1.3, 0], u: [64, 0, 0], v: [0, 0, 2.8],
     texture: {type: panels, scale: 0.8, color: [0.55, 0.6, 0.65], color2: [0.2, 0.22, 0.25], seed: 5}}
  # end walls with large signs
  - {type: quad, origin: [-2, -1.3, 0], u: [0, 2.6, 0], v: [0, 0, 2.8],
     texture: {type: bricks, scale: 1.2, color: [0.5, 0.5, 0.55], color2: [0.8, 0.8, 0.8], seed: 6}}
  - {type: quad, origin: [62, -1.3, 0], u: [0, 2.6, 0], v: [0, 0, 2.8],
     texture: {type: bricks, scale: 1.2, color: [0.5, 0.5, 0.55], color2: [0.8, 0.8, 0.8], seed: 7}}
  - {type: quad, origin: [-1.99, -0.6, 0.9], u: [0, 1.2, 0], v: [0, 0, 1.0],
     texture: {type: poster, size: [1.2, 1.0], color: [0.9, 0.9, 0.85], color2: [0.1, 0.1, 0.3], seed: 8}}
  - {type: quad, origin: [61.99, -0.6, 0.9], u: [0, 1.2, 0], v: [0, 0, 1.0],
     texture: {type: poster, size: [1.2, 1.0], color: [0.9, 0.85, 0.6], color2: [0.5, 0.05, 0.05], seed: 9}}
  # doors: left wall every 6 m, right wall every 6 m offset by 3 m
  - {type: quad, origin: [1.0, 1.29, 0], u: [1.0, 0, 0], v: [0, 0, 2.1],
     texture: {type: door, size: [1.0, 2.1], color: [0.45, 0.3, 0.2], color2: [0.12, 0.12, 0.12], seed: 10},
     repeat: {count: 10, step: [6, 0, 0]}}
  - {type: quad, origin: [4.0, -1.29, 0], u: [1.0, 0, 0], v: [0, 0, 2.1],
     texture: {type: door, size: [1.0, 2.1], color: [0.3, 0.4, 0.55], color2: [0.15, 0.15, 0.15], seed: 11},
     repeat: {count: 10, step: [6, 0, 0]}}
  # signs / posters between doors
  - {type: quad, origin: [3.0, 1.28, 1.3], u: [0.6, 0, 0], v: [0, 0, 0.8],
     texture: {type: poster, size: [0.6, 0.8], color: [0.92, 0.92, 0.9], color2: [0.05, 0.05, 0.05], seed: 12},
     repeat: {count: 10, step: [6, 0, 0]}}
  - {type: quad, origin: [0.5, -1.28, 1.4], u: [0.8, 0, 0], v: [0, 0, 0.5],
     texture: {type: poster, size: [0.8, 0.5], color: [0.95, 0.8, 0.2], color2: [0.1, 0.1, 0.1], seed: 13},
     repeat: {count: 10, step: [6, 0, 0]}}
  # pilasters (strong vertical edges)
  - {type: box, center: [-0.5, 1.2, 1.4], size: [0.3, 0.2, 2.8],
     texture: {type: noise, scale: 0.3, color: [0.7, 0.7, 0.7], color2: [0.4, 0.4, 0.4], seed: 14},
     repeat: {count: 11, step: [6, 0, 0]}}
  - {type: box, center: [2.5, -1.2, 1.4], size: [0.3, 0.2, 2.8],
     texture: {type: noise, scale: 0.3, color: [0.65, 0.65, 0.6], color2: [0.35, 0.35, 0.3], seed: 15},
     repeat: {count: 10, step: [6, 0, 0]}}
  # ceiling lights
  - {type: box, center: [0, 0, 2.77], size: [1.2, 0.3, 0.06],
     texture: {type: stripes, scale: 0.4, color: [1.0, 1.0, 0.95], color2: [0.7, 0.7, 0.7], detail: 0.02, seed: 16},
     repeat: {count: 21, step: [3, 0, 0]}}
  # pipes along the left wall, a cable tray along the right wall
  - {type: cylinder, base: [-2, 1.0, 2.5], axis: [64, 0, 0], radius: 0.08,
     texture: {type: stripes, scale: 2.0, color: [0.7, 0.2, 0.15], color2: [0.85, 0.85, 0.8], seed: 17}}
  - {type: cylinder, base: [-2, 1.1, 2.25], axis: [64, 0, 0], radius: 0.04,
     texture: {type: noise, scale: 0.2, color: [0.75, 0.75, 0.75], color2: [0.4, 0.4, 0.4], seed: 18}}
  - {type: box, center: [30, -0.95, 2.55], size: [64, 0.35, 0.06],
     texture: {type: stripes, scale: 1.0, color: [0.25, 0.25, 0.25], color2: [0.9, 0.75, 0.1], seed: 19}}
  - {type: box, center: [0, 1.15, 2.5], size: [0.05, 0.3, 0.05],
     texture: {type: noise, scale: 0.1, color: [0.3, 0.3, 0.3], color2: [0.1, 0.1, 0.1], seed: 20},
     repeat: {count: 31, step: [2, 0, 0]}}
  # fire extinguishers and electrical cabinets
  - {type: cylinder, base: [5.5, 1.15, 0.3], axis: [0, 0, 0.55], radius: 0.09,
     texture: {type: stripes, scale: 3.0, color: [0.8, 0.05, 0.05], color2: [0.2, 0.2, 0.2], seed: 21},
     repeat: {count: 5, step: [12, 0, 0]}}
  - {type: box, center: [8.0, -1.1, 1.0], size: [0.8, 0.4, 2.0],
     texture: {type: panels, scale: 0.5, color: [0.6, 0.62, 0.55], color2: [0.2, 0.2, 0.2], seed: 22},
     repeat: {count: 5, step: [12, 0, 0]}}
  # yellow floor markings along both walls
  - {type: quad, origin: [-2, 1.0, 0.001], u: [64, 0, 0], v: [0, 0.08, 0],
     texture: {type: noise, scale: 0.2, color: [0.9, 0.8, 0.1], color2: [0.6, 0.5, 0.1], seed: 23}}
  - {type: quad, origin: [-2, -1.08, 0.001], u: [64, 0, 0], v: [0, 0.08, 0],
     texture: {type: noise, scale: 0.2, color: [0.9, 0.8, 0.1], color2: [0.6, 0.5, 0.1], seed: 24}}
