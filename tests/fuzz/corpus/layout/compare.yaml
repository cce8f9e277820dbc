# Tag layouts compared by `relsafe observability PARAMS --layouts examples/layouts/compare.yaml`
# (format: docs/observability.md, "Layout files"). Positions in metres in each robot's body frame
# (x forward); every tag within 0.2 m of the body origin, on a robot 0.4 m wide as in thesis §4.4.
# tags2 defaults to tags1 (the same layout on both robots).
name: two-robot layouts (reach 0.2 m)
layouts:
  - name: thesis (x axes)
    description: the thesis layout, two tags 0.4 m apart on each body x axis (examples/params/thesis-4.4.yaml)
    tags1: [[0.2, 0.0], [-0.2, 0.0]]
  - name: lateral (y axes)
    description: two tags on each body y axis, across the direction of travel
    tags1: [[0.0, 0.2], [0.0, -0.2]]
  - name: crossed
    description: robot 1 on its x axis, robot 2 on its y axis
    tags1: [[0.2, 0.0], [-0.2, 0.0]]
    tags2: [[0.0, 0.2], [0.0, -0.2]]
  - name: triangle + pair
    description: a third tag on robot 1 (equilateral triangle), robot 2 keeps the thesis pair
    tags1: [[0.2, 0.0], [-0.1, 0.1732], [-0.1, -0.1732]]
    tags2: [[0.2, 0.0], [-0.2, 0.0]]
  - name: triangles
    description: three tags on each robot (equilateral triangles)
    tags1: [[0.2, 0.0], [-0.1, 0.1732], [-0.1, -0.1732]]
  - name: squares
    description: four tags on each robot, at the corners of a square of half-diagonal 0.2 m
    tags1: [[0.1414, 0.1414], [-0.1414, 0.1414], [-0.1414, -0.1414], [0.1414, -0.1414]]
