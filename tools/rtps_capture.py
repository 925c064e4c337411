# rtps_capture.py: the RTPS submessages that cross the loopback, for rtps_sniff.py and
# discovery_count.py. Root (an AF_PACKET socket on lo); sees the loopback of the network
# namespace it runs in.
import socket, struct, time


def submessages(seconds):
    """Yields (sport, dport, kind, flags, body) for every RTPS submessage received on lo for
    `seconds` (each datagram once: outgoing copies are skipped)."""
    s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(0x0003))
    s.bind(("lo", 0))
    s.settimeout(0.2)
    end = time.time() + seconds
    while time.time() < end:
        try:
            pkt, addr = s.recvfrom(70000)
        except socket.timeout:
            continue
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
            yield sport, dport, kind, flags, rtps[off+4:off+4+ln]
            if ln == 0: break
            off += 4 + ln
