"""An independent CiA 402 drive node for our controller to configure and
run: python-canopen's LocalNode (its SDO server, NMT slave and heartbeat
producer) on the drive's EDS, with the CiA 402 state machine, PDOs and a
motor written here from the profile, not from mrr's code. The motor drives
a rigid load of `LOAD` kg m^2 (link side) through the ratio.

It serves SDO requests, applies RPDO1 by the mapping the master wrote to
0x1600, answers each SYNC with TPDO1 by the mapping in 0x1A00, and after
DURATION seconds prints one JSON line of what it saw.

Usage: cia402_node.py HOST PORT EDS NODE DURATION [RATIO] [LOAD]
"""

import json
import math
import struct
import sys
import threading
import time

import canopen

HOST, PORT, EDS, NODE, DURATION = (
    sys.argv[1],
    int(sys.argv[2]),
    sys.argv[3],
    int(sys.argv[4]),
    float(sys.argv[5]),
)
RATIO = float(sys.argv[6]) if len(sys.argv) > 6 else 100.0
LOAD = float(sys.argv[7]) if len(sys.argv) > 7 else 1.5

# Statusword values of the profile's states (bit 9, remote, set).
STATUS = {
    "switch_on_disabled": 0x0240,
    "ready_to_switch_on": 0x0221,
    "switched_on": 0x0223,
    "operation_enabled": 0x0227,
    "quick_stop_active": 0x0207,
    "fault": 0x0208,
}

lock = threading.Lock()
st = {
    "state": "switch_on_disabled",
    "cw": 0,
    "target": 0,
    "theta": 0.0,
    "omega": 0.0,
    "last_sync": None,
    "syncs": 0,
    "rpdos": 0,
    "states": ["switch_on_disabled"],
    "max_torque_per_mille": 0,
}

network = canopen.Network()
network.connect(interface="socketcand", host=HOST, port=PORT, channel="can0")
node = canopen.LocalNode(NODE, EDS)
network.add_node(node)


def od_u(index, sub):
    raw = node.get_data(index, sub)
    return int.from_bytes(raw, "little")


def mapping(index):
    """[(index, sub, bits)] of a PDO mapping record in the local dictionary."""
    n = od_u(index, 0)
    out = []
    for k in range(1, n + 1):
        v = od_u(index, k)
        out.append((v >> 16, (v >> 8) & 0xFF, v & 0xFF))
    return out


def transition(state, cw, last_cw):
    """The device control state machine (CiA 402, figure of the profile)."""
    if (cw & 0x80) and not (last_cw & 0x80) and state == "fault":
        return "switch_on_disabled"
    if state == "fault":
        return state
    if cw & 0x02 == 0:  # disable voltage
        return "switch_on_disabled"
    if cw & 0x04 == 0:  # quick stop
        return "quick_stop_active" if state == "operation_enabled" else "switch_on_disabled"
    if cw & 0x8F == 0x06:  # shutdown
        return "ready_to_switch_on" if state != "quick_stop_active" else state
    if cw & 0x8F == 0x07:  # switch on (or disable operation)
        return "switched_on" if state in ("ready_to_switch_on", "operation_enabled") else state
    if cw & 0x8F == 0x0F:  # enable operation
        return "operation_enabled" if state in ("switched_on", "quick_stop_active") else state
    return state


def on_rpdo(can_id, data, timestamp):
    if node.nmt.state != "OPERATIONAL":
        return
    values = {}
    bit = 0
    for index, sub, bits in mapping(0x1600):
        nbytes = bits // 8
        values[(index, sub)] = int.from_bytes(data[bit // 8 : bit // 8 + nbytes], "little")
        bit += bits
    with lock:
        st["rpdos"] += 1
        if (0x6040, 0) in values:
            cw = values[(0x6040, 0)]
            new = transition(st["state"], cw, st["cw"])
            st["cw"] = cw
            if new != st["state"]:
                st["state"] = new
                st["states"].append(new)
        if (0x6071, 0) in values:
            t = values[(0x6071, 0)]
            st["target"] = t - 0x10000 if t >= 0x8000 else t


def on_sync(can_id, data, timestamp):
    if node.nmt.state != "OPERATIONAL":
        return
    now = time.monotonic()
    rated = od_u(0x6076, 0) / 1000.0
    cpr = od_u(0x608F, 1)
    with lock:
        st["syncs"] += 1
        dt = 0.0 if st["last_sync"] is None else now - st["last_sync"]
        st["last_sync"] = now
        if st["state"] == "quick_stop_active":
            st["state"] = "switch_on_disabled"
            st["states"].append(st["state"])
        per_mille = st["target"] if st["state"] == "operation_enabled" else 0
        st["max_torque_per_mille"] = max(st["max_torque_per_mille"], abs(per_mille))
        # The motor: J_motor theta'' = tau - b theta', with the load reflected.
        j = 2e-4 + LOAD / RATIO**2
        tau = per_mille / 1000.0 * rated - 1e-4 * st["omega"]
        st["omega"] += tau / j * dt
        st["theta"] += st["omega"] * dt
        values = {
            (0x6041, 0): STATUS[st["state"]],
            (0x6061, 0): od_u(0x6060, 0),
            (0x6064, 0): int(round(st["theta"] / (2 * math.pi) * cpr)) & 0xFFFFFFFF,
            (0x6077, 0): per_mille & 0xFFFF,
        }
    out = bytearray()
    for index, sub, bits in mapping(0x1A00):
        out += (values.get((index, sub), 0) & ((1 << bits) - 1)).to_bytes(bits // 8, "little")
    network.send_message(0x180 + NODE, bytes(out))


network.subscribe(0x80, on_sync)
network.subscribe(0x200 + NODE, on_rpdo)
# Boot-up: pre-operational, as NMT requires, announced by its heartbeat frame.
node.nmt.state = "PRE-OPERATIONAL"
time.sleep(DURATION)
with lock:
    report = {
        "states": st["states"],
        "syncs": st["syncs"],
        "rpdos": st["rpdos"],
        "mode": od_u(0x6060, 0),
        "heartbeat_ms": od_u(0x1017, 0),
        "rpdo1_mapping": [hex(x[0]) for x in mapping(0x1600)],
        "tpdo1_mapping": [hex(x[0]) for x in mapping(0x1A00)],
        "max_torque_per_mille": st["max_torque_per_mille"],
        "theta": st["theta"],
    }
network.disconnect()
print(json.dumps(report))
