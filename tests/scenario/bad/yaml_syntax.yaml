topology: [unclosed
time: {dt: 1 ms
