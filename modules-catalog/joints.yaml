# The three joint modules of the thesis (chapter 2): a brushless AKM motor
# driving a CSF harmonic drive, two thin-section bearings, four ports.
#
# Module frame: origin at the centre of the axial input face, z along the
# joint axis, pointing from the stator (housing) to the rotor (output flange).
# The housing is a cylinder spanning z = 0 .. length; its last
# rotor_length_mm belong to the rotor. Every port is a frame whose z axis is
# the port's outward normal and whose x axis is its key reference (keyway 0).
# The radial ports lie in the housing's mid-plane and their axes cross the
# joint axis, so a pivotal joint has zero link offset (thesis section 2.2).
# The radial output sits on a yoke fixed to the rotor flange (the parts
# "1, 2, 3" that are removed for a rotational joint); the yoke's mass is the
# difference of the pivotal and rotational masses of table 2.5.
joints:
  small:
    description: smallest joint module (AKM motor, CSF-32-100 harmonic drive)
    motor:
      model: AKMS20360            # table 2.1 (the thesis prints one model number for all three sizes)
      rated_torque_nm: 0.81       # table 2.1
      rated_speed_rpm: 3500       # table 2.1
      rated_power_w: 300          # table 2.1
      peak_torque_nm: 2.43        # assumed: 3 x rated, the usual AKM peak/continuous ratio
      rotor_inertia_kgm2: 0.17e-4 # assumed: AKM2x catalog class
      viscous_friction_nms: 1.0e-5   # assumed: F_md, AKM damping class (the thesis takes it from the motor manual, not printed)
      coulomb_friction_nm: 0.01      # assumed: F_ms, AKM static friction class
    harmonic_drive:
      model: CSF-32-100           # table 2.3
      ratio: 100                  # table 2.3
      max_input_speed_rpm: 4800   # table 2.3
      rated_torque_nm: 137        # table 2.3
      inertia_kgm2: 1.72e-4       # table 2.3 (1.72 x 10^-4 kg m^2)
      stiffness_k1_nm_per_rad: 4.0e+4    # section 3.2.1, K_s1
      stiffness_k3_nm_per_rad3: 2.5e+4   # section 3.2.1, K_s2
      # Output-side figures. Section 3.2.2 measured them as motor current x
      # torque constant, so its K_ld = 0.226 and K_ls = 0.0187 are motor-side
      # torques; at the output they are N = 100 times larger
      # (docs/thesis-notes.md, "Friction side").
      viscous_friction_nms: 22.6         # section 3.2.2, K_ld x N (N m of motor torque per output rad/s, x 100)
      coulomb_friction_nm: 1.87          # section 3.2.2, K_ls x N
    bearing:
      model: K10008CP0            # table 2.4
      bore_mm: 100                # table 2.4
      outside_diameter_mm: 116    # table 2.4
      static_radial_load_kg: 1061 # table 2.4
      dynamic_radial_load_kg: 507 # table 2.4
      mass_kg: 0.14               # table 2.4
    driver:
      power_input_vac: "120/240"  # table 2.2
      control_modes: [torque, velocity, position]   # table 2.2
      feedback: [torque, velocity, position]        # table 2.2
    output:
      rated_power_w: 300          # table 2.5
      rated_speed_rpm: 35         # table 2.5
      rated_torque_nm: 81         # table 2.5
      peak_torque_nm: 243         # assumed: motor peak x ratio, below the CSF-32 momentary limit
    mass:
      rotational_kg: 10.5         # table 2.5
      pivotal_kg: 12.5            # table 2.5
      rotor_kg: 1.2               # assumed: output flange, flexspline, bearing race, ~12 % of the module
    housing:
      cylinder: {diameter_mm: 120, length_mm: 210}   # table 2.5: phi 120 x 210
    rotor_length_mm: 30           # assumed: output flange slab
    ports:
      - name: in_axial
        side: input
        kind: axial
        interface: csf32
        origin_mm: [0, 0, 0]
        normal: [0, 0, -1]
        key: [1, 0, 0]
        keyways_deg: [0, 90, 180, 270]   # section 2.2: four keys 90 deg apart
      - name: in_radial
        side: input
        kind: radial
        interface: csf32
        origin_mm: [60, 0, 105]
        normal: [1, 0, 0]
        key: [0, 0, 1]
        keyways_deg: [0, 90, 180, 270]
      - name: out_axial
        side: output
        kind: axial
        interface: csf32
        origin_mm: [0, 0, 210]
        normal: [0, 0, 1]
        key: [1, 0, 0]
        keyways_deg: [0, 90, 180, 270]
        range_deg: [-180, 180]           # table 2.5: rotational 360 deg
      - name: out_radial
        side: output
        kind: radial
        interface: csf32
        origin_mm: [-75, 0, 105]
        normal: [-1, 0, 0]
        key: [0, 0, 1]
        keyways_deg: [0, 90, 180, 270]
        range_deg: [-65, 65]             # table 2.5: pivotal 130 deg, assumed centred on the straight pose
        bracket:                         # assumed: 15 mm yoke plate from the rotor flange to the mid-plane
          box_mm: [15, 72, 141]
          center_mm: [-67.5, 0, 139.5]

  medium:
    description: medium joint module (AKM motor, CSF-40-100 harmonic drive)
    motor:
      model: AKMS20360            # table 2.1
      rated_torque_nm: 1.96       # table 2.1
      rated_speed_rpm: 3000       # table 2.1
      rated_power_w: 620          # table 2.1
      peak_torque_nm: 5.88        # assumed: 3 x rated
      rotor_inertia_kgm2: 0.81e-4 # assumed: AKM4x catalog class
      viscous_friction_nms: 2.0e-5   # assumed: F_md
      coulomb_friction_nm: 0.02      # assumed: F_ms
    harmonic_drive:
      model: CSF-40-100           # table 2.3
      ratio: 100                  # table 2.3
      max_input_speed_rpm: 4000   # table 2.3
      rated_torque_nm: 265        # table 2.3
      inertia_kgm2: 4.59e-4       # table 2.3
      stiffness_k1_nm_per_rad: 7.4e+4    # assumed: CSF-32 figure x 1.85, the catalog K1 ratio CSF-40/CSF-32
      stiffness_k3_nm_per_rad3: 4.6e+4   # assumed: same scaling
      viscous_friction_nms: 43.7         # assumed: CSF-32 output-side figure x rated-torque ratio 265/137
      coulomb_friction_nm: 3.62          # assumed: same scaling
    bearing:
      model: K14008CP0            # table 2.4
      bore_mm: 140                # table 2.4
      outside_diameter_mm: 156    # table 2.4
      static_radial_load_kg: 1465 # table 2.4
      dynamic_radial_load_kg: 613 # table 2.4
      mass_kg: 0.18               # table 2.4
    driver:
      power_input_vac: "120/240"  # table 2.2
      control_modes: [torque, velocity, position]   # table 2.2
      feedback: [torque, velocity, position]        # table 2.2
    output:
      rated_power_w: 700          # table 2.5
      rated_speed_rpm: 30         # table 2.5
      rated_torque_nm: 196        # table 2.5
      peak_torque_nm: 588         # assumed: motor peak x ratio
    mass:
      rotational_kg: 16           # table 2.5
      pivotal_kg: 18              # table 2.5
      rotor_kg: 1.9               # assumed: ~12 % of the module
    housing:
      cylinder: {diameter_mm: 170, length_mm: 300}   # table 2.5: phi 170 x 300
    rotor_length_mm: 40           # assumed
    ports:
      - {name: in_axial, side: input, kind: axial, interface: csf40, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
      - {name: in_radial, side: input, kind: radial, interface: csf40, origin_mm: [85, 0, 150], normal: [1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270]}
      - name: out_axial
        side: output
        kind: axial
        interface: csf40
        origin_mm: [0, 0, 300]
        normal: [0, 0, 1]
        key: [1, 0, 0]
        keyways_deg: [0, 90, 180, 270]
        range_deg: [-180, 180]           # table 2.5: rotational 360 deg
      - name: out_radial
        side: output
        kind: radial
        interface: csf40
        origin_mm: [-100, 0, 150]
        normal: [-1, 0, 0]
        key: [0, 0, 1]
        keyways_deg: [0, 90, 180, 270]
        range_deg: [-65, 65]             # table 2.5: pivotal 130 deg
        bracket:                         # assumed: 15 mm yoke plate
          box_mm: [15, 102, 201]
          center_mm: [-92.5, 0, 199.5]

  large:
    description: largest joint module (AKM motor, CSF-50-100 harmonic drive)
    motor:
      model: AKMS20360            # table 2.1
      rated_torque_nm: 4.08       # table 2.1
      rated_speed_rpm: 2500       # table 2.1
      rated_power_w: 1070         # table 2.1
      peak_torque_nm: 12.24       # assumed: 3 x rated
      rotor_inertia_kgm2: 1.7e-4  # assumed: AKM5x catalog class
      viscous_friction_nms: 4.0e-5   # assumed: F_md
      coulomb_friction_nm: 0.04      # assumed: F_ms
    harmonic_drive:
      model: CSF-50-100           # table 2.3
      ratio: 100                  # table 2.3
      max_input_speed_rpm: 3500   # table 2.3
      rated_torque_nm: 696        # table 2.3
      inertia_kgm2: 27.9e-4       # table 2.3
      stiffness_k1_nm_per_rad: 1.48e+5   # assumed: CSF-32 figure x 3.7, the catalog K1 ratio CSF-50/CSF-32
      stiffness_k3_nm_per_rad3: 9.25e+4  # assumed: same scaling
      viscous_friction_nms: 114.8        # assumed: CSF-32 output-side figure x rated-torque ratio 696/137
      coulomb_friction_nm: 9.5           # assumed: same scaling
    bearing:
      model: K17008CP0            # table 2.4
      bore_mm: 170                # table 2.4
      outside_diameter_mm: 186    # table 2.4
      static_radial_load_kg: 1767 # table 2.4
      dynamic_radial_load_kg: 686 # table 2.4
      mass_kg: 0.2                # table 2.4
    driver:
      power_input_vac: "120/240"  # table 2.2
      control_modes: [torque, velocity, position]   # table 2.2
      feedback: [torque, velocity, position]        # table 2.2
    output:
      rated_power_w: 1000         # table 2.5
      rated_speed_rpm: 25         # table 2.5
      rated_torque_nm: 408        # table 2.5
      peak_torque_nm: 1224        # assumed: motor peak x ratio
    mass:
      rotational_kg: 23           # table 2.5
      pivotal_kg: 25              # table 2.5
      rotor_kg: 2.8               # assumed: ~12 % of the module
    housing:
      cylinder: {diameter_mm: 200, length_mm: 400}   # table 2.5: phi 200 x 400
    rotor_length_mm: 50           # assumed
    ports:
      - {name: in_axial, side: input, kind: axial, interface: csf50, origin_mm: [0, 0, 0], normal: [0, 0, -1], key: [1, 0, 0], keyways_deg: [0, 90, 180, 270]}
      - {name: in_radial, side: input, kind: radial, interface: csf50, origin_mm: [100, 0, 200], normal: [1, 0, 0], key: [0, 0, 1], keyways_deg: [0, 90, 180, 270]}
      - name: out_axial
        side: output
        kind: axial
        interface: csf50
        origin_mm: [0, 0, 400]
        normal: [0, 0, 1]
        key: [1, 0, 0]
        keyways_deg: [0, 90, 180, 270]
        range_deg: [-180, 180]           # table 2.5: rotational 360 deg
      - name: out_radial
        side: output
        kind: radial
        interface: csf50
        origin_mm: [-115, 0, 200]
        normal: [-1, 0, 0]
        key: [0, 0, 1]
        keyways_deg: [0, 90, 180, 270]
        range_deg: [-65, 65]             # table 2.5: pivotal 130 deg
        bracket:                         # assumed: 15 mm yoke plate
          box_mm: [15, 120, 260]
          center_mm: [-107.5, 0, 270]
