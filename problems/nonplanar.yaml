# The paper's non-planar spatial shape (Fig. 6d), equal tensions.
# ASSUMED SHAPE: the paper gives no angles. We take a helix: every joint bent 3 deg, the
# bending direction advancing 18 deg per joint (theta_i = (i - 1) * 18 deg), one full turn
# of bending direction over the 20 joints of the 170 mm snake.
name: non-planar helix, equal tensions
robot: {}
shape:
  helix: {bend_deg: 3, twist_deg: 18}
tensions: [35, 35, 35]
load:
  direction: [0, 0, -1]
  point: [0, 0, 0]
gravity: [0, 0, -9.81]
