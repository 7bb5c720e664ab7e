# Link tubes and flanges (thesis section 2.3, figure 2.6).
#
# A link's frame: origin at the centre of its input face, z along the link.
# The shape spans z = 0 .. length. Tube masses are aluminium 6061
# (2700 kg/m^3) walls plus two steel end couplings of 0.4 kg (large end)
# and 0.3 kg (small end): assumed, no masses are printed in the thesis.
#
# Tube lengths (assumed; the thesis says only that they were chosen for the
# back-seat task of figure 1.1). In the `puma` assembly the shoulder axis
# sits at h = 30 (base) + 400 (largest joint) + tube_lm + 85 (medium radius),
# the upper arm is a2 = 100 (medium yoke port) + tube_ms + 60 (small radius),
# and the forearm to the tool centre point is f = 75 + 20 + 250 = 345 mm.
# With tube_lm = 250 and tube_ms = 460 (h = 765, a2 = 620) the four screws of
# tasks.yaml lie 846 to 932 mm from the shoulder, inside the shell
# [827, 965] mm that the +-65 deg elbow allows, and at 63 to 66 deg from the
# vertical, inside the 76 to 86 deg that the shoulder and elbow ranges
# allow. The test `back_seat_is_reachable_by_puma` checks this by inverse
# kinematics within the joint limits.
links:
  tube_lm:
    description: link tube joining the largest joint's output to the medium joint's input
    role: tube
    mass_kg: 1.81                 # assumed: 1.01 kg wall (phi 100 x 5 mm x 250 mm) + 0.4 + 0.4 couplings
    shape:
      tube: {outer_diameter_mm: 100, wall_mm: 5, length_mm: 250}
    ports:
      - {name: a, side: input, kind: axial, interface: csf50, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
      - {name: b, side: output, kind: axial, interface: csf40, origin_mm: [0, 0, 250], normal: [0, 0, 1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
  tube_ms:
    description: link tube joining the medium joint's output to the smallest joint's input
    role: tube
    mass_kg: 1.79                 # assumed: 1.19 kg wall (phi 80 x 4 mm x 460 mm) + 0.3 + 0.3 couplings
    shape:
      tube: {outer_diameter_mm: 80, wall_mm: 4, length_mm: 460}
    ports:
      - {name: a, side: input, kind: axial, interface: csf40, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
      - {name: b, side: output, kind: axial, interface: csf32, origin_mm: [0, 0, 460], normal: [0, 0, 1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
  base_flange:
    description: floor flange carrying the largest joint; its frame is the robot's root frame
    role: base
    mass_kg: 11.6                 # assumed: steel disc phi 250 x 30 mm
    shape:
      cylinder: {diameter_mm: 250, length_mm: 30}
    ports:
      - {name: out, side: output, kind: axial, interface: csf50, origin_mm: [0, 0, 30], normal: [0, 0, 1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
  bench_flange:
    description: >-
      test-stand flange carrying one smallest joint on its radial input, for
      the single-joint simulation of thesis section 5.1
    role: base
    mass_kg: 4.3                  # assumed: steel disc phi 150 x 30 mm
    shape:
      cylinder: {diameter_mm: 150, length_mm: 30}
    ports:
      - {name: out, side: output, kind: axial, interface: csf32, origin_mm: [0, 0, 30], normal: [0, 0, 1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
  tool_flange:
    description: tool flange on the smallest joint, carrying the end-point wrist and nutrunner of figure 1.1
    role: tool
    mass_kg: 0.35                 # assumed: aluminium disc phi 90 x 20 mm; the wrist is a payload, not part of the arm
    shape:
      cylinder: {diameter_mm: 90, length_mm: 20}
    tcp_mm: [0, 0, 270]           # assumed: 250 mm of wrist and nutrunner beyond the flange face
    ports:
      - {name: in, side: input, kind: axial, interface: csf32, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
