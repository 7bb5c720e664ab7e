# Layouts: a module sequence with its port choices open. Element k mates its
# chosen output port with element k+1's chosen input port; `twist_deg` on an
# element is the key twist of the mate with the element before it (a
# multiple of 90 deg, thesis section 2.2), 0 when omitted.
#
# A layout may choose its modules too: `base`, then `joints.count` joints,
# each any of `joints.from`, then `tool`. Two neighbours mate directly when
# their ports fit (the same interface), or through one of `tubes` whose two
# ends fit them; every choice of every mate must fit, as in a fixed layout.
# Ids name the modules between the flanges: `arm6/large.tube_lm.medium...:AA-...`.
#
# Named assemblies fix every port choice of a layout: `ports` gives one
# IN/OUT pair per joint, A for axial and R for radial, in layout order.
# `twists_deg`, where given, overrides the layout's twists (one per mate).
layouts:
  thesis:
    description: the 3-DOF robot of chapter 1, largest, medium and smallest joints (4^3 = 64 port assemblies, equation 2.1)
    sequence:
      - module: base_flange
      - module: large
      - module: tube_lm
      - module: medium
      - module: tube_ms
      - module: small
      - module: tool_flange
  thesis-wrist:
    description: the thesis arm with a wrist of three smallest joints (4^6 = 4096 port assemblies)
    sequence:
      - module: base_flange
      - module: large
      - module: tube_lm
      - module: medium
      - module: tube_ms
      - module: small
      - module: small
      - module: small
      - module: small
      - module: tool_flange
  arm6:
    description: >-
      six joints of any size in any order. The base flange's port fits
      only the largest joint, the tool flange's only the smallest; the
      shipped tubes join largest to medium and medium to smallest, and two
      joints of one size mate directly. So every sequence is a run of
      largest, then medium, then smallest joints with at least one medium
      (no tube joins largest to smallest), tube_lm on the base when there is
      no largest joint and tube_ms at the tool when there is no smallest:
      21 sequences of 4^6 port assemblies, 86,016 in all (of the
      3^6 x 4^6 = 2,985,984 that ignore interfaces).
    base: base_flange
    joints: {count: 6, from: [large, medium, small]}
    tubes: [tube_lm, tube_ms]
    tool: tool_flange
  bench:
    description: one smallest joint on a test stand with the tool flange (section 5.1; 4 port assemblies)
    sequence:
      - module: bench_flange
      - module: small
      - module: tool_flange
  esi:
    description: the ESI robot of chapter 5, four cubic joints (2^4 = 16 port assemblies)
    sequence:
      - module: esi_base
      - module: esi_j1
      - module: esi_link
      - module: esi_j2
      - module: esi_j3
      - module: esi_j4
      - module: esi_tool

assemblies:
  puma:
    description: >-
      figure 2.9, the PUMA configuration with the l_b - l_d offset of link 3
      eliminated: a rotational waist (largest joint), a pivotal shoulder
      (medium) and a pivotal elbow (smallest) whose axes cross the arm.
      Home pose: arm straight up.
    layout: thesis
    ports: [AA, RR, RR]
  scara:
    description: >-
      figure 2.11: three parallel vertical axes, the waist and shoulder
      pivotal on horizontal tubes, the smallest joint rotational with its
      flange pointing down (a 180 deg key twist on the last tube).
    layout: thesis
    ports: [AR, RR, RA]
    twists_deg: [0, 0, 0, 0, 180, 0]
  puma6:
    description: the PUMA arm with a wrist of three smallest joints (roll, pitch, roll)
    layout: thesis-wrist
    ports: [AA, RR, RR, AR, RR, AA]
    twists_deg: [0, 0, 0, 0, 0, 0, 90, 0, 0]
  small-bench:
    description: >-
      section 5.1's single joint: the smallest module on its radial input,
      so its axis is horizontal, with the tool flange on its radial output;
      the load hangs 270 mm beyond the flange and swings in gravity.
    layout: bench
    ports: [RR]
    # The thesis swings the load +-90 deg on its stand (figures 5.2-5.5),
    # past the pivotal +-65 deg of table 2.5, which is where a neighbouring
    # link tube meets the housing; the stand has none. We take +-100 deg,
    # an assumption: the run's +-90 deg and 10 deg for the end stops.
    ranges_deg: [[-100, 100]]
  esi-config1:
    description: >-
      figure 5.9 as we read it (the figure is not in our copy of the text):
      joint 1 a vertical waist, the 430 mm link horizontal, joints 2 and 3
      parallel horizontal axes (shoulder and elbow), joint 4 a roll about the
      forearm, carried as load.
    layout: esi
    ports: [AR, RR, RR, AR]
    twists_deg: [0, 0, 90, 0, 0, 0]
  esi-config2:
    description: >-
      figure 5.10 as we read it: as configuration 1, but joint 3 is mounted
      on its axial input, so its axis runs along the upper arm, and joint 4 on
      its radial input.
    layout: esi
    ports: [AR, RR, AR, RR]
    twists_deg: [0, 0, 90, 0, 0, 0]
