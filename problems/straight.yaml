# The paper's straight configuration (Fig. 6a), equal tensions. The paper's experiments use
# 5..35 N per tendon; 35 N is its largest, where it measured a payload of about 1.9 N.
name: straight snake, equal tensions
robot: {}                        # the paper's prototype, docs/model.md §7 (d, r_c, link mass assumed)
shape:
  straight: true
tensions: [35, 35, 35]           # N
load:
  direction: [0, 0, -1]          # a weight hanging from the tip
  point: [0, 0, 0]               # at the distal link's origin
gravity: [0, 0, -9.81]
