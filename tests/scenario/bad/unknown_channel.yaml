topology: ../../../topology/paper.dot
time: {dt: 1 ms, duration: 1 s}
uavs:
  lead: {}
  wing:
    initial_state: {lon: [0, 0, 0, 0]}
