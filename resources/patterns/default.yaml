# The project's default marker pattern (docs/frames.md), pattern frame P, metres.
ball_diameter: 0.040
markers:
  L: [0.0, -0.20, 0.0]
  M: [0.15, 0.0, 0.0]
  R: [0.0, 0.20, 0.0]
  S: [0.15, 0.30, 0.0]
