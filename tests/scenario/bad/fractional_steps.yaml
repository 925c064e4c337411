topology: ../../../topology/paper.dot
time: {dt: 1 ms, duration: 1.0005 s}
uavs: {lead: {}, wing: {}}
