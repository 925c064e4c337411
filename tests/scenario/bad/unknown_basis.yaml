topology: ../../../topology/paper.dot
time: {dt: 1 ms, duration: 1 s}
uavs:
  lead: {}
  wing:
    disturbance: {longitudinal: {terms: [{basis: saw, coeff: [1 deg, 0]}]}}
