# The paper's horizontal S-shape (Fig. 6b), equal tensions.
# ASSUMED SHAPE: the paper shows the mold but gives no angles. We take joints 1-10 bent
# +3 deg and joints 11-20 bent -3 deg, all in the horizontal x-y plane (theta = 90 deg):
# the heading swings to 30 deg and back, the tip ends parallel to the base.
name: horizontal S, equal tensions
robot: {}
shape:
  s_curve: {bend_deg: 3, direction_deg: 90, split: 10}
tensions: [35, 35, 35]
load:
  direction: [0, 0, -1]
  point: [0, 0, 0]
gravity: [0, 0, -9.81]
