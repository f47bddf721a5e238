# The paper's vertical S-shape (Fig. 6c), equal tensions.
# ASSUMED SHAPE: the paper gives no angles. We take joints 1-10 bent +3 deg and joints 11-20
# bent -3 deg in the vertical x-z plane (theta = 0; +phi turns the snake toward -z, so it
# first curves down, then back up to a level tip).
name: vertical S, equal tensions
robot: {}
shape:
  s_curve: {bend_deg: 3, direction_deg: 0, split: 10}
tensions: [35, 35, 35]
load:
  direction: [0, 0, -1]
  point: [0, 0, 0]
gravity: [0, 0, -9.81]
