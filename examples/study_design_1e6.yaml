# A design study of 10^6 scenarios (20 links each: 2 x 10^7 joint payloads): link geometry,
# friction and tension of the straight snake, in a full grid of 25 x 20 x 20 x 10 x 10.
#   harp-nlp study examples/study_design_1e6.yaml --out design.parquet --workers 2
#   harp-nlp study examples/study_design_1e6.yaml --out design.parquet --scheduler tcp://HOST:8786
name: straight snake, 10^6 designs
problem: ../problems/straight.yaml
vary:
  robot.contact_radius: {range: [5.0e-3, 8.0e-3], steps: 25}
  robot.friction: {range: [0.3, 0.8], steps: 20}
  tensions: {range: [5, 40], steps: 20}
  robot.tendon_radius: {range: [3.5e-3, 5.5e-3], steps: 10}
  robot.link_length: {range: [7.0e-3, 12.0e-3], steps: 10}
design: grid
