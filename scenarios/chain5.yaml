# A 5-UAV column (topology/chain5.dot): each UAV tracks the one ahead of it, so a follower's
# "leader input" um is the applied input of another adaptive follower. Every UAV has its own
# disturbance (constant, step, sine, square) and every follower an uncertain plant (matched:
# input effectiveness and state coupling), so every edge has something to reject.
name: chain5
topology: ../topology/chain5.dot
time: {dt: 1 ms, duration: 90 s, record_interval: 10 ms}
# formation-keeping tolerance on |follower - leader| per state at the end
tolerance: {V: 0.02 m/s, alpha: 0.02 deg, q: 0.02 deg/s, theta: 0.02 deg, beta: 0.02 deg,
            p: 0.02 deg/s, r: 0.02 deg/s}

defaults:
  airframe: silver_fox
  controller: mrac
  design:
    longitudinal: {lq_Q: [0.032, 0.21, 0.094, 0.076], lq_R: [1, 0.77], lyapunov_Q: 1, S: 2}
    lateral: {lq_Q: 1, lq_R: 1, lyapunov_Q: 1, S: 1}

uavs:
  lead:
    initial_state: {longitudinal: [3 m/s, 1 deg, 0 deg/s, 0 deg], lateral: [1 deg, 0 deg/s, 0 deg/s]}
    command: {longitudinal: [4 deg, 0.05], lateral: [-1 deg, -1 deg]}
    disturbance:
      longitudinal: {offset: [1 deg, 0.02], terms: [{basis: sin, frequency: 0.1 Hz, coeff: [0.5 deg, 0.01]}]}
      lateral: [0.5 deg, 0.2 deg]
  uav1:
    initial_state: {longitudinal: [0 m/s, 0 deg, 0 deg/s, 2 deg], lateral: [0 deg, 2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 1.1]}
      lateral: {input_gain: 0.9}
    disturbance:
      longitudinal: {offset: [2 deg, 0.05], terms: [{basis: step, t0: 20 s, coeff: [1 deg, -0.02]}]}
      lateral: [1 deg, -0.5 deg]
  uav2:
    initial_state: {longitudinal: [-2 m/s, 0 deg, 0 deg/s, -1 deg], lateral: [-1 deg, 0 deg/s, 1 deg/s]}
    uncertainty:
      longitudinal:
        input_gain: 0.7
        state_gain: [[0.01, 0], [0, 0.005], [0.002, 0], [0.05, 0]]
      lateral: {input_gain: [1.2, 0.85]}
    disturbance:
      longitudinal:
        offset: [-1 deg, 0.03]
        terms: [{basis: step, t0: 30 s, coeff: [0.5 deg, 0.01]}]
      lateral: {offset: [0, 1 deg], terms: [{basis: cos, omega: 0.5 rad/s, coeff: [0.5 deg, 0]}]}
  uav3:
    initial_state: {longitudinal: [1 m/s, -1 deg, 0 deg/s, 1 deg], lateral: [0.5 deg, 0 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.25, 0.9]}
      lateral: {input_gain: 0.8, state_gain: [[0, 0.01], [0.05, 0], [0, 0.02]]}
    disturbance:
      longitudinal: [1.5 deg, -0.04]
      lateral: {offset: [-0.5 deg, 0.5 deg], terms: [{basis: sin, frequency: 0.05 Hz, phase: 90 deg, coeff: [0.3 deg, 0.3 deg]}]}
  uav4:
    initial_state: {longitudinal: [0 m/s, 2 deg, 0 deg/s, 0 deg], lateral: [0 deg, 0 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: 0.9}
      lateral: {input_gain: [0.9, 1.1]}
    disturbance:
      longitudinal: {offset: [0.5 deg, 0.01], terms: [{basis: constant, coeff: [1 deg, 0.01]}]}
      lateral: [0.2 deg, -0.3 deg]
