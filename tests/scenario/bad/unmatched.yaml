topology: ../../../topology/paper.dot
time: {dt: 1 ms, duration: 1 s}
uavs:
  lead: {}
  wing:
    uncertainty: {longitudinal: {A: [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,0]]}}
