topology: ../../../topology/paper.dot
time: {dt: 1 ms, duration: 1 s}
uavs:
  lead: {}
  wing:
    initial_state: {longitudinal: [0 m/s, 0 deg, 0 deg/s]}
