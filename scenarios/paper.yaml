# The paper's case (Zhen, Tao, Xu, Song 2019, section 4): the wing UAV tracks the lead UAV, both
# Silver Fox airframes (eq. 32-33), both channels, each with its own adaptive controller
# (eq. 34-35). Every value the paper leaves open is stated here and marked "chosen".
name: paper
description: Zhen, Tao, Xu, Song (2019), section 4 - lead and wing Silver Fox UAVs
topology: ../topology/paper.dot

time:
  dt: 1 ms                 # chosen (the paper does not state its step)
  duration: 60 s           # chosen (the paper's figures do not fix it); long enough to settle
  record_interval: 10 ms

# The paper's Am = A, Bm = B: no parametric uncertainty in its simulation case, which is what
# its fixed-control errors imply (they match -Ae^-1 B (d - dm) of the exact model, see
# docs/paper.md). Uncertain plants are exercised by the other scenarios.

defaults:
  airframe: silver_fox
  controller: mrac
  design:
    longitudinal:
      # chosen: LQ weights behind k1* (SI units, radians). Fitted so that the fixed law's steady
      # error, -Ae^-1 B (d - dm), matches the paper's table (fit: docs/paper.md).
      lq_Q: [0.032, 0.21, 0.094, 0.076]
      lq_R: [1, 0.77]
      lyapunov_Q: [1, 1, 1, 1]      # chosen: Q of Ae'P + P Ae = -Q
      S: 1                          # chosen: S = I, Assumption 2 with Be = B (k4* = I)
      initial_gains: nominal        # chosen: adaptation starts from the fixed law's gains
    lateral:
      lq_Q: [1, 1, 1]               # chosen (no close fit exists for the lateral table)
      lq_R: [1, 1]
      lyapunov_Q: [1, 1, 1]
      S: 1
      initial_gains: nominal

uavs:
  lead:
    initial_state:
      longitudinal: [5 m/s, 0 deg, 0 deg/s, 0 deg]
      lateral: [1 deg, 0 deg/s, 0 deg/s]
    command:
      longitudinal: [5 deg, 0.05]
      lateral: [-2 deg, -1 deg]
    # dm(t) = dm0 + dm_1 f_1(t): the paper's "1 * [..]" read as a constant basis function
    # f_1 = 1 with coefficient 1 x [..]; angular components read in degrees (chosen: docs/paper.md).
    disturbance:
      longitudinal:
        offset: [1.8 deg, 0.05]
        terms: [{basis: constant, coeff: [1 deg, 0.02]}]
      lateral:
        offset: [0.8 deg, 0.5 deg]
        terms: [{basis: constant, coeff: [2 deg, 1 deg]}]
  wing:
    initial_state:
      longitudinal: [0 m/s, 0 deg, 0 deg/s, 2 deg]
      lateral: [0 deg, 0 deg/s, 0 deg/s]
    disturbance:
      longitudinal:
        offset: [3 deg, 0.1]
        terms: [{basis: constant, coeff: [10 deg, 0.15]}]  # "5 * [2, 0.03]"
      lateral:
        offset: [1 deg, 0.7 deg]
        terms: [{basis: constant, coeff: [0 deg, 6 deg]}]   # "3 * [0, 2]"

# The paper's reported final tracking errors (wing minus lead), printed beside ours by
# `wingman compare`.
reference:
  source: Zhen, Tao, Xu, Song (2019), section 4, final tracking errors of figures 2-6
  uav: wing
  fixed: {V: 1.3046 m/s, alpha: -1.0830 deg, q: 0.0226 deg/s, theta: -1.1288 deg,
          beta: 0.9053 deg, p: 3.1228 deg/s, r: 0.1203 deg/s}
  adaptive: {V: 0.2004 m/s, alpha: 0 deg, q: 0 deg/s, theta: 0 deg,
             beta: 0 deg, p: 0 deg/s, r: 0 deg/s}
