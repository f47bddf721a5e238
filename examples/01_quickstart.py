"""A tour of harp_nlp in five steps: a problem file, a robot built in code, repeated solves, per-link detail, a round trip.

    python examples/01_quickstart.py        (from the repository root)

It solves the paper's straight snake at 35 N per tendon (1.870 N, weakest link 1, force slip),
builds a sideways arc in code, re-solves it at three tensions with one built solver, prints
the contact forces of the first joints, and saves the arc as YAML and reads it back.
"""
import dataclasses

import harp_nlp
from harp_nlp import shapes

# 1. A problem file: the paper's straight snake with 35 N on each tendon.
problem = harp_nlp.load_problem("problems/straight.yaml")
result = harp_nlp.solve(problem)                   # one IPOPT NLP per joint
print(f"1. payload {result.payload:.3f} N, weakest link {result.weakest_link} ({result.binding})")

# 2. The same robot, built in code: a 3 deg/joint arc bending sideways, 20 N per tendon.
robot = harp_nlp.Robot()                           # docs/model.md §7 defaults
arc = harp_nlp.Problem(robot=robot, shape=shapes.arc(robot.links, bend_deg=3, direction_deg=90),
                       tensions=(20.0, 20.0, 20.0), load_direction=(0, 0, -1))
print(f"2. side arc at 20 N: {harp_nlp.solve(arc).payload:.3f} N")

# 3. A planner's inner loop: the solver is built once and reused for every call.
for t in (10, 20, 30):
    print(f"3. T = {t} N -> {harp_nlp.solve(arc.with_tensions(t)).payload:.3f} N")

# 4. Per-link detail: where the snake is strong and where it is weak.
for link in result.links[:3]:
    print(f"4. joint {link.link}: {link.payload:.3f} N, F_N = {link.F_N:.1f} N, F_f = {link.F_f:.1f} N")

# 5. Round trip: save the code-built problem as YAML and read it back.
path = arc.save("side_arc.yaml")
same = harp_nlp.load_problem(path)
print(f"5. reloaded {path}: {harp_nlp.solve(same).payload:.3f} N;"
      f" friction x 1.2 -> {harp_nlp.solve(dataclasses.replace(same, robot=dataclasses.replace(robot, friction=0.696))).payload:.3f} N")
