# The held box slides along a fixture whose top rises 1 in 20 across the path: a grazing
# touch that bounces along the surface (light touches, docs/safety.md).
name: graze01
description: The held box slides along a fixture whose top rises 1 in 20 across the path,
  a grazing touch that bounces along the surface (light touches, docs/safety.md).
holds_object: true
waypoints:
- [0.55, -0.25, 0.3]
- [0.55, 0.0, 0.3]
- [0.55, 0.25, 0.3]
obstacles:
- name: fixture
  type: box
  position: [0.55, 0.1, 0.1324]
  size: [0.2, 0.2, 0.1]
  quaternion: [0.9996875, 0.0249974, 0.0, 0.0]
expect: {part: object}
witness: [[0.55, 0.2, 0.4]]
