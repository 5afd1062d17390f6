#!/usr/bin/python3
"""A CANopen reaction wheel written against CiA 301 with python3-can, sharing no code with the
testbed: it implements exactly what config/devices/examples/cia402_style_wheel.eds declares.

    foreign_wheel.py IFACE NODE_ID [--inertia KG_M2] [--initial-speed RAD_S] [--log FILE]

Boot-up message, heartbeat (0x1017), NMT (start, stop, pre-operational, resets), expedited SDO
upload/download with aborts for unknown objects, RPDO1 target torque 0x6071 (INTEGER16, per mille
of the rated torque 0x6076 = 0.1 N m) applied at the next SYNC, TPDO1 after each SYNC: velocity
actual 0x606C (INTEGER32, 1e-3 rad/s) and torque actual 0x6077 (INTEGER16, per mille). Its
rotor: speed += torque / inertia * dt with dt between SYNCs given by --period. Stops on SIGTERM;
writes a one-line summary to --log.
"""
import argparse
import signal
import struct
import sys
import time

import can

RATED_TORQUE_NM = 0.1
PRE_OP, OPERATIONAL, STOPPED = 0x7F, 0x05, 0x04


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("iface")
    ap.add_argument("node_id", type=lambda s: int(s, 0))
    ap.add_argument("--inertia", type=float, default=0.01)
    ap.add_argument("--initial-speed", type=float, default=0.0)
    ap.add_argument("--period", type=float, default=0.1, help="SYNC period [s] (sim time)")
    ap.add_argument("--log", default=None)
    a = ap.parse_args()
    nid = a.node_id
    bus = can.Bus(interface="socketcan", channel=a.iface,
                  can_filters=[{"can_id": 0x000, "can_mask": 0x7FF}, {"can_id": 0x080, "can_mask": 0x7FF},
                               {"can_id": 0x200 + nid, "can_mask": 0x7FF}, {"can_id": 0x600 + nid, "can_mask": 0x7FF}])
    od = {
        (0x1000, 0): ("<I", 0x00000192), (0x1001, 0): ("<B", 0), (0x1017, 0): ("<H", 100),
        (0x1018, 0): ("<B", 4), (0x1018, 1): ("<I", 0x00000ABC), (0x1018, 2): ("<I", 0x00402001),
        (0x1018, 3): ("<I", 0x00020000), (0x1018, 4): ("<I", 7), (0x6076, 0): ("<I", 100000),
        (0x606C, 0): ("<i", 0), (0x6071, 0): ("<h", 0), (0x6077, 0): ("<h", 0),
    }
    read_only = {(0x1000, 0), (0x1001, 0), (0x1018, 0), (0x1018, 1), (0x1018, 2), (0x1018, 3), (0x1018, 4),
                 (0x6076, 0), (0x606C, 0), (0x6077, 0)}
    st = {"state": PRE_OP, "speed": a.initial_speed, "pending": None, "syncs": 0, "rpdos": 0, "sdo": 0,
          "nmt": 0, "boot_ups": 0}
    running = [True]
    signal.signal(signal.SIGTERM, lambda *_: running.__setitem__(0, False))
    signal.signal(signal.SIGINT, lambda *_: running.__setitem__(0, False))

    def send(cob, data):
        bus.send(can.Message(arbitration_id=cob, data=bytes(data), is_extended_id=False))

    def boot():
        st["state"], st["pending"] = PRE_OP, None
        od[(0x6071, 0)] = ("<h", 0)
        send(0x700 + nid, [0x00])
        st["boot_ups"] += 1

    def sdo(d):
        cmd, index, sub = d[0], d[1] | d[2] << 8, d[3]
        key = (index, sub)
        def abort(code):
            send(0x580 + nid, [0x80, d[1], d[2], sub] + list(struct.pack("<I", code)))
        if (cmd & 0xE0) == 0x40:  # initiate upload
            if key not in od:
                return abort(0x06020000 if index not in {k[0] for k in od} else 0x06090011)
            fmt, v = od[key]
            raw = struct.pack(fmt, v)
            n = len(raw)
            send(0x580 + nid, [0x43 | ((4 - n) << 2), d[1], d[2], sub] + list(raw) + [0] * (4 - n))
        elif (cmd & 0xE0) == 0x20:  # initiate download, expedited only
            if key not in od:
                return abort(0x06020000)
            if key in read_only:
                return abort(0x06010002)
            if not (cmd & 0x02):
                return abort(0x05040001)  # segmented: not implemented by this device
            fmt, _ = od[key]
            n = struct.calcsize(fmt)
            if (cmd & 0x01) and 4 - ((cmd >> 2) & 3) != n:
                return abort(0x06070010)
            od[key] = (fmt, struct.unpack(fmt, bytes(d[4:4 + n]))[0])
            send(0x580 + nid, [0x60, d[1], d[2], sub, 0, 0, 0, 0])
        elif cmd == 0x80:
            pass
        else:
            abort(0x05040001)
        st["sdo"] += 1

    boot()
    next_hb = time.monotonic() + od[(0x1017, 0)][1] / 1000.0
    while running[0]:
        m = bus.recv(timeout=0.01)
        now = time.monotonic()
        hb = od[(0x1017, 0)][1]
        if hb and now >= next_hb:
            send(0x700 + nid, [st["state"]])
            next_hb = now + hb / 1000.0
        if m is None or m.is_error_frame or m.is_remote_frame:
            continue
        cob, d = m.arbitration_id, list(m.data)
        if cob == 0x000 and len(d) == 2 and d[1] in (0, nid):
            st["nmt"] += 1
            if d[0] == 0x01: st["state"] = OPERATIONAL
            elif d[0] == 0x02: st["state"] = STOPPED
            elif d[0] == 0x80: st["state"] = PRE_OP
            elif d[0] in (0x81, 0x82): boot()
        elif cob == 0x600 + nid and len(d) == 8 and st["state"] != STOPPED:
            sdo(d)
        elif cob == 0x200 + nid and st["state"] == OPERATIONAL and len(d) >= 2:
            st["pending"] = struct.unpack("<h", bytes(d[0:2]))[0]
            st["rpdos"] += 1
        elif cob == 0x080 and st["state"] != STOPPED:
            st["syncs"] += 1
            if st["pending"] is not None:
                od[(0x6071, 0)] = ("<h", st["pending"])
                st["pending"] = None
            torque = od[(0x6071, 0)][1] * 1e-3 * RATED_TORQUE_NM if st["state"] == OPERATIONAL else 0.0
            od[(0x6077, 0)] = ("<h", int(round(torque / RATED_TORQUE_NM * 1e3)))
            if st["state"] == OPERATIONAL:
                # Telemetry of this SYNC: the speed at the start of the period and the torque
                # applied over it (the plant integrates the same torque).
                od[(0x606C, 0)] = ("<i", int(round(st["speed"] * 1e3)))
                send(0x180 + nid, list(struct.pack("<ih", od[(0x606C, 0)][1], od[(0x6077, 0)][1])))
            st["speed"] += torque / a.inertia * a.period
    bus.shutdown()
    summary = "foreign_wheel node 0x%02x: syncs %d rpdos %d sdo %d nmt %d boot_ups %d final_speed %.6f" % (
        nid, st["syncs"], st["rpdos"], st["sdo"], st["nmt"], st["boot_ups"], st["speed"])
    if a.log:
        with open(a.log, "w") as f:
            f.write(summary + "\n")
    print(summary, file=sys.stderr)


if __name__ == "__main__":
    main()
