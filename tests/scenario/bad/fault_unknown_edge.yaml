topology: ../../../topology/backup9.dot
time: {dt: 1 ms, duration: 10 s}
uavs: {"*": {}}
network:
  links:
    "left1 -> right2": {loss: 0.1}
