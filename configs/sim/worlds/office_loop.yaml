# An office floor with a loop: corridors 3 m wide around a block of offices (outer walls
# x in [-10, 10], y in [-7, 7]; the block x in [-7, 7], y in [-4, 4]; 2.8 m high). The
# south and west corridors have doors, posters, notice boards and pilasters; the east
# side is an open office (desks, cabinets); the middle 8 m of the north corridor are
# plain plaster on both walls: a texture-poor stretch. Walls overlap at their seams by
# 5 cm (and reach past floor and ceiling), so no ray slips through a corner.
name: office_loop
light_direction: [0.3, 0.2, 1.0]
ambient: 0.55
primitives:
  - {type: quad, origin: [-10.1, -7.1, 0], u: [20.2, 0, 0], v: [0, 14.2, 0],
     texture: {type: tiles, scale: 0.6, color: [0.45, 0.42, 0.38], color2: [0.25, 0.23, 0.2], seed: 1}}
  - {type: quad, origin: [-10.1, -7.1, 2.8], u: [20.2, 0, 0], v: [0, 14.2, 0],
     texture: {type: panels, scale: 1.2, color: [0.78, 0.78, 0.75], color2: [0.35, 0.35, 0.35], seed: 2}}
  # outer walls
  - {type: quad, origin: [-10.05, -7, -0.05], u: [20.1, 0, 0], v: [0, 0, 2.9],
     texture: {type: bricks, scale: 1.0, color: [0.6, 0.4, 0.3], color2: [0.78, 0.76, 0.7], seed: 3}}
  - {type: quad, origin: [-10.05, 7, -0.05], u: [6.1, 0, 0], v: [0, 0, 2.9],
     texture: {type: panels, scale: 0.9, color: [0.55, 0.6, 0.66], color2: [0.2, 0.22, 0.26], seed: 4}}
  - {type: quad, origin: [-4.05, 7, -0.05], u: [8.1, 0, 0], v: [0, 0, 2.9],
     texture: {type: noise, scale: 1.5, color: [0.8, 0.79, 0.75], color2: [0.73, 0.72, 0.68], seed: 5}}
  - {type: quad, origin: [3.95, 7, -0.05], u: [6.1, 0, 0], v: [0, 0, 2.9],
     texture: {type: panels, scale: 0.9, color: [0.55, 0.6, 0.66], color2: [0.2, 0.22, 0.26], seed: 6}}
  - {type: quad, origin: [-10, -7.05, -0.05], u: [0, 14.1, 0], v: [0, 0, 2.9],
     texture: {type: noise, scale: 0.5, color: [0.7, 0.68, 0.62], color2: [0.35, 0.33, 0.3], seed: 7}}
  - {type: quad, origin: [10, -7.05, -0.05], u: [0, 14.1, 0], v: [0, 0, 2.9],
     texture: {type: bricks, scale: 1.4, color: [0.5, 0.5, 0.55], color2: [0.8, 0.8, 0.8], seed: 8}}
  # the office block's walls (south, north, west, east faces)
  - {type: quad, origin: [-7.05, -4, -0.05], u: [14.1, 0, 0], v: [0, 0, 2.9],
     texture: {type: noise, scale: 0.4, color: [0.75, 0.72, 0.62], color2: [0.45, 0.42, 0.36], seed: 9}}
  - {type: quad, origin: [-7.05, 4, -0.05], u: [3.1, 0, 0], v: [0, 0, 2.9],
     texture: {type: bricks, scale: 1.0, color: [0.55, 0.5, 0.45], color2: [0.8, 0.8, 0.78], seed: 10}}
  - {type: quad, origin: [-4.05, 4, -0.05], u: [8.1, 0, 0], v: [0, 0, 2.9],
     texture: {type: noise, scale: 1.5, color: [0.79, 0.78, 0.74], color2: [0.72, 0.71, 0.67], seed: 11}}
  - {type: quad, origin: [3.95, 4, -0.05], u: [3.1, 0, 0], v: [0, 0, 2.9],
     texture: {type: bricks, scale: 1.0, color: [0.55, 0.5, 0.45], color2: [0.8, 0.8, 0.78], seed: 12}}
  - {type: quad, origin: [-7, -4.05, -0.05], u: [0, 8.1, 0], v: [0, 0, 2.9],
     texture: {type: panels, scale: 0.7, color: [0.6, 0.55, 0.5], color2: [0.25, 0.22, 0.2], seed: 13}}
  - {type: quad, origin: [7, -4.05, -0.05], u: [0, 8.1, 0], v: [0, 0, 2.9],
     texture: {type: noise, scale: 0.3, color: [0.65, 0.7, 0.72], color2: [0.3, 0.33, 0.35], seed: 14}}
  # doors along the south corridor (block side and outer side) and the west corridor
  - {type: quad, origin: [-6, -4.01, 0], u: [1.0, 0, 0], v: [0, 0, 2.1],
     texture: {type: door, size: [1.0, 2.1], color: [0.45, 0.3, 0.2], color2: [0.12, 0.12, 0.12], seed: 15},
     repeat: {count: 5, step: [3, 0, 0]}}
  - {type: quad, origin: [-4.5, -6.99, 0], u: [1.0, 0, 0], v: [0, 0, 2.1],
     texture: {type: door, size: [1.0, 2.1], color: [0.3, 0.4, 0.55], color2: [0.15, 0.15, 0.15], seed: 16},
     repeat: {count: 4, step: [4, 0, 0]}}
  - {type: quad, origin: [-7.01, -2.5, 0], u: [0, 1.0, 0], v: [0, 0, 2.1],
     texture: {type: door, size: [1.0, 2.1], color: [0.5, 0.35, 0.25], color2: [0.1, 0.1, 0.1], seed: 17},
     repeat: {count: 2, step: [0, 3.5, 0]}}
  # posters and notice boards
  - {type: quad, origin: [-4.5, -4.02, 1.2], u: [0.8, 0, 0], v: [0, 0, 0.6],
     texture: {type: poster, size: [0.8, 0.6], color: [0.95, 0.92, 0.85], color2: [0.1, 0.1, 0.3], seed: 18},
     repeat: {count: 5, step: [3, 0, 0]}}
  - {type: quad, origin: [-8, -6.98, 1.1], u: [1.2, 0, 0], v: [0, 0, 0.9],
     texture: {type: poster, size: [1.2, 0.9], color: [0.9, 0.85, 0.6], color2: [0.5, 0.05, 0.05], seed: 19},
     repeat: {count: 4, step: [4, 0, 0]}}
  - {type: quad, origin: [-9.99, -5, 1.0], u: [0, 2.0, 0], v: [0, 0, 1.2],
     texture: {type: poster, size: [2.0, 1.2], color: [0.85, 0.9, 0.95], color2: [0.3, 0.05, 0.05], seed: 20},
     repeat: {count: 3, step: [0, 4, 0]}}
  - {type: quad, origin: [-8.5, 6.99, 1.0], u: [1.5, 0, 0], v: [0, 0, 1.0],
     texture: {type: checker, scale: 0.1, color: [0.95, 0.95, 0.95], color2: [0.05, 0.05, 0.05], detail: 0.03, seed: 21}}
  - {type: quad, origin: [5.5, 6.99, 1.0], u: [1.5, 0, 0], v: [0, 0, 1.0],
     texture: {type: poster, size: [1.5, 1.0], color: [0.8, 0.9, 0.8], color2: [0.05, 0.3, 0.05], seed: 22}}
  # pilasters in the south and west corridors
  - {type: box, center: [-7.5, -6.9, 1.4], size: [0.3, 0.2, 2.8],
     texture: {type: noise, scale: 0.3, color: [0.7, 0.7, 0.7], color2: [0.4, 0.4, 0.4], seed: 23},
     repeat: {count: 5, step: [4, 0, 0]}}
  - {type: box, center: [-9.9, -3, 1.4], size: [0.2, 0.3, 2.8],
     texture: {type: noise, scale: 0.3, color: [0.65, 0.65, 0.6], color2: [0.35, 0.35, 0.3], seed: 24},
     repeat: {count: 2, step: [0, 5, 0]}}
  # the open office on the east side: desks and cabinets against the walls
  - {type: box, center: [9.6, -5, 0.37], size: [0.8, 1.6, 0.75],
     texture: {type: panels, scale: 0.4, color: [0.55, 0.45, 0.35], color2: [0.2, 0.15, 0.1], seed: 25},
     repeat: {count: 4, step: [0, 3.2, 0]}}
  - {type: box, center: [7.3, -2.5, 0.9], size: [0.6, 1.0, 1.8],
     texture: {type: stripes, scale: 0.3, color: [0.6, 0.6, 0.65], color2: [0.25, 0.25, 0.3], seed: 26},
     repeat: {count: 3, step: [0, 2.5, 0]}}
  - {type: quad, origin: [9.99, -2, 1.2], u: [0, 2.5, 0], v: [0, 0, 1.0],
     texture: {type: poster, size: [2.5, 1.0], color: [0.9, 0.9, 0.95], color2: [0.1, 0.2, 0.5], seed: 27}}
  # ceiling lights along the corridors
  - {type: box, center: [-8, -5.5, 2.77], size: [1.2, 0.3, 0.06],
     texture: {type: stripes, scale: 0.4, color: [1.0, 1.0, 0.95], color2: [0.7, 0.7, 0.7], detail: 0.02, seed: 28},
     repeat: {count: 6, step: [3.2, 0, 0]}}
  - {type: box, center: [-8, 5.5, 2.77], size: [1.2, 0.3, 0.06],
     texture: {type: stripes, scale: 0.4, color: [1.0, 1.0, 0.95], color2: [0.7, 0.7, 0.7], detail: 0.02, seed: 29},
     repeat: {count: 6, step: [3.2, 0, 0]}}
