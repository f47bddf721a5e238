# The shipped straight snake over contact radius x friction x tension (the README's payload map):
#   harp-nlp study examples/study_straight.yaml --out straight.parquet --plot docs/figures/payload_map.png
name: straight snake, contact radius x friction x tension
problem: ../problems/straight.yaml        # relative to this file
vary:
  robot.contact_radius: {range: [5.0e-3, 8.0e-3], steps: 7}
  robot.friction: [0.4, 0.5, 0.58, 0.7]
  tensions: {range: [5, 35], steps: 7}    # one number: every tendon at that tension
design: grid
