topology: ../../../topology/paper.dot
time: {dt: 1 ms, duration: 10 s}
uavs: {"*": {}}
events:
  - {at: 1 s, lost: lead}
