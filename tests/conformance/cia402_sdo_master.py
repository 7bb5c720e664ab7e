"""An independent CiA 402 master that uses SDO only: python-canopen's
BaseNode402 state machine over python-can's socketcand interface, loading
only the drive's EDS.

No RPDO maps the controlword and no TPDO the statusword, so BaseNode402
writes 0x6040 and reads 0x6041 by SDO, as it does for any drive so
configured. It selects mode 10 by SDO, starts the node, walks the state
machine with `node.state = 'OPERATION ENABLED'`, reads the mode display,
then disables again. Prints one JSON line of what it saw; exits non-zero
on any mismatch.

Usage: cia402_sdo_master.py HOST PORT EDS NODE
"""

import json
import sys

import canopen
from canopen.profiles.p402 import BaseNode402

HOST, PORT, EDS, NODE = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
seen = {}


def check(cond, what):
    if not cond:
        print(json.dumps({"ok": False, "failed": what, "seen": seen}))
        sys.exit(1)


network = canopen.Network()
network.connect(interface="socketcand", host=HOST, port=PORT, channel="can0")
try:
    node = BaseNode402(NODE, EDS)
    network.add_node(node)
    node.nmt.wait_for_heartbeat(timeout=2.0)
    node.sdo[0x6060].raw = 10
    node.setup_402_state_machine(read_pdos=True)
    seen["controlword_in_rpdo"] = 0x6040 in node.rpdo_pointers
    seen["statusword_in_tpdo"] = 0x6041 in node.tpdo_values
    check(not seen["controlword_in_rpdo"] and not seen["statusword_in_tpdo"], "no PDO maps them")
    node.nmt.state = "OPERATIONAL"
    seen["start"] = node.state
    node.state = "OPERATION ENABLED"
    seen["enabled"] = node.state
    check(seen["enabled"] == "OPERATION ENABLED", "SDO walk reaches operation enabled")
    seen["mode_display"] = node.sdo[0x6061].raw
    check(seen["mode_display"] == 10, "0x6061 shows mode 10")
    seen["error_code"] = node.sdo[0x603F].raw
    node.state = "SWITCH ON DISABLED"
    seen["disabled"] = node.state
    check(seen["disabled"] == "SWITCH ON DISABLED", "SDO walk back to switch on disabled")
    print(json.dumps({"ok": True, "seen": seen}))
finally:
    network.disconnect()
