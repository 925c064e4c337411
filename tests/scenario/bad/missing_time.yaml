topology: ../../../topology/paper.dot
uavs: {lead: {}, wing: {}}
