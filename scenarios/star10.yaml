# A 10-UAV star (topology/star10.dot): nine followers all track the lead.
# Generated once with varied, seeded values and then kept as data: every follower has its own
# initial state, disturbance (constant, step, sine or cosine) and matched plant uncertainty
# (input effectiveness, some with state coupling), so every edge has something to reject.
name: star10
topology: ../topology/star10.dot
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
    initial_state: {longitudinal: [2 m/s, -1 deg, 0 deg/s, 1 deg], lateral: [1 deg, -2 deg/s, -1 deg/s]}
    command: {longitudinal: [4 deg, 0.05], lateral: [-1 deg, -1 deg]}
    disturbance:
      longitudinal: {offset: [1 deg, 0.03], terms: [{basis: step, t0: 30 s, coeff: [0.5 deg, 0.01]}]}
      lateral: [-1 deg, 1 deg]
  s1:
    initial_state: {longitudinal: [0 m/s, -1 deg, 0 deg/s, -1 deg], lateral: [0.5 deg, -2 deg/s, 0 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 1.1]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [2 deg, 0.01], terms: [{basis: cos, omega: 0.2 rad/s, coeff: [0.5 deg, 0]}]}
      lateral: [0.2 deg, 0.3 deg]
  s2:
    initial_state: {longitudinal: [1 m/s, -1 deg, 0 deg/s, 1 deg], lateral: [1 deg, -2 deg/s, 1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.7, 0.9], state_gain: [[0.01, 0], [0, 0.005], [0.002, 0], [0.02, 0]]}
      lateral: {input_gain: 0.9}
    disturbance:
      longitudinal: {offset: [0.5 deg, 0.05], terms: [{basis: cos, omega: 0.3 rad/s, coeff: [0.5 deg, 0]}]}
      lateral: [-1 deg, 0.5 deg]
  s3:
    initial_state: {longitudinal: [2 m/s, -1 deg, 0 deg/s, -1 deg], lateral: [1 deg, 0 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.7, 1.25]}
      lateral: {input_gain: 1.1}
    disturbance:
      longitudinal: {offset: [2 deg, -0.04], terms: []}
      lateral: [-0.5 deg, 1 deg]
  s4:
    initial_state: {longitudinal: [2 m/s, 0 deg, 0 deg/s, 2 deg], lateral: [0 deg, -2 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.1, 0.9]}
      lateral: {input_gain: 0.9}
    disturbance:
      longitudinal: {offset: [1 deg, 0.03], terms: [{basis: cos, omega: 0.2 rad/s, coeff: [0.5 deg, 0]}]}
      lateral: [-0.5 deg, 0.3 deg]
  s5:
    initial_state: {longitudinal: [-2 m/s, 0 deg, 0 deg/s, 1 deg], lateral: [0.5 deg, 0 deg/s, 1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 0.9]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [0.5 deg, 0.03], terms: [{basis: sin, frequency: 0.02 Hz, coeff: [0.3 deg, 0.01]}]}
      lateral: [0.2 deg, 0.5 deg]
  s6:
    initial_state: {longitudinal: [-1 m/s, -1 deg, 0 deg/s, 0 deg], lateral: [1 deg, 2 deg/s, 1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 1.25]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [-1 deg, 0.05], terms: [{basis: step, t0: 30 s, coeff: [1 deg, 0.01]}]}
      lateral: [1 deg, 1 deg]
  s7:
    initial_state: {longitudinal: [-2 m/s, -1 deg, 0 deg/s, 1 deg], lateral: [1 deg, 2 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [1.1, 1.1]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [-1 deg, 0.05], terms: [{basis: cos, omega: 0.2 rad/s, coeff: [0.5 deg, 0]}]}
      lateral: [-1 deg, -0.5 deg]
  s8:
    initial_state: {longitudinal: [1 m/s, 1 deg, 0 deg/s, -2 deg], lateral: [-1 deg, 1 deg/s, -1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 0.8]}
      lateral: {input_gain: 1.2}
    disturbance:
      longitudinal: {offset: [1 deg, -0.02], terms: [{basis: cos, omega: 0.3 rad/s, coeff: [0.5 deg, 0]}]}
      lateral: [0.2 deg, 0.5 deg]
  s9:
    initial_state: {longitudinal: [3 m/s, 0 deg, 0 deg/s, 1 deg], lateral: [0.5 deg, 0 deg/s, 1 deg/s]}
    uncertainty:
      longitudinal: {input_gain: [0.8, 1.1]}
      lateral: {input_gain: 0.8}
    disturbance:
      longitudinal: {offset: [2 deg, 0.05], terms: [{basis: cos, omega: 0.2 rad/s, coeff: [0.3 deg, 0]}]}
      lateral: [0.2 deg, 1 deg]
