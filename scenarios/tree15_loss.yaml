# tree15.yaml over a lossy network: every link loses 10 % of its samples (seeded: the same
# samples in `wingman sim` and `wingman run`). A follower flies on the newest sample it holds,
# so a lost sample costs it one step of a held reference. Compare with tree15.yaml.
# Generated once with varied, seeded values and then kept as data: every follower has its own
# initial state, disturbance (constant, step, sine or cosine) and matched plant uncertainty
# (input effectiveness, some with state coupling), so every edge has something to reject.
name: tree15_loss
topology: ../topology/tree15.dot
time: {dt: 1 ms, duration: 120 s, record_interval: 10 ms}
# formation-keeping tolerance on |follower - leader| per state at the end
tolerance: {V: 0.02 m/s, alpha: 0.02 deg, q: 0.02 deg/s, theta: 0.02 deg, beta: 0.02 deg,
            p: 0.02 deg/s, r: 0.02 deg/s}

network:
  loss: 0.1
  seed: 7

defaults:
  airframe: silver_fox
  controller: mrac
  design:
    longitudinal: {lq_Q: [0.032, 0.21, 0.094, 0.076], lq_R: [1, 0.77], lyapunov_Q: 1, S: 2}
    lateral: {lq_Q: 1, lq_R: 1, lyapunov_Q: 1, S: 1}

uavs:
  lead:
    initial_state: {longitudinal: [-1 m/s, -1 deg, 0 deg/s, 2 deg], lateral: [-1 deg, 0 deg/s, -1 deg/s]}
    command: {longitudinal: [4 deg, 0.05], lateral: [-1 deg, -1 deg]}
    disturbance:
      longitudinal: {offset: [-2 deg, -0.04], terms: [{basis: sin, frequency: 0.1 Hz, coeff: [0.5 deg, 0.01]}]}
      lateral: [-0.5 deg, -0.5 deg]
  a:
    initial_state: {longitudinal: [0 m/s, 0 deg, 0 deg/s, 0 deg], lateral: [0.5 deg, 2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.9, 0.9]}
      lateral: {input_gain: 0.9}
    disturbance:
      longitudinal: {offset: [0.5 deg, -0.02], terms: [{basis: step, t0: 30 s, coeff: [-0.5 deg, 0.01]}]}
      lateral: [0.5 deg, 0.3 deg]
  b:
    initial_state: {longitudinal: [2 m/s, 0 deg, 0 deg/s, 1 deg], lateral: [1 deg, -2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.2, 1.1]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [2 deg, 0.03], terms: [{basis: cos, omega: 0.2 rad/s, coeff: [0.5 deg, 0]}]}
      lateral: [-1 deg, 0.3 deg]
  a1:
    initial_state: {longitudinal: [-1 m/s, 1 deg, 0 deg/s, -1 deg], lateral: [-1 deg, 1 deg/s, 1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.1, 0.9]}
      lateral: {input_gain: 0.8}
    disturbance:
      longitudinal: {offset: [1 deg, -0.04], terms: []}
      lateral: [0.5 deg, 0.5 deg]
  a2:
    initial_state: {longitudinal: [1 m/s, 1 deg, 0 deg/s, -1 deg], lateral: [0 deg, 1 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 1.1], state_gain: [[-0.01, 0], [0, 0.005], [0.002, 0], [0.05, 0]]}
      lateral: {input_gain: 1.1}
    disturbance:
      longitudinal: {offset: [1 deg, 0.01], terms: [{basis: cos, omega: 0.2 rad/s, coeff: [0.5 deg, 0]}]}
      lateral: [0.5 deg, 0.3 deg]
  b1:
    initial_state: {longitudinal: [-2 m/s, 1 deg, 0 deg/s, 1 deg], lateral: [1 deg, 2 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.9, 0.8], state_gain: [[0.01, 0], [0, 0], [0.002, 0], [0.05, 0]]}
      lateral: {input_gain: 1.1}
    disturbance:
      longitudinal: {offset: [-1 deg, 0.03], terms: [{basis: cos, omega: 0.3 rad/s, coeff: [0.3 deg, 0]}]}
      lateral: [1 deg, -0.5 deg]
  b2:
    initial_state: {longitudinal: [1 m/s, -1 deg, 0 deg/s, 2 deg], lateral: [1 deg, 0 deg/s, 1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.1, 1.1]}
      lateral: {input_gain: 0.8}
    disturbance:
      longitudinal: {offset: [-2 deg, 0.01], terms: [{basis: cos, omega: 0.3 rad/s, coeff: [0.5 deg, 0]}]}
      lateral: [-1 deg, 0.5 deg]
  a11:
    initial_state: {longitudinal: [2 m/s, 0 deg, 0 deg/s, 0 deg], lateral: [-1 deg, 2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.7, 1.1]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [-2 deg, -0.02], terms: [{basis: step, t0: 10 s, coeff: [1 deg, 0.01]}]}
      lateral: [1 deg, 0.5 deg]
  a12:
    initial_state: {longitudinal: [0 m/s, -1 deg, 0 deg/s, 2 deg], lateral: [0.5 deg, 2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.7, 1.1], state_gain: [[0, 0], [0, 0], [0.002, 0], [-0.03, 0]]}
      lateral: {input_gain: 0.9}
    disturbance:
      longitudinal: {offset: [1.5 deg, -0.04], terms: [{basis: cos, omega: 0.3 rad/s, coeff: [0.3 deg, 0]}]}
      lateral: [0.2 deg, -0.5 deg]
  a21:
    initial_state: {longitudinal: [0 m/s, 0 deg, 0 deg/s, 1 deg], lateral: [1 deg, -2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.2, 0.8]}
      lateral: {input_gain: 0.8}
    disturbance:
      longitudinal: {offset: [-1 deg, 0.03], terms: [{basis: sin, frequency: 0.1 Hz, coeff: [0.3 deg, 0.01]}]}
      lateral: [1 deg, 0.5 deg]
  a22:
    initial_state: {longitudinal: [0 m/s, 0 deg, 0 deg/s, -1 deg], lateral: [-1 deg, 2 deg/s, 1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 1.1]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [1.5 deg, 0.03], terms: []}
      lateral: [0.2 deg, 0.5 deg]
  b11:
    initial_state: {longitudinal: [-1 m/s, 0 deg, 0 deg/s, 0 deg], lateral: [0 deg, -2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.2, 0.9], state_gain: [[0.01, 0], [0, 0], [0.002, 0], [-0.03, 0]]}
      lateral: {input_gain: 0.8}
    disturbance:
      longitudinal: {offset: [2 deg, -0.04], terms: [{basis: cos, omega: 0.5 rad/s, coeff: [0.3 deg, 0]}]}
      lateral: [-0.5 deg, 0.5 deg]
  b12:
    initial_state: {longitudinal: [-1 m/s, 1 deg, 0 deg/s, -2 deg], lateral: [0.5 deg, 2 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.1, 0.9]}
      lateral: {input_gain: 1.1}
    disturbance:
      longitudinal: {offset: [-1 deg, 0.05], terms: [{basis: sin, frequency: 0.05 Hz, coeff: [0.5 deg, 0.01]}]}
      lateral: [0.5 deg, 1 deg]
  b21:
    initial_state: {longitudinal: [2 m/s, -1 deg, 0 deg/s, 1 deg], lateral: [-1 deg, 2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.1, 0.9]}
      lateral: {input_gain: 0.8}
    disturbance:
      longitudinal: {offset: [1 deg, -0.02], terms: []}
      lateral: [1 deg, -0.5 deg]
  b22:
    initial_state: {longitudinal: [2 m/s, 1 deg, 0 deg/s, 1 deg], lateral: [1 deg, -2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.1, 1.25], state_gain: [[0.01, 0], [0, 0.005], [0.002, 0], [-0.03, 0]]}
      lateral: {input_gain: 1.1}
    disturbance:
      longitudinal: {offset: [2 deg, 0.05], terms: []}
      lateral: [-0.5 deg, 0.5 deg]
