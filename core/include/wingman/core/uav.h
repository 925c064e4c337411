// wingman/core/uav.h: one UAV (plant and controller, every channel) and its per-step function.
//
// This is the one step function of wingman: `wingman sim` calls it for every UAV in
// topological order within one process, `wingman-agent` calls it in its own process with the
// leader's sample received over DDS. Same inputs, same bits.
//
// Discretization of step k, over [t_k, t_k + dt] with t_k = k dt (computed, not accumulated):
//   1. the nominal leader's sample of step k, (xm_k, um_k), is held (zero-order hold);
//   2. the controller samples x_k and computes u_k (eq. 12 adaptive, eq. 9 fixed; the lead
//      applies its commanded um(t_k)); u_k is held over the step: it is the *applied* input;
//   3. the true plant x' = A x + B u_k + B d(t) is integrated by classical RK4, d(t) evaluated
//      at t_k, t_k + dt/2 and t_k + dt;
//   4. the adaptive laws (13)-(18), Theta' = g w(t)^T with g = -S'Be'P e, are integrated by the
//      same RK4 stages (e and the basis functions at the stage points, xm and um held), so that
//      gains and state advance consistently;
//   5. with projection on, Theta is projected back onto the ball ||Theta||_F <= bound.
// The sample of step k is (t_k, x_k, u_k). Holding the leader's sample makes the scheme first
// order in dt; tests check convergence to the continuous-time solution as dt shrinks.
//
// Adaptive gains of a channel, stacked as Theta = [k1^T | k2 | k3^T | k50 | k5_1..k5_q |
// k5m_1..k5m_qm] (p x (2n + p + 1 + q + qm)) with regressor w = [e; um; xm; 1; f_1(t)..f_q(t);
// fm_1(t)..fm_qm(t)], so u = Theta w (eq. 12) and Theta' = g w^T (eq. 13-18).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wingman/core/model.h"
#include "wingman/core/signal.h"

namespace wingman::core {

inline constexpr int kMaxChannels = 4;
inline constexpr int kMaxUavStates = kMaxChannels * kMaxStates;
inline constexpr int kMaxUavInputs = kMaxChannels * kMaxInputs;

using UavStateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUavStates, 1>;
using UavInputVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUavInputs, 1>;
using ChannelScalars = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxChannels, 1>;

/// What a UAV publishes for step k: enough for its followers' laws and for the monitor.
struct Sample {
  std::int64_t step = 0;
  double t = 0;             ///< t_k = k dt [s]
  UavStateVector x;         ///< x_k, channels stacked in order [SI, rad]
  UavInputVector u;         ///< u_k applied over [t_k, t_k + dt], channels stacked [SI, rad]
  ChannelScalars gain_norm; ///< ||Theta||_F per channel (0 for the lead and the fixed law)
};

enum class ControllerKind { kLead, kFixed, kMrac };

/// One channel of one UAV: the simulated true plant and what its controller knows.
struct ChannelConfig {
  MatrixXd A, B;        ///< the *true* plant (may differ from the nominal design model)
  VectorXd x0;          ///< initial state [SI, rad]
  Signal disturbance;   ///< true d(t), size p (its basis functions are known to the controller)
  ControllerKind kind = ControllerKind::kLead;
  Signal command;       ///< kLead: the commanded input um(t), size p
  // Followers:
  MatrixXd G;           ///< p x n, -S' Be' P (ChannelDesign::G)
  MatrixXd theta0;      ///< p x (2n + p + 1 + q + qm): initial gains (kFixed: the fixed gains)
  std::vector<Basis> leader_basis;  ///< fm_b: the nominal leader's disturbance basis functions
  Signal fixed_k5;      ///< kFixed: the law's k5(t) (what it knows of the disturbances), size p
  double projection_bound = 0;  ///< kMrac: ||Theta||_F bound; 0 = projection off
};

struct UavConfig {
  std::string id;
  double dt = 1e-3;  ///< [s]
  std::vector<ChannelConfig> channels;
};

/// Regressor width of a channel: 2n + p + 1 + q + qm.
Eigen::Index regressor_size(Eigen::Index n, Eigen::Index p, std::size_t q, std::size_t qm);

class ChannelStepper;  // fixed-size implementation per (n, p), see uav.cpp

/// One UAV, all channels. Not copyable; movable.
class UavSim {
 public:
  /// Validates sizes (std::invalid_argument naming the channel and field) and builds the
  /// steppers: fixed-size Eigen code for (n, p) = (4, 2) and (3, 2), dynamic-size otherwise.
  explicit UavSim(const UavConfig& config);
  ~UavSim();
  UavSim(UavSim&&) noexcept;
  UavSim& operator=(UavSim&&) noexcept;

  /// Step k: reads the leader's sample (nullptr for the lead), returns this UAV's sample of
  /// step k and advances the state to step k + 1. Steps must be called in order 0, 1, 2, ...
  /// A follower's `leader` is normally the leader's sample of step k; a held or delayed one
  /// (leader.step < k) is used as it is (zero-order hold); leader.step > k or sizes that do not
  /// fit throw std::invalid_argument. A follower with `leader` null has no reference this step:
  /// it holds its previous input (zero before the first step) and does not adapt (no data yet).
  /// `adapt` false (stale data): the law runs on `leader` with the gains as they are, without
  /// adaptation over the step, so the loop stays closed while no fresh error is learnt from.
  /// Throws std::runtime_error when x_k or u_k is not finite (the closed loop diverged).
  const Sample& step(std::int64_t k, const Sample* leader, bool adapt = true);

  /// Re-parents a follower onto a new leader: `config` is its plan against that leader
  /// (scenario::plan_uav with the leader given). The state, the last input and the gains that do
  /// not depend on the leader (k1, k2, k3, k50 and the own-disturbance terms k5_b) carry over;
  /// the terms of the new leader's disturbance basis (k5m_b) start from `config`'s initial
  /// gains. Throws std::invalid_argument for the lead or a plan of other sizes.
  void reparent(const UavConfig& config);

  const std::string& id() const { return id_; }
  double dt() const { return dt_; }
  std::int64_t next_step() const { return next_; }
  Eigen::Index state_size() const { return nx_; }
  Eigen::Index input_size() const { return nu_; }
  std::size_t channels() const { return steppers_.size(); }
  /// Current state x_{next_step()} and gains Theta of channel c (copies, for tests and tools).
  VectorXd state() const;
  MatrixXd gains(std::size_t c) const;

 private:
  std::string id_;
  double dt_;
  std::int64_t next_ = 0;
  Eigen::Index nx_ = 0, nu_ = 0;
  bool lead_ = false;
  std::vector<std::unique_ptr<ChannelStepper>> steppers_;
  std::vector<Eigen::Index> channel_states_, channel_inputs_;
  Sample sample_;
};

}  // namespace wingman::core
