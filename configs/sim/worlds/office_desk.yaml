# A table-top scene like TUM fr1/desk: a 4 x 4 x 2.8 m office (x, y in [-2, 2]) with a
# wooden desk at the centre (top at 0.75 m) holding a monitor, keyboard, books, a mug,
# papers and a box; posters and a door on the walls.
name: office_desk
light_direction: [0.2, 0.3, 1.0]
ambient: 0.55
primitives:
  - {type: quad, origin: [-2, -2, 0], u: [4, 0, 0], v: [0, 4, 0],
     texture: {type: tiles, scale: 1.0, color: [0.5, 0.45, 0.4], color2: [0.2, 0.2, 0.2], seed: 1}}
  - {type: quad, origin: [-2, -2, 2.8], u: [4, 0, 0], v: [0, 4, 0],
     texture: {type: panels, scale: 1.0, color: [0.8, 0.8, 0.8], color2: [0.4, 0.4, 0.4], seed: 2}}
  - {type: quad, origin: [-2, -2, 0], u: [4, 0, 0], v: [0, 0, 2.8],
     texture: {type: noise, scale: 0.4, color: [0.8, 0.78, 0.72], color2: [0.5, 0.48, 0.44], seed: 3}}
  - {type: quad, origin: [-2, 2, 0], u: [4, 0, 0], v: [0, 0, 2.8],
     texture: {type: bricks, scale: 1.0, color: [0.7, 0.68, 0.62], color2: [0.45, 0.43, 0.4], seed: 4}}
  - {type: quad, origin: [-2, -2, 0], u: [0, 4, 0], v: [0, 0, 2.8],
     texture: {type: noise, scale: 0.3, color: [0.7, 0.75, 0.8], color2: [0.4, 0.45, 0.5], seed: 5}}
  - {type: quad, origin: [2, -2, 0], u: [0, 4, 0], v: [0, 0, 2.8],
     texture: {type: noise, scale: 0.3, color: [0.75, 0.72, 0.65], color2: [0.45, 0.42, 0.38], seed: 6}}
  - {type: quad, origin: [-1.0, 1.99, 1.0], u: [0.8, 0, 0], v: [0, 0, 1.1],
     texture: {type: poster, size: [0.8, 1.1], color: [0.9, 0.9, 0.85], color2: [0.1, 0.2, 0.5], seed: 7}}
  - {type: quad, origin: [0.4, 1.99, 1.2], u: [0.6, 0, 0], v: [0, 0, 0.8],
     texture: {type: poster, size: [0.6, 0.8], color: [0.95, 0.9, 0.6], color2: [0.5, 0.1, 0.1], seed: 8}}
  - {type: quad, origin: [1.99, -1.5, 0], u: [0, 1.0, 0], v: [0, 0, 2.1],
     texture: {type: door, size: [1.0, 2.1], color: [0.55, 0.4, 0.25], color2: [0.15, 0.15, 0.15], seed: 9}}
  - {type: quad, origin: [-1.99, -0.8, 1.0], u: [0, 1.2, 0], v: [0, 0, 0.9],
     texture: {type: checker, scale: 0.06, color: [0.95, 0.95, 0.95], color2: [0.05, 0.05, 0.05], detail: 0.03, seed: 10}}
  # desk: top and legs
  - {type: box, center: [0, 0.6, 0.73], size: [1.6, 0.8, 0.04],
     texture: {type: wood, scale: 1.0, color: [0.62, 0.45, 0.28], seed: 11}}
  - {type: box, center: [-0.75, 0.25, 0.355], size: [0.05, 0.05, 0.71],
     texture: {type: noise, scale: 0.1, color: [0.3, 0.3, 0.3], color2: [0.1, 0.1, 0.1], seed: 12},
     repeat: {count: 2, step: [1.5, 0, 0]}}
  - {type: box, center: [-0.75, 0.95, 0.355], size: [0.05, 0.05, 0.71],
     texture: {type: noise, scale: 0.1, color: [0.3, 0.3, 0.3], color2: [0.1, 0.1, 0.1], seed: 13},
     repeat: {count: 2, step: [1.5, 0, 0]}}
  # objects on the desk
  - {type: box, center: [0, 0.85, 1.0], size: [0.55, 0.04, 0.35],
     texture: {type: poster, size: [0.55, 0.35], color: [0.2, 0.3, 0.45], color2: [0.9, 0.9, 0.9], seed: 14}}
  - {type: box, center: [0, 0.86, 0.79], size: [0.08, 0.04, 0.08],
     texture: {type: noise, scale: 0.05, color: [0.15, 0.15, 0.15], color2: [0.05, 0.05, 0.05], seed: 15}}
  - {type: box, center: [0, 0.5, 0.76], size: [0.45, 0.15, 0.02],
     texture: {type: tiles, scale: 0.04, color: [0.8, 0.8, 0.8], color2: [0.1, 0.1, 0.1], seed: 16}}
  - {type: box, center: [-0.55, 0.6, 0.79], size: [0.22, 0.3, 0.08], yaw_deg: 15,
     texture: {type: poster, size: [0.3, 0.22], color: [0.7, 0.1, 0.1], color2: [0.95, 0.9, 0.8], seed: 17}}
  - {type: box, center: [-0.55, 0.6, 0.86], size: [0.2, 0.28, 0.06], yaw_deg: 5,
     texture: {type: poster, size: [0.28, 0.2], color: [0.1, 0.3, 0.6], color2: [0.95, 0.95, 0.9], seed: 18}}
  - {type: cylinder, base: [0.45, 0.45, 0.75], axis: [0, 0, 0.1], radius: 0.04,
     texture: {type: stripes, scale: 0.5, color: [0.9, 0.9, 0.85], color2: [0.2, 0.4, 0.7], seed: 19}}
  - {type: quad, origin: [0.3, 0.7, 0.751], u: [0.21, 0, 0], v: [0, 0.297, 0],
     texture: {type: poster, size: [0.21, 0.297], color: [0.95, 0.95, 0.95], color2: [0.1, 0.1, 0.1], seed: 20}}
  - {type: box, center: [0.62, 0.75, 0.85], size: [0.25, 0.2, 0.2], yaw_deg: -20,
     texture: {type: bricks, scale: 0.3, color: [0.7, 0.55, 0.3], color2: [0.3, 0.2, 0.1], seed: 21}}
  # chair and a cabinet
  - {type: box, center: [0, -0.1, 0.45], size: [0.45, 0.45, 0.06],
     texture: {type: noise, scale: 0.05, color: [0.2, 0.2, 0.5], color2: [0.05, 0.05, 0.2], seed: 22}}
  - {type: box, center: [-1.7, 1.5, 0.6], size: [0.5, 0.8, 1.2],
     texture: {type: panels, scale: 0.3, color: [0.6, 0.6, 0.6], color2: [0.2, 0.2, 0.2], seed: 23}}
