# A 5-UAV column (topology/chain5.dot) whose every link delays samples by 50 ms: each follower
# flies on its leader's state of 50 steps ago (zero-order hold), so the column keeps formation
# with a lag that adds up along the chain. Compare with chain5.yaml.
name: chain5_delay
topology: ../topology/chain5.dot
time: {dt: 1 ms, duration: 90 s, record_interval: 10 ms}
tolerance: {V: 0.05 m/s, alpha: 0.05 deg, q: 0.05 deg/s, theta: 0.05 deg, beta: 0.05 deg,
            p: 0.05 deg/s, r: 0.05 deg/s}
network:
  delay: 50 ms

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
    disturbance: {longitudinal: [1 deg, 0.02], lateral: [0.5 deg, 0.2 deg]}
  "*":
    initial_state: {longitudinal: [0 m/s, 0 deg, 0 deg/s, 2 deg], lateral: [0 deg, 2 deg/s, 0 deg/s]}
    uncertainty: {longitudinal: {input_gain: [0.8, 1.1]}, lateral: {input_gain: 0.9}}
    disturbance: {longitudinal: [2 deg, 0.05], lateral: [1 deg, -0.5 deg]}
