topology: ../../../topology/backup9.dot
time: {dt: 1 ms, duration: 10 s}
uavs: {"*": {}}
events:
  - {at: 1 s, lost: tail}
  - {at: 2 s, switch: sweep, to: tail}
