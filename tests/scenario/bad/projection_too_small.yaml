topology: ../../../topology/paper.dot
time: {dt: 1 ms, duration: 1 s}
uavs:
  lead: {}
  wing: {design: {longitudinal: {projection: 0.5}}}
