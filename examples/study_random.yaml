# A seeded random design: shapes, load directions and per-tendon tensions varied together.
#   harp-nlp study examples/study_random.yaml --out random.csv
name: vertical S, random shapes, directions and tensions
problem: ../problems/vertical_s.yaml
vary:
  shape.s_curve.bend_deg: {range: [0.5, 4.0]}        # continuous: drawn uniformly
  shape.s_curve.split: [5, 10, 15]
  load.direction: {sphere: 50}                       # 50 directions over the sphere
  T1: {range: [20, 35]}
  T2: {range: [20, 35]}
  T3: {range: [20, 35]}
  robot.friction: [0.5, 0.58, 0.65]
design: {random: 20000, seed: 1}
