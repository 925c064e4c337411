#!/usr/bin/env python3
# discovery_count.py SECONDS: how much discovery data each participant on the loopback receives in
# SECONDS: DATA(p) (SPDP, writer entity 000100c2) and SEDP DATA (000003c2 / 000004c2) submessages per
# destination UDP port, with the median, the largest and the five busiest ports. Root (an AF_PACKET
# socket on lo). Start it, then the run: sudo python3 tools/discovery_count.py 40 & wingman run ...
# (docs/performance.md#500-uavs-on-one-host).
import socket, struct, sys, time, collections
s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003)); s.bind(("lo", 0)); s.settimeout(0.2)
pc = collections.Counter(); ec = collections.Counter(); tot = collections.Counter()
end = time.time() + float(sys.argv[1])
while time.time() < end:
    try: pkt, addr = s.recvfrom(70000)
    except socket.timeout: continue
    if addr[2] == socket.PACKET_OUTGOING: continue
    eth = pkt[14:]
    if len(eth) < 28 or eth[9] != 17: continue
    ihl = (eth[0] & 15) * 4
    sport, dport = struct.unpack("!HH", eth[ihl:ihl+4])
    rtps = eth[ihl+8:]
    if rtps[:4] != b"RTPS": continue
    off = 20
    while off + 4 <= len(rtps):
        kind, flags = rtps[off], rtps[off+1]
        ln = struct.unpack("<H" if flags & 1 else ">H", rtps[off+2:off+4])[0]
        body = rtps[off+4:off+4+ln]
        tot[dport] += 1
        if kind in (0x15, 0x16) and len(body) >= 12:
            wid = body[8:12].hex()
            if wid == "000100c2": pc[dport] += 1
            elif wid in ("000003c2", "000004c2"): ec[dport] += 1
        if ln == 0: break
        off += 4 + ln
ports = sorted(set(pc) | set(ec))
vals = sorted(pc[p] for p in ports)
print("ports", len(ports), "DATA(p) per port: median", vals[len(vals)//2] if vals else 0, "max", max(vals) if vals else 0, "total", sum(vals))
ev = sorted(ec[p] for p in ports)
print("SEDP DATA per port: median", ev[len(ev)//2] if ev else 0, "max", max(ev) if ev else 0, "total", sum(ev))
for p in sorted(ports, key=lambda p: -pc[p])[:5]: print(" port", p, "DATA(p)", pc[p], "SEDP", ec[p], "all submsgs", tot[p])
