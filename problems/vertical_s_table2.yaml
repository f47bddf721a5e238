# Table II / Fig. 7b: the vertical S-shape (assumed angles, see vertical_s.yaml) with
# non-equal tensions T2 = T3 = T1 + 5 N.
name: vertical S, T2 = T3 = T1 + 5 N
robot: {}
shape:
  s_curve: {bend_deg: 3, direction_deg: 0, split: 10}
tensions: [30, 35, 35]
load:
  direction: [0, 0, -1]
  point: [0, 0, 0]
gravity: [0, 0, -9.81]
