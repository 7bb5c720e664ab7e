# Task points, in the root frame of the robot (the base flange), in mm.
# A point may give `axis`, the unit direction the tool's z axis must point
# in (the turn about it is free), and `tolerance: {position_mm, angle_deg}`,
# how near the tool must come (default 0.01 mm and 0.001 deg). An arm whose
# task rows are the position only (3 joints, where the thesis's end-point
# wrist orients the tool) is held to the position alone.
tasks:
  back-seat:
    description: >-
      the four screws of the car back-seat assembly of figure 1.1. Assumed
      positions (the thesis gives none): the seat is carried on a raised
      fixture beside the robot, its four anchor screws on a 100 mm x 440 mm
      rectangle 1.15 m above the robot's base flange. The thesis does this
      task with a 3-DOF arm that carries an end-point wrist and the end tool
      (section 1.1): the arm places the tool, the wrist orients the
      nutrunner. So the points ask for a position only, within 0.5 mm
      (assumed: what a nutrunner's bit finds a screw head within); the
      screws' axes are in `back-seat-driven`.
    points:
      - {name: screw-1, position_mm: [720, -220, 1150], tolerance: {position_mm: 0.5}}
      - {name: screw-2, position_mm: [720, 220, 1150], tolerance: {position_mm: 0.5}}
      - {name: screw-3, position_mm: [820, -220, 1150], tolerance: {position_mm: 0.5}}
      - {name: screw-4, position_mm: [820, 220, 1150], tolerance: {position_mm: 0.5}}
  back-seat-driven:
    description: >-
      the back-seat screws for an arm that orients the nutrunner itself,
      with no end-point wrist. The tool axes, as we read section 1.1 and
      figure 1.1 (the figure is not in our copy): the screws fasten the seat
      down onto its fixture, so they stand vertical and the nutrunner
      drives each from above, its bit along the tool's z axis pointing
      straight down, axis (0, 0, -1), within 2 deg (assumed) and 0.5 mm.
      With the shipped modules no 6-joint arm we screen does it: the
      pivotal joints' +-65 deg ranges keep puma6's tool more than 10 deg
      from vertical anywhere in its joint box (a 200,000-sample search).
    points:
      - {name: screw-1, position_mm: [720, -220, 1150], axis: [0, 0, -1], tolerance: {position_mm: 0.5, angle_deg: 2}}
      - {name: screw-2, position_mm: [720, 220, 1150], axis: [0, 0, -1], tolerance: {position_mm: 0.5, angle_deg: 2}}
      - {name: screw-3, position_mm: [820, -220, 1150], axis: [0, 0, -1], tolerance: {position_mm: 0.5, angle_deg: 2}}
      - {name: screw-4, position_mm: [820, 220, 1150], axis: [0, 0, -1], tolerance: {position_mm: 0.5, angle_deg: 2}}
