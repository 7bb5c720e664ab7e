# Mechanical interfaces: a port mates only with a port of the same interface.
# The three joint sizes have different port sizes (thesis section 2.3), named
# after the harmonic drive each joint carries (table 2.3).
interfaces:
  csf32:
    description: port of the smallest joint (CSF-32 drive); assumed 90 mm spigot, 4 keys at 90 deg
  csf40:
    description: port of the medium joint (CSF-40 drive); assumed 120 mm spigot, 4 keys at 90 deg
  csf50:
    description: port of the largest joint (CSF-50 drive); assumed 140 mm spigot, 4 keys at 90 deg
  esi:
    description: face interface of the ESI cubic joints (thesis section 5.2, figure 5.6)
