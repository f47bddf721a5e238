# A horizontal snake resting on tissue under its middle links (docs/guide/loads-and-contacts.md).
# The prototype's 20 links lie along the world x-axis, gravity along -z; the tip carries the
# payload, hanging (along -z). Three supports touch links 8, 10 and 12 from below: each pushes
# along +z with at most 0.5 N (tissue is soft, and the force it returns is bounded) and friction
# mu_e = 0.3. harp-nlp solve reports the payload with the supports (a possible equilibrium:
# optimistic) beside payload_unsupported, the same snake without them (conservative).
name: resting on tissue under its middle links
robot:
  links: 20
shape:
  straight: true
tensions: [35, 35, 35]
load:
  direction: [0, 0, -1]
contacts:
  - {link: 8, normal: [0, 0, 1], friction: 0.3, max_force: 0.5}
  - {link: 10, normal: [0, 0, 1], friction: 0.3, max_force: 0.5}
  - {link: 12, normal: [0, 0, 1], friction: 0.3, max_force: 0.5}
