"""An independent CANopen master (python-canopen over python-can's
socketcand interface) against the emulated drive, loading only its EDS.

It reads objects by SDO, configures RPDO1 and TPDO1 by SDO, starts the
node, produces SYNC, walks the CiA 402 enable sequence by RPDO to
operation enabled in mode 10 (cyclic synchronous torque), commands a target
torque and reads it back as the torque actual value by TPDO, then quick
stops. Prints one JSON line of what it saw; exits non-zero on any
mismatch.

Usage: canopen_master.py HOST PORT EDS NODE
"""

import json
import sys
import time

import canopen

HOST, PORT, EDS, NODE = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
PERIOD = 0.01  # SYNC period, s
seen = {}


def check(cond, what):
    if not cond:
        print(json.dumps({"ok": False, "failed": what, "seen": seen}))
        sys.exit(1)


def state_of(sw):
    """CiA 402 state from a statusword (table of the profile)."""
    if sw & 0x4F == 0x40:
        return "switch_on_disabled"
    if sw & 0x6F == 0x21:
        return "ready_to_switch_on"
    if sw & 0x6F == 0x23:
        return "switched_on"
    if sw & 0x6F == 0x27:
        return "operation_enabled"
    if sw & 0x6F == 0x07:
        return "quick_stop_active"
    if sw & 0x4F == 0x08:
        return "fault"
    return "unknown 0x%04X" % sw


network = canopen.Network()
network.connect(interface="socketcand", host=HOST, port=PORT, channel="can0")
try:
    node = canopen.RemoteNode(NODE, EDS)
    network.add_node(node)

    # SDO reads of the identity and the profile objects.
    seen["device_type"] = node.sdo[0x1000].raw
    check(seen["device_type"] == 0x00020192, "0x1000 says CiA 402 servo drive")
    seen["vendor_id"] = node.sdo[0x1018][1].raw
    seen["rated_torque_mnm"] = node.sdo[0x6076].raw
    check(seen["rated_torque_mnm"] > 0, "0x6076 rated torque")
    seen["supported_modes"] = node.sdo[0x6502].raw
    check(seen["supported_modes"] & (1 << 9), "0x6502 supports CST (mode 10)")

    # Mode 10, the cycle period, PDO mappings, all by SDO.
    node.sdo[0x6060].raw = 10
    node.sdo[0x1006].raw = int(PERIOD * 1e6)
    node.tpdo.read()
    node.rpdo.read()
    rpdo, tpdo = node.rpdo[1], node.tpdo[1]
    rpdo.clear()
    rpdo.add_variable(0x6040)
    rpdo.add_variable(0x6071)
    rpdo.trans_type = 1
    rpdo.enabled = True
    tpdo.clear()
    tpdo.add_variable(0x6041)
    tpdo.add_variable(0x6061)
    tpdo.add_variable(0x6077)
    tpdo.trans_type = 1
    tpdo.enabled = True
    node.rpdo.save()
    node.tpdo.save()
    seen["rpdo1_mapping"] = [node.sdo[0x1600][k].raw for k in (1, 2)]
    seen["tpdo1_mapping"] = [node.sdo[0x1A00][k].raw for k in (1, 2, 3)]
    check(seen["tpdo1_mapping"] == [0x60410010, 0x60610008, 0x60770010], "TPDO1 mapping reads back")

    node.nmt.state = "OPERATIONAL"
    network.sync.start(PERIOD)
    rpdo["Controlword"].raw = 0
    rpdo["Target torque"].raw = 0
    rpdo.start(PERIOD)

    def wait_state(want, timeout=2.0):
        end = time.time() + timeout
        while time.time() < end:
            tpdo.wait_for_reception(timeout=0.2)
            st = state_of(tpdo["Statusword"].raw)
            if st == want:
                return st
        return state_of(tpdo["Statusword"].raw)

    path = []
    for word, want in [
        (0x06, "ready_to_switch_on"),
        (0x07, "switched_on"),
        (0x0F, "operation_enabled"),
    ]:
        rpdo["Controlword"].raw = word
        rpdo.update()
        got = wait_state(want)
        path.append(got)
        check(got == want, "controlword 0x%02X -> %s" % (word, want))
    seen["enable_path"] = path
    seen["mode_display"] = tpdo["Modes of operation display"].raw
    check(seen["mode_display"] == 10, "0x6061 shows mode 10")

    # PDO exchange: a target torque of 25.0 % comes back as the torque actual value.
    rpdo["Target torque"].raw = 250
    rpdo.update()
    end = time.time() + 2.0
    actual = None
    while time.time() < end:
        tpdo.wait_for_reception(timeout=0.2)
        actual = tpdo["Torque actual value"].raw
        if actual == 250:
            break
    seen["torque_actual_per_mille"] = actual
    check(actual == 250, "torque actual follows the target torque")

    # Quick stop: the drive leaves operation enabled and drops its torque.
    rpdo["Controlword"].raw = 0x02
    rpdo.update()
    got = wait_state("switch_on_disabled")
    seen["after_quick_stop"] = got
    check(got in ("quick_stop_active", "switch_on_disabled"), "quick stop")
    time.sleep(3 * PERIOD)
    tpdo.wait_for_reception(timeout=0.5)
    seen["torque_after_stop"] = tpdo["Torque actual value"].raw
    check(seen["torque_after_stop"] == 0, "no torque after the quick stop")
    rpdo.stop()
    network.sync.stop()
    print(json.dumps({"ok": True, "seen": seen}))
finally:
    network.disconnect()
