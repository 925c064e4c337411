# Failover over backup links (topology/backup9.dot): `tail` is lost at 20 s. Its follower `slot`
# switches to its first backup leader, `left1`, re-parents (its adaptive gains carry over, see
# scenarios/README.md, "Faults") and converges again; `sweep` keeps following `slot`.
name: backup9_lost
topology: ../topology/backup9.dot
time: {dt: 1 ms, duration: 90 s, record_interval: 10 ms}
tolerance: {V: 0.02 m/s, alpha: 0.02 deg, q: 0.02 deg/s, theta: 0.02 deg, beta: 0.02 deg,
            p: 0.02 deg/s, r: 0.02 deg/s}
events:
  - {at: 20 s, lost: tail}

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
    disturbance: {longitudinal: [-2 deg, 0.01], lateral: [1 deg, 0.3 deg]}
  left1:
    initial_state: {longitudinal: [-2 m/s, -1 deg, 0 deg/s, 1 deg], lateral: [1 deg, -2 deg/s, -1 deg/s]}
    uncertainty: {longitudinal: {input_gain: [0.7, 1.25]}, lateral: {input_gain: 0.8}}
    disturbance: {longitudinal: [-2 deg, -0.02], lateral: [1 deg, 1 deg]}
  right1:
    initial_state: {longitudinal: [3 m/s, -1 deg, 0 deg/s, -2 deg], lateral: [0.5 deg, 2 deg/s, 0 deg/s]}
    uncertainty: {longitudinal: {input_gain: [1.1, 1.1]}, lateral: {input_gain: 0.8}}
    disturbance: {longitudinal: [-1 deg, 0.03], lateral: [1 deg, 0.5 deg]}
  tail:
    initial_state: {longitudinal: [1 m/s, 1 deg, 0 deg/s, 0 deg], lateral: [0 deg, 1 deg/s, 0 deg/s]}
    uncertainty: {longitudinal: {input_gain: [0.9, 1.1]}, lateral: {input_gain: 1.1}}
    disturbance: {longitudinal: [1 deg, -0.02], lateral: [-0.5 deg, 0.3 deg]}
  slot:
    initial_state: {longitudinal: [-1 m/s, 0 deg, 0 deg/s, 2 deg], lateral: [1 deg, 0 deg/s, -1 deg/s]}
    uncertainty: {longitudinal: {input_gain: [0.8, 0.9]}, lateral: {input_gain: 1.2}}
    disturbance:
      longitudinal: {offset: [2 deg, 0.02], terms: [{basis: step, t0: 10 s, coeff: [0.5 deg, 0]}]}
      lateral: [0.5 deg, -0.5 deg]
  "*":
    initial_state: {longitudinal: [2 m/s, 0 deg, 0 deg/s, -1 deg], lateral: [-1 deg, 0 deg/s, 1 deg/s]}
    uncertainty: {longitudinal: {input_gain: [1.2, 0.9]}, lateral: {input_gain: 0.9}}
    disturbance: {longitudinal: [-1 deg, 0.03], lateral: [0.3 deg, 0.3 deg]}
