# The whole HARP (docs/guide/harp.md): the vertical S of problems/vertical_s.yaml with the
# assumed inner snake of docs/model.md §9.1 (every robot.inner key at its default) and its
# central cable at 30 N, medsnake's first setting. `harp-nlp gait` steps it through the
# follow-the-leader cycle; `locked` chooses the state that `solve` reports.
name: vertical S, outer and inner snakes
robot:
  inner: {}
shape:
  s_curve: {bend_deg: 3.0, direction_deg: 0.0, split: 10}
tensions: [20.0, 20.0, 20.0]
inner_tension: 30.0
locked: both
