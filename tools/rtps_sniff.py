#!/usr/bin/env python3
# rtps_sniff.py SECONDS: counts the RTPS submessages crossing the loopback for SECONDS, per UDP
# source -> destination port (and HEARTBEAT / ACKNACK / DATA / GAP per writer entity and sequence
# number). Root (an AF_PACKET socket on lo); run it inside the namespace of the run, e.g.
#   ip netns exec X python3 tools/rtps_sniff.py 3
# What it tells: during a stall, traffic of user endpoints (HEARTBEAT, ACKNACK, DATA) means DDS is
# still repairing something; silence (only SPDP, entity 000100c2) means everything sent was
# delivered and the processes wait for each other (docs/performance.md#lockstep-deadlock-on-a-late-repair).
import struct, sys, collections
from rtps_capture import submessages
names = {0x06: "ACKNACK", 0x07: "HEARTBEAT", 0x08: "GAP", 0x09: "INFO_TS", 0x0e: "INFO_DST", 0x12: "NACK_FRAG", 0x13: "HB_FRAG", 0x15: "DATA", 0x16: "DATA_FRAG", 0x01: "PAD", 0x0c: "INFO_SRC", 0x0d: "INFO_REPLY"}
cnt = collections.Counter(); detail = collections.Counter()
for sport, dport, kind, flags, body in submessages(float(sys.argv[1])):
    k = names.get(kind, hex(kind))
    cnt[(sport, dport, k)] += 1
    e = "<" if flags & 1 else ">"
    if kind == 0x07 and len(body) >= 28:
        rid, wid = body[0:4].hex(), body[4:8].hex()
        fh, fl, lh, ll = struct.unpack(e+"iIiI", body[8:24])
        detail[(sport, dport, "HB", wid, fl, ll)] += 1
    if kind == 0x06 and len(body) >= 20:
        rid, wid = body[0:4].hex(), body[4:8].hex()
        bh, bl, nb = struct.unpack(e+"iII", body[8:20])
        detail[(sport, dport, "ACKNACK", wid, bl, nb)] += 1
    if kind in (0x15, 0x16) and len(body) >= 20:
        wid = body[8:12].hex(); sh, sl = struct.unpack(e+"iI", body[12:20])
        detail[(sport, dport, k, wid, sl)] += 1
    if kind == 0x12 and len(body) >= 20:
        wid = body[4:8].hex(); sh, sl = struct.unpack(e+"iI", body[8:16])
        detail[(sport, dport, "NACK_FRAG", wid, sl)] += 1
    if kind == 0x08 and len(body) >= 24:
        wid = body[4:8].hex(); sh, sl = struct.unpack(e+"iI", body[8:16])
        detail[(sport, dport, "GAP", wid, sl)] += 1
for k, v in sorted(cnt.items()): print("count", k, v)
for k, v in sorted(detail.items(), key=str): print("detail", k, v)
