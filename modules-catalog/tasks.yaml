# Task points, in the root frame of the robot (the base flange), in mm.
tasks:
  back-seat:
    description: >-
      the four screws of the car back-seat assembly of figure 1.1. Assumed
      positions (the thesis gives none): the seat is carried on a raised
      fixture beside the robot, its four anchor screws on a 100 mm x 440 mm
      rectangle 1.15 m above the robot's base flange.
    points:
      - {name: screw-1, position_mm: [720, -220, 1150]}
      - {name: screw-2, position_mm: [720, 220, 1150]}
      - {name: screw-3, position_mm: [820, -220, 1150]}
      - {name: screw-4, position_mm: [820, 220, 1150]}
