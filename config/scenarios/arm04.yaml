# Holding the box, the hand is drawn in toward the base; the elbow end of the upper arm
# rises into a column hanging from above, end-on (a toggle: docs/limits.md).
name: arm04
description: Holding the box, the hand is drawn in toward the base; the elbow end of the
  upper arm rises into a column hanging from above, end-on (a toggle, see
  docs/limits.md).
holds_object: true
waypoints:
- [0.65, -0.1, 0.35]
- [0.45, 0.0, 0.4]
- [0.3, 0.1, 0.38]
obstacles:
- name: column
  type: cylinder
  position: [0.22, 0.0, 0.95]
  size: [0.03, 0.5]
expect: {part: arm, link: link2}
witness: [[0.45, 0.2, 0.4]]
