# The default pattern's footprint with M on a 200 mm post towards the camera (issue 14, 1b;
# docs/pattern-build.md): no planar two-fold ambiguity. Pattern frame P, metres; the board's
# front face is the plane z = -0.02 (balls rest on it), +z towards the camera.
ball_diameter: 0.040
markers:
  L: [0.0, -0.20, 0.0]
  M: [0.15, 0.0, 0.20]
  R: [0.0, 0.20, 0.0]
  S: [0.15, 0.30, 0.0]
