topology: ../../../topology/paper.dot
time: {dt: 1 ms, duration: 10 s}
uavs: {"*": {}}
network: {delay: 300 ms, stale_after: 200 ms}
