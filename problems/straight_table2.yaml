# Table II / Fig. 7a: straight snake, non-equal tensions T2 = T3 = T1 + 5 N. Tendon 1 sits
# at -90 deg (the bottom, -z side); slackening it leaves the tendons a moment that lifts the
# tip against the hanging load.
name: straight snake, T2 = T3 = T1 + 5 N
robot: {}
shape:
  straight: true
tensions: [30, 35, 35]
load:
  direction: [0, 0, -1]
  point: [0, 0, 0]
gravity: [0, 0, -9.81]
