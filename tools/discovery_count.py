#!/usr/bin/env python3
# discovery_count.py SECONDS: how much discovery data each participant on the loopback receives in
# SECONDS: DATA(p) (SPDP, writer entity 000100c2) and SEDP DATA (000003c2 / 000004c2) submessages per
# destination UDP port, with the median, the largest and the five busiest ports. Root (an AF_PACKET
# socket on lo). Start it, then the run: sudo python3 tools/discovery_count.py 40 & wingman run ...
# (docs/performance.md#500-uavs-on-one-host).
import sys, collections
from rtps_capture import submessages
pc = collections.Counter(); ec = collections.Counter(); tot = collections.Counter()
for sport, dport, kind, flags, body in submessages(float(sys.argv[1])):
    tot[dport] += 1
    if kind in (0x15, 0x16) and len(body) >= 12:
        wid = body[8:12].hex()
        if wid == "000100c2": pc[dport] += 1
        elif wid in ("000003c2", "000004c2"): ec[dport] += 1
ports = sorted(set(pc) | set(ec))
vals = sorted(pc[p] for p in ports)
print("ports", len(ports), "DATA(p) per port: median", vals[len(vals)//2] if vals else 0, "max", max(vals) if vals else 0, "total", sum(vals))
ev = sorted(ec[p] for p in ports)
print("SEDP DATA per port: median", ev[len(ev)//2] if ev else 0, "max", max(ev) if ev else 0, "total", sum(ev))
for p in sorted(ports, key=lambda p: -pc[p])[:5]: print(" port", p, "DATA(p)", pc[p], "SEDP", ec[p], "all submsgs", tot[p])
