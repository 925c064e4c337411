# A switching topology on the 7-UAV V (topology/v7.dot): at 30 s left3 leaves its arm and
# follows right2, at 60 s it switches back to left2; from 45 s the link lead -> right1 is cut
# for 0.5 s: right1 holds its input with adaptation frozen while its data is stale (older than
# 250 ms), then flies on the fresh samples.
# Generated once with varied, seeded values and then kept as data: every follower has its own
# initial state, disturbance (constant, step, sine or cosine) and matched plant uncertainty
# (input effectiveness, some with state coupling), so every edge has something to reject.
name: v7_switch
topology: ../topology/v7.dot
time: {dt: 1 ms, duration: 90 s, record_interval: 10 ms}
# formation-keeping tolerance on |follower - leader| per state at the end
tolerance: {V: 0.02 m/s, alpha: 0.02 deg, q: 0.02 deg/s, theta: 0.02 deg, beta: 0.02 deg,
            p: 0.02 deg/s, r: 0.02 deg/s}

events:
  - {at: 30 s, switch: left3, to: right2}
  - {at: 45 s, cut: lead -> right1}
  - {at: 45.5 s, restore: lead -> right1}
  - {at: 60 s, switch: left3, to: left2}

defaults:
  airframe: silver_fox
  controller: mrac
  design:
    longitudinal: {lq_Q: [0.032, 0.21, 0.094, 0.076], lq_R: [1, 0.77], lyapunov_Q: 1, S: 2}
    lateral: {lq_Q: 1, lq_R: 1, lyapunov_Q: 1, S: 1}

uavs:
  lead:
    initial_state: {longitudinal: [0 m/s, -1 deg, 0 deg/s, 1 deg], lateral: [-1 deg, -2 deg/s, 1 deg/s]}
    command: {longitudinal: [4 deg, 0.05], lateral: [-1 deg, -1 deg]}
    disturbance:
      longitudinal: {offset: [-2 deg, 0.01], terms: []}
      lateral: [1 deg, 0.3 deg]
  left1:
    initial_state: {longitudinal: [-2 m/s, -1 deg, 0 deg/s, 1 deg], lateral: [1 deg, -2 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.7, 1.25]}
      lateral: {input_gain: 0.8}
    disturbance:
      longitudinal: {offset: [-2 deg, -0.02], terms: []}
      lateral: [1 deg, 1 deg]
  left2:
    initial_state: {longitudinal: [-2 m/s, -1 deg, 0 deg/s, -2 deg], lateral: [0 deg, 1 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 0.8]}
      lateral: {input_gain: 1.1}
    disturbance:
      longitudinal: {offset: [2 deg, -0.02], terms: []}
      lateral: [1 deg, 0.3 deg]
  left3:
    initial_state: {longitudinal: [0 m/s, -1 deg, 0 deg/s, 2 deg], lateral: [-1 deg, -2 deg/s, 1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 1.25]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [1 deg, 0.05], terms: [{basis: cos, omega: 0.3 rad/s, coeff: [0.5 deg, 0]}]}
      lateral: [-0.5 deg, 0.3 deg]
  right1:
    initial_state: {longitudinal: [3 m/s, -1 deg, 0 deg/s, -2 deg], lateral: [0.5 deg, 2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.1, 1.1], state_gain: [[0.01, 0], [0, 0], [0.002, 0], [0.05, 0]]}
      lateral: {input_gain: 0.8}
    disturbance:
      longitudinal: {offset: [-1 deg, 0.03], terms: [{basis: cos, omega: 0.2 rad/s, coeff: [0.3 deg, 0]}]}
      lateral: [1 deg, 0.5 deg]
  right2:
    initial_state: {longitudinal: [0 m/s, 1 deg, 0 deg/s, 0 deg], lateral: [1 deg, 2 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.7, 1.1]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [-2 deg, -0.04], terms: [{basis: step, t0: 30 s, coeff: [-0.5 deg, 0.01]}]}
      lateral: [0.5 deg, 0.5 deg]
  right3:
    initial_state: {longitudinal: [3 m/s, 0 deg, 0 deg/s, 0 deg], lateral: [-1 deg, 2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 0.8], state_gain: [[0.01, 0], [0, 0], [0.002, 0], [-0.03, 0]]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [-1 deg, 0.03], terms: [{basis: cos, omega: 0.3 rad/s, coeff: [0.3 deg, 0]}]}
      lateral: [-0.5 deg, 1 deg]
