#!/usr/bin/env python3
"""agent_profile.py: where the agents of a `wingman run` spend their CPU, start-up and run apart.

Reads `perf script -F comm,pid,tid,time,ip,sym,dso` (a `perf record -g` of a whole run) on
stdin. Each wingman-agent process's samples are split at its first sample inside
wingman::core (its first step: in lockstep an agent steps as soon as it is ready), so
"start-up" is fork to first step and "run" the rest; a process with no step (the fork server)
is reported on its own. Each sample goes to the first category whose test any frame of its
call chain passes (the order below: a page fault inside Fast DDS counts as a page fault).
Frames without frame pointers end a chain early, so the categories are lower bounds of
what they name and "other" collects the rest.

  perf record -F 1999 -g -o run.data -- build/bin/wingman run S.yaml --out /tmp/x --plain
  perf script -i run.data -F comm,pid,tid,time,ip,sym,dso | python3 tools/agent_profile.py
"""
import collections
import re
import sys

CATEGORIES = [
    ("huge page zeroing (THP first touch)", lambda s, d: s == "do_huge_pmd_anonymous_page"),
    ("page fault (4 KiB)", lambda s, d: s == "asm_exc_page_fault"),
    ("fork and thread creation", lambda s, d: s in ("_Fork", "kernel_clone", "copy_process")),
    ("sendto", lambda s, d: s in ("__libc_sendto", "__send", "__x64_sys_sendto")),
    ("recvfrom", lambda s, d: s in ("__libc_recvfrom", "__x64_sys_recvfrom")),
    ("futex, sleep, poll", lambda s, d: s in ("__x64_sys_futex", "__x64_sys_clock_nanosleep",
                                              "__x64_sys_poll", "__x64_sys_nanosleep")),
    ("other system calls", lambda s, d: s == "entry_SYSCALL_64_after_hwframe"),
    ("kernel (interrupts, scheduling)", lambda s, d: d == "[kernel.kallsyms]"),
    ("wingman code (MRAC steps, agent)", lambda s, d: d == "wingman-agent"),
    ("libm", lambda s, d: d.startswith("libm.")),
    ("Fast DDS", lambda s, d: d.startswith(("libfastrtps", "libfastcdr"))),
    ("malloc and free", lambda s, d: d.startswith("libc.")
     and re.match(r"(_int_|malloc|cfree|free|sysmalloc)", s) is not None),
    ("libc, other", lambda s, d: d.startswith("libc.")),
    ("libstdc++", lambda s, d: d.startswith("libstdc++")),
    ("dynamic loader", lambda s, d: d.startswith("ld-linux")),
]


def samples(lines):
    """(comm, pid, tid, time, [(symbol, dso), ...]) per sample of perf script's output."""
    cur = None
    for line in lines:
        if not line.strip():
            if cur:
                yield cur
            cur = None
            continue
        if not line.startswith((" ", "\t")):
            m = re.match(r"(\S.*?)\s+(\d+)/(\d+)\s+([\d.]+):", line)
            cur = (m.group(1), int(m.group(2)), int(m.group(3)), float(m.group(4)), []) if m else None
            continue
        if cur is not None:
            parts = line.strip().split(None, 1)
            if len(parts) == 2:
                sym, _, dso = parts[1].rpartition(" (")
                cur[4].append((sym, dso.rstrip(")").split("/")[-1]))
    if cur:
        yield cur


def category(frames):
    for name, test in CATEGORIES:
        if any(test(s, d) for s, d in frames):
            return name
    return "other"


def main():
    by_pid = collections.defaultdict(list)
    per_comm = collections.Counter()
    for comm, pid, tid, t, frames in samples(sys.stdin):
        per_comm[comm] += 1
        if comm == "wingman-agent":
            by_pid[pid].append((t, frames))
    print("samples per program:", ", ".join(f"{c} {n}" for c, n in per_comm.most_common()))
    phases = {"start-up (fork to first step)": collections.Counter(), "run": collections.Counter(),
              "fork server": collections.Counter()}
    agents = 0
    for ss in by_pid.values():
        ss.sort(key=lambda x: x[0])
        first = next((t for t, fr in ss if any(s.startswith("wingman::core::") for s, _ in fr)), None)
        agents += first is not None
        for t, frames in ss:
            phase = "fork server" if first is None else ("start-up (fork to first step)" if t < first else "run")
            phases[phase][category(frames)] += 1
    for phase, c in phases.items():
        n = sum(c.values())
        if not n:
            continue
        print(f"{phase}: {n} samples" + (f", {n / agents:.1f} per agent" if phase != "fork server" else ""))
        for name, v in c.most_common():
            print(f"  {100 * v / n:5.1f} %  {name}")


if __name__ == "__main__":
    main()
