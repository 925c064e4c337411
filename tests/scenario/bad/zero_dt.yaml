topology: ../../../topology/paper.dot
time: {dt: 0 s, duration: 1 s}
uavs: {lead: {}, wing: {}}
