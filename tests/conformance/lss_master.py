"""An independent CiA 305 LSS master (python-canopen's `network.lss`, over
python-can's socketcand interface) against emulated drives that booted
without node ids.

It fast-scans until no unconfigured slave answers, and for each slave
found: inquires its identity and node id (0xFF), checks that configure
node id refuses 200 with error 1, configures BASE + k, stores the
configuration and switches to waiting, after which the drive must send its
boot-up on 0x700 + id and answer SDO reads of 0x1018 at that id. Then it
selects the first drive again by switch state selective and inquires its
node id. Each product code is mapped back to a module name by computing
FNV-1a of the candidate names here, independently of the toolkit.

Prints one JSON line of what it saw; exits non-zero on any mismatch.

Usage: lss_master.py HOST PORT EXPECTED_COUNT BASE_ID TIMEOUT_S MODULE,...
"""

import json
import struct
import sys
import threading
import time

import canopen
from canopen import lss as L

HOST, PORT = sys.argv[1], int(sys.argv[2])
COUNT, BASE, TIMEOUT = int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
MODULES = sys.argv[6].split(",")
seen = {"found": []}


def check(cond, what):
    if not cond:
        print(json.dumps({"ok": False, "failed": what, "seen": seen}))
        sys.exit(1)


def fnv1a(name):
    h = 0x811C9DC5
    for b in name.encode():
        h = ((h ^ b) * 0x01000193) & 0xFFFFFFFF
    return h


codes = {fnv1a(m): m for m in MODULES}

network = canopen.Network()
network.connect(interface="socketcand", host=HOST, port=PORT, channel="can0")
bootups = {}
lock = threading.Lock()


def on_heartbeat(can_id, data, timestamp):
    with lock:
        if len(data) == 1 and data[0] == 0x00:
            bootups.setdefault(can_id - 0x700, time.time())


try:
    lss = network.lss
    # The default 0.5 s is how long the master waits before it takes a
    # bit as 1; on loopback our answers come within milliseconds.
    lss.RESPONSE_TIMEOUT = TIMEOUT
    for k in range(COUNT + 1):
        ok, ident = lss.fast_scan()
        if not ok and k < COUNT:
            # One retry: a scan step whose answer came late reads as a 1.
            time.sleep(0.2)
            ok, ident = lss.fast_scan()
        if k == COUNT:
            seen["none_left"] = not ok
            break
        check(ok, "fast_scan found slave %d of %d" % (k + 1, COUNT))
        vendor, product, revision, serial = ident
        entry = {
            "vendor": vendor,
            "product": product,
            "revision": revision,
            "serial": serial,
            "module": codes.get(product),
        }
        # The slave found is in configuration state: inquire services.
        entry["inquired"] = [
            lss.inquire_lss_address(cs)
            for cs in (L.CS_INQUIRE_VENDOR_ID, L.CS_INQUIRE_PRODUCT_CODE,
                       L.CS_INQUIRE_REVISION_NUMBER, L.CS_INQUIRE_SERIAL_NUMBER)
        ]
        entry["node_id_before"] = lss.inquire_node_id()
        try:
            lss.configure_node_id(200)
            entry["out_of_range"] = "accepted"
        except L.LssError as e:
            entry["out_of_range"] = str(e)
        node_id = BASE + k
        network.subscribe(0x700 + node_id, on_heartbeat)
        lss.configure_node_id(node_id)
        lss.store_configuration()
        lss.send_switch_state_global(lss.WAITING_STATE)
        entry["node_id"] = node_id
        seen["found"].append(entry)

    # Each configured drive: its boot-up, and 0x1018 by SDO at its new id.
    deadline = time.time() + 5
    while time.time() < deadline:
        with lock:
            if len(bootups) == COUNT:
                break
        time.sleep(0.05)
    for entry in seen["found"]:
        nid = entry["node_id"]
        with lock:
            entry["bootup"] = nid in bootups
        node = canopen.RemoteNode(nid, canopen.ObjectDictionary())
        network.add_node(node)
        node.sdo.RESPONSE_TIMEOUT = 1.0
        entry["sdo_identity"] = [
            struct.unpack("<I", node.sdo.upload(0x1018, sub))[0] for sub in (1, 2, 3, 4)
        ]

    # Switch state selective picks one configured drive by its address.
    if seen["found"]:
        first = seen["found"][0]
        lss.send_switch_state_selective(first["vendor"], first["product"],
                                        first["revision"], first["serial"])
        seen["selected_node_id"] = lss.inquire_node_id()
        lss.send_switch_state_global(lss.WAITING_STATE)
finally:
    network.disconnect()

print(json.dumps({"ok": True, "seen": seen}))
