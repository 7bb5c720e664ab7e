# The ESI modular robot of thesis chapter 5 (tables 5.1 and 5.2, figure 5.6):
# four cubic joints with two input ports and one output each, a 430 mm link,
# used for the experiments that a later issue reproduces.
#
# Module frame as in joints.yaml: origin at the centre of the axial input
# face, z along the joint axis. The cube spans z = 0 .. its longest side.
# The radial input crosses the joint axis; the output sits on the rotor,
# radial, at the table 5.1 offset d further along the axis (the link offset
# of figure 1.10 that the thesis's own joints eliminate). Its ports are
# placed symmetrically about the cube's mid-plane.
# Table 5.1 prints the range as 0-340 deg; we put our zero at mid-span,
# [-170, 170] deg, so the +-90 deg sinusoid of equation 5.3 fits.
# No masses, motor data or friction are printed for the ESI robot: each is
# marked assumed.
joints:
  esi_j1:
    family: esi
    description: ESI base joint (table 5.1 joint 1)
    motor:
      model: ESI-J1
      rated_torque_nm: 0.83       # assumed: 119.84 N m / 160 / 0.9 efficiency
      rated_speed_rpm: 6240       # assumed: 39 rpm x 160
      rated_power_w: 540          # assumed: output power / 0.9
      peak_torque_nm: 2.5         # assumed: 3 x rated
      rotor_inertia_kgm2: 0.6e-4  # assumed
      viscous_friction_nms: 2.0e-5
      coulomb_friction_nm: 0.02
    harmonic_drive:
      model: ESI-J1-160
      ratio: 160                  # table 5.2
      max_input_speed_rpm: 6500   # assumed
      rated_torque_nm: 119.84     # table 5.2 (rated output torque)
      inertia_kgm2: 1.0e-4        # assumed
      stiffness_k1_nm_per_rad: 4.0e+4    # assumed: CSF-32 figures of section 3.2
      stiffness_k3_nm_per_rad3: 2.5e+4   # assumed
      viscous_friction_nms: 36.16        # assumed: section 3.2.2's motor-side K_ld x this drive's N = 160
      coulomb_friction_nm: 2.992         # assumed: K_ls x 160
    output:
      rated_power_w: 489          # derived: 119.84 N m x 39 rpm
      rated_speed_rpm: 39         # table 5.2
      rated_torque_nm: 119.84     # table 5.2
      peak_torque_nm: 360         # assumed: motor peak x ratio x efficiency
    mass:
      pivotal_kg: 14              # assumed: 198 x 216 x 370 mm aluminium cube with motor and drive
      rotor_kg: 1.5               # assumed
    housing:
      box: {size_mm: [198, 216, 370]}   # table 5.1 joint dimension
    rotor_length_mm: 40           # assumed
    ports:
      - {name: in_axial, side: input, kind: axial, interface: esi, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
      - {name: in_radial, side: input, kind: radial, interface: esi, origin_mm: [99, 0, 85], normal: [1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270]}
      - {name: out_radial, side: output, kind: radial, interface: esi, origin_mm: [-99, 0, 285], normal: [-1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270], range_deg: [-170, 170]}   # table 5.1: offset 200 mm, range 340 deg
  esi_j2:
    family: esi
    description: ESI shoulder joint (table 5.1 joint 2)
    motor:
      model: ESI-J2
      rated_torque_nm: 2.32       # assumed: 334.4 N m / 160 / 0.9
      rated_speed_rpm: 3840       # assumed: 24 rpm x 160
      rated_power_w: 930          # assumed
      peak_torque_nm: 7.0         # assumed
      rotor_inertia_kgm2: 1.2e-4  # assumed
      viscous_friction_nms: 3.0e-5
      coulomb_friction_nm: 0.03
    harmonic_drive:
      model: ESI-J2-160
      ratio: 160                  # table 5.2
      max_input_speed_rpm: 4500   # assumed
      rated_torque_nm: 334.4      # table 5.2
      inertia_kgm2: 2.0e-4        # assumed
      stiffness_k1_nm_per_rad: 4.0e+4
      stiffness_k3_nm_per_rad3: 2.5e+4
      viscous_friction_nms: 36.16        # assumed: K_ld x 160, as joint 1
      coulomb_friction_nm: 2.992         # assumed: K_ls x 160
    output:
      rated_power_w: 840          # derived: 334.4 N m x 24 rpm
      rated_speed_rpm: 24         # table 5.2
      rated_torque_nm: 334.4      # table 5.2
      peak_torque_nm: 1000        # assumed
    mass:
      pivotal_kg: 9               # assumed: 152 x 168 x 310 mm cube
      rotor_kg: 1.0               # assumed
    housing:
      box: {size_mm: [152, 168, 310]}   # table 5.1
    rotor_length_mm: 35
    ports:
      - {name: in_axial, side: input, kind: axial, interface: esi, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
      - {name: in_radial, side: input, kind: radial, interface: esi, origin_mm: [76, 0, 100], normal: [1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270]}
      - {name: out_radial, side: output, kind: radial, interface: esi, origin_mm: [-76, 0, 210], normal: [-1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270], range_deg: [-170, 170]}   # table 5.1: offset 110 mm
  esi_j3:
    family: esi
    description: ESI elbow joint (table 5.1 joint 3)
    motor:
      model: ESI-J3
      rated_torque_nm: 0.52       # assumed: 46.7 N m / 100 / 0.9
      rated_speed_rpm: 7550       # assumed: 75.5 rpm x 100
      rated_power_w: 410          # assumed
      peak_torque_nm: 1.56        # assumed
      rotor_inertia_kgm2: 0.3e-4  # assumed
      viscous_friction_nms: 1.0e-5
      coulomb_friction_nm: 0.01
    harmonic_drive:
      model: ESI-J3-100
      ratio: 100                  # table 5.2
      max_input_speed_rpm: 8000   # assumed
      rated_torque_nm: 46.7       # table 5.2
      inertia_kgm2: 0.5e-4        # assumed
      stiffness_k1_nm_per_rad: 4.0e+4
      stiffness_k3_nm_per_rad3: 2.5e+4
      viscous_friction_nms: 22.6         # assumed: section 3.2.2's K_ld x this drive's N = 100
      coulomb_friction_nm: 1.87          # assumed: K_ls x 100
    output:
      rated_power_w: 369          # derived: 46.7 N m x 75.5 rpm
      rated_speed_rpm: 75.5       # table 5.2
      rated_torque_nm: 46.7       # table 5.2
      peak_torque_nm: 140         # assumed
    mass:
      pivotal_kg: 8               # assumed
      rotor_kg: 0.9               # assumed
    housing:
      box: {size_mm: [152, 168, 310]}   # table 5.1
    rotor_length_mm: 35
    ports:
      - {name: in_axial, side: input, kind: axial, interface: esi, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
      - {name: in_radial, side: input, kind: radial, interface: esi, origin_mm: [76, 0, 100], normal: [1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270]}
      - {name: out_radial, side: output, kind: radial, interface: esi, origin_mm: [-76, 0, 210], normal: [-1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270], range_deg: [-170, 170]}
  esi_j4:
    family: esi
    description: ESI wrist joint (table 5.1 joint 4; treated as load in the experiments)
    motor:
      model: ESI-J4
      rated_torque_nm: 0.046      # assumed: 4.17 N m / 100 / 0.9
      rated_speed_rpm: 10250      # assumed: 102.5 rpm x 100
      rated_power_w: 50           # assumed
      peak_torque_nm: 0.14        # assumed
      rotor_inertia_kgm2: 0.05e-4 # assumed
      viscous_friction_nms: 1.0e-6
      coulomb_friction_nm: 0.002
    harmonic_drive:
      model: ESI-J4-100
      ratio: 100                  # table 5.2
      max_input_speed_rpm: 11000  # assumed
      rated_torque_nm: 4.17       # table 5.2
      inertia_kgm2: 0.05e-4       # assumed
      stiffness_k1_nm_per_rad: 1.0e+4    # assumed: a small drive
      stiffness_k3_nm_per_rad3: 0.6e+4
      viscous_friction_nms: 2.0          # assumed: output side, a tenth of joint 3's
      coulomb_friction_nm: 0.2           # assumed: output side
    output:
      rated_power_w: 45           # derived: 4.17 N m x 102.5 rpm
      rated_speed_rpm: 102.5      # table 5.2
      rated_torque_nm: 4.17       # table 5.2
      peak_torque_nm: 12.5        # assumed
    mass:
      pivotal_kg: 6               # assumed
      rotor_kg: 0.6               # assumed
    housing:
      box: {size_mm: [152, 168, 310]}   # table 5.1
    rotor_length_mm: 35
    ports:
      - {name: in_axial, side: input, kind: axial, interface: esi, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
      - {name: in_radial, side: input, kind: radial, interface: esi, origin_mm: [76, 0, 100], normal: [1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270]}
      - {name: out_radial, side: output, kind: radial, interface: esi, origin_mm: [-76, 0, 210], normal: [-1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270], range_deg: [-170, 170]}

links:
  esi_link:
    family: esi
    description: the ESI robot's 430 mm link between joints 1 and 2 (table 5.1)
    role: tube
    mass_kg: 2.6                  # assumed: aluminium tube phi 100 x 6 mm x 430 mm with couplings
    shape:
      tube: {outer_diameter_mm: 100, wall_mm: 6, length_mm: 430}   # table 5.1: link length 430 mm
    ports:
      - {name: a, side: input, kind: axial, interface: esi, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
      - {name: b, side: output, kind: axial, interface: esi, origin_mm: [0, 0, 430], normal: [0, 0, 1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
  esi_base:
    family: esi
    description: ESI pedestal flange
    role: base
    mass_kg: 8                    # assumed
    shape:
      cylinder: {diameter_mm: 240, length_mm: 25}
    ports:
      - {name: out, side: output, kind: axial, interface: esi, origin_mm: [0, 0, 25], normal: [0, 0, 1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
  esi_tool:
    family: esi
    description: ESI gripper flange with force/torque sensor (figure 5.6)
    role: tool
    mass_kg: 0.5                  # assumed
    shape:
      cylinder: {diameter_mm: 80, length_mm: 40}
    tcp_mm: [0, 0, 120]           # assumed: pneumatic gripper fingertip
    ports:
      - {name: in, side: input, kind: axial, interface: esi, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
