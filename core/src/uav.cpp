#include "wingman/core/uav.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace wingman::core {

Eigen::Index regressor_size(Eigen::Index n, Eigen::Index p, std::size_t q, std::size_t qm) {
  return 2 * n + p + 1 + static_cast<Eigen::Index>(q + qm);
}

namespace {

constexpr int kMaxPhi = 1 + 2 * kMaxBasis;

/// Fixed size when R, C are known, else dynamic with a fixed capacity (never heap-allocated).
template <int R, int C, int MR, int MC>
using Mat = Eigen::Matrix<double, R, C,
                          ((R == 1 && C != 1) ? Eigen::RowMajor : Eigen::ColMajor),
                          (R == Eigen::Dynamic ? MR : R), (C == Eigen::Dynamic ? MC : C)>;

using BasisValues = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxPhi, 1>;

/// Values of basis functions at t (no allocation).
void eval_basis(const std::vector<Basis>& basis, double t, double* out) {
  for (std::size_t b = 0; b < basis.size(); ++b) out[b] = basis[b](t);
}

}  // namespace

class ChannelStepper {
 public:
  virtual ~ChannelStepper() = default;
  /// Writes x_k and u_k, advances to k + 1; returns ||Theta_k||_F.
  /// `adapt` false: the law with the gains as they are, no adaptation over the step.
  virtual double step(double t, double dt, const double* xm, const double* um, double* x_out,
                      double* u_out, bool adapt) = 0;
  /// No reference this step: applies the input of the previous step (zero before the first),
  /// integrates the plant, leaves the gains as they are. Writes x_k and u_k; returns ||Theta||_F.
  virtual double hold(double t, double dt, double* x_out, double* u_out) = 0;
  /// Takes the state and the gains that do not depend on the leader from `old` (a stepper of
  /// the same sizes): k1, k2, k3, k50 and the own-disturbance terms k5_b; the leader's terms
  /// k5m_b stay as this stepper was configured.
  virtual void carry_from(const ChannelStepper& old) = 0;
  virtual VectorXd state() const = 0;
  virtual MatrixXd gains() const = 0;
};

namespace {

template <int N, int P>
class ChannelStepperT final : public ChannelStepper {
  using VecN = Mat<N, 1, kMaxStates, 1>;
  using VecP = Mat<P, 1, kMaxInputs, 1>;
  using MatNN = Mat<N, N, kMaxStates, kMaxStates>;
  using MatNP = Mat<N, P, kMaxStates, kMaxInputs>;
  using MatPN = Mat<P, N, kMaxInputs, kMaxStates>;
  using MatPP = Mat<P, P, kMaxInputs, kMaxInputs>;
  using MatPPhi = Mat<P, Eigen::Dynamic, kMaxInputs, kMaxPhi>;

  /// offset + coefficients * basis(t), as stored matrices.
  struct VecSignal {
    VecP offset;
    MatPPhi coeff;  // p x (number of basis functions)
    std::vector<Basis> basis;
    void set(const Signal& s, Eigen::Index p) {
      offset = s.size() ? VecP(s.offset) : VecP(VecP::Zero(p));
      coeff.resize(p, static_cast<Eigen::Index>(s.basis.size()));
      for (std::size_t b = 0; b < s.basis.size(); ++b)
        coeff.col(static_cast<Eigen::Index>(b)) = s.coeff[b];
      basis = s.basis;
    }
    VecP at(double t) const {
      if (basis.empty()) return offset;
      BasisValues f(static_cast<Eigen::Index>(basis.size()));
      eval_basis(basis, t, f.data());
      return combine(f);
    }
    /// offset + coeff * f, for f the values of `basis` at some t.
    VecP combine(const BasisValues& f) const { return basis.empty() ? offset : VecP(offset + coeff * f); }
  };

 public:
  explicit ChannelStepperT(const ChannelConfig& c)
      : kind_(c.kind), n_(c.A.rows()), p_(c.B.cols()), bound_(c.projection_bound) {
    A_ = c.A;
    B_ = c.B;
    x_ = c.x0;
    dist_.set(c.disturbance, p_);
    // The disturbance's basis functions are also the law's own terms f_b (eq. 12).
    for (const Basis& b : c.disturbance.basis) dist_ix_.push_back(distinct(b));
    if (kind_ == ControllerKind::kLead) {
      cmd_.set(c.command, p_);
      return;
    }
    G_ = c.G;
    nphi_ = 1 + static_cast<Eigen::Index>(c.disturbance.basis.size() + c.leader_basis.size());
    if (kind_ == ControllerKind::kMrac)  // only the adaptive law has the leader's terms in phi
      for (const Basis& b : c.leader_basis) leader_ix_.push_back(distinct(b));
    K1t_ = c.theta0.leftCols(n_);
    K2_ = c.theta0.middleCols(n_, p_);
    K3t_ = c.theta0.middleCols(n_ + p_, n_);
    K5_ = c.theta0.rightCols(nphi_);
    k5_fixed_.set(c.fixed_k5, p_);
  }

  double step(double t, double dt, const double* xm_p, const double* um_p, double* x_out,
              double* u_out, bool adapt) override {
    Eigen::Map<VecN>(x_out, n_) = x_;
    if (kind_ == ControllerKind::kLead) {
      const VecP u = cmd_.at(t);
      Eigen::Map<VecP>(u_out, p_) = u;
      Stages st;
      x_ = rk4(t, dt, u, st);
      return 0.0;
    }
    const double norm = apply(t, dt, xm_p, um_p, u_out, adapt);
    return norm;
  }

  double hold(double t, double dt, double* x_out, double* u_out) override {
    Eigen::Map<VecN>(x_out, n_) = x_;
    Eigen::Map<VecP>(u_out, p_) = u_last_;
    Stages st;
    x_ = rk4(t, dt, u_last_, st);
    return kind_ == ControllerKind::kMrac ? gain_norm() : 0.0;
  }

  void carry_from(const ChannelStepper& old) override {
    const auto* o = dynamic_cast<const ChannelStepperT*>(&old);
    if (!o || o->n_ != n_ || o->p_ != p_ || o->kind_ != kind_)
      throw std::invalid_argument("a re-parented channel must keep its sizes and controller");
    x_ = o->x_;
    u_last_ = o->u_last_;
    K1t_ = o->K1t_;
    K2_ = o->K2_;
    K3t_ = o->K3t_;
    const Eigen::Index own = 1 + static_cast<Eigen::Index>(dist_ix_.size());
    K5_.leftCols(own) = o->K5_.leftCols(own);
  }

 private:
  /// The follower's law for step k (eq. 9 or 12) and the plant (and adaptive laws) over it.
  double apply(double t, double dt, const double* xm_p, const double* um_p, double* u_out,
               bool adapt) {
    const VecN xm = Eigen::Map<const VecN>(xm_p, n_);
    const VecP um = Eigen::Map<const VecP>(um_p, p_);
    const VecN e = x_ - xm;
    if (kind_ == ControllerKind::kFixed) {  // eq. (9) with the nominal gains
      const VecP u = K1t_ * e + K2_ * um + K3t_ * xm + k5_fixed_.at(t);
      Eigen::Map<VecP>(u_out, p_) = u;
      u_last_ = u;
      Stages st;
      x_ = rk4(t, dt, u, st);
      return 0.0;
    }
    // eq. (12)
    BasisValues phi1(nphi_), phi2(nphi_), phi3(nphi_);
    eval_points(t, dt);
    phi(0, phi1.data());
    const VecP u = K1t_ * e + K2_ * um + K3t_ * xm + K5_ * phi1;
    Eigen::Map<VecP>(u_out, p_) = u;
    u_last_ = u;
    const double norm = gain_norm();
    Stages st;
    const VecN x_next = rk4_evaluated(dt, u, st);
    if (!adapt) {
      x_ = x_next;
      return norm;
    }
    // The same RK4 stages for Theta' = g w^T, g = G e (eq. 13-18), xm and um held.
    const VecN e2 = st.x2 - xm, e3 = st.x3 - xm, e4 = st.x4 - xm;
    const VecP g1 = G_ * e, g2 = G_ * e2, g3 = G_ * e3, g4 = G_ * e4;
    const double w = dt / 6.0;
    const VecP gs = w * (g1 + 2.0 * g2 + 2.0 * g3 + g4);
    phi(1, phi2.data());
    phi(2, phi3.data());
    K1t_ += w * (g1 * e.transpose() + 2.0 * g2 * e2.transpose() + 2.0 * g3 * e3.transpose() +
                 g4 * e4.transpose());
    K2_ += gs * um.transpose();
    K3t_ += gs * xm.transpose();
    K5_ += w * (g1 * phi1.transpose() + (2.0 * (g2 + g3)) * phi2.transpose() +
                g4 * phi3.transpose());
    if (bound_ > 0) {  // projection onto ||Theta||_F <= bound
      const double nrm = gain_norm();
      if (nrm > bound_) {
        const double s = bound_ / nrm;
        K1t_ *= s;
        K2_ *= s;
        K3t_ *= s;
        K5_ *= s;
      }
    }
    x_ = x_next;
    return norm;
  }


 public:
  VectorXd state() const override { return x_; }

  MatrixXd gains() const override {
    if (kind_ == ControllerKind::kLead) return MatrixXd();
    MatrixXd th(p_, 2 * n_ + p_ + nphi_);
    th << K1t_, K2_, K3t_, K5_;
    return th;
  }

 private:
  struct Stages {
    VecN x2, x3, x4;  ///< RK4 stage states (x1 = x_k)
  };

  /// Classical RK4 of x' = A x + B (u + d(t)) over [t, t + dt] with u held; returns x_{k+1}.
  VecN rk4(double t, double dt, const VecP& u, Stages& st) {
    eval_points(t, dt);
    return rk4_evaluated(dt, u, st);
  }
  /// The same, with the basis functions already evaluated at t, t + dt/2, t + dt (eval_points).
  VecN rk4_evaluated(double dt, const VecP& u, Stages& st) const {
    const VecP d1 = dist_at(0), d2 = dist_at(1), d3 = dist_at(2);
    const VecN k1 = A_ * x_ + B_ * (u + d1);
    st.x2 = x_ + (0.5 * dt) * k1;
    const VecN k2 = A_ * st.x2 + B_ * (u + d2);
    st.x3 = x_ + (0.5 * dt) * k2;
    const VecN k3 = A_ * st.x3 + B_ * (u + d2);
    st.x4 = x_ + dt * k3;
    const VecN k4 = A_ * st.x4 + B_ * (u + d3);
    return x_ + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }

  /// Index of `b` in distinct_ (added when new).
  std::size_t distinct(const Basis& b) {
    for (std::size_t j = 0; j < distinct_.size(); ++j) {
      const Basis& a = distinct_[j];
      if (a.kind == b.kind && a.t0 == b.t0 && a.omega == b.omega && a.phase == b.phase &&
          a.period == b.period && a.duty == b.duty)
        return j;
    }
    distinct_.push_back(b);
    return distinct_.size() - 1;
  }
  /// Every distinct basis function at the step's three time points t, t + dt/2, t + dt, once
  /// per step: the disturbance (3 points of RK4), the law's own terms and the leader's terms
  /// (eq. 12, 17-18) share them. Evaluated separately they would cost 9 sines a step for one
  /// sine term (docs/performance.md#sample-queues); the values are the same.
  void eval_points(double t, double dt) {
    const double at[3] = {t, t + 0.5 * dt, t + dt};
    for (int s = 0; s < 3; ++s)
      for (std::size_t j = 0; j < distinct_.size(); ++j) values_[s][j] = distinct_[j](at[s]);
  }
  /// d at time point s (0: t, 1: t + dt/2, 2: t + dt).
  VecP dist_at(int s) const {
    BasisValues f(static_cast<Eigen::Index>(dist_ix_.size()));
    for (std::size_t b = 0; b < dist_ix_.size(); ++b) f[static_cast<Eigen::Index>(b)] = values_[s][dist_ix_[b]];
    return dist_.combine(f);
  }
  /// phi at time point s: [1; f_1 .. f_q; fm_1 .. fm_qm].
  void phi(int s, double* out) const {
    out[0] = 1.0;
    std::size_t i = 1;
    for (std::size_t j : dist_ix_) out[i++] = values_[s][j];
    for (std::size_t j : leader_ix_) out[i++] = values_[s][j];
  }
  double gain_norm() const {
    return std::sqrt(K1t_.squaredNorm() + K2_.squaredNorm() + K3t_.squaredNorm() +
                     K5_.squaredNorm());
  }

  ControllerKind kind_;
  Eigen::Index n_, p_, nphi_ = 0;
  double bound_;
  MatNN A_;
  MatNP B_;
  VecN x_;
  VecP u_last_ = VecP::Zero(p_);  ///< the input applied last (held when a step has no reference)
  VecSignal dist_, cmd_, k5_fixed_;
  MatPN G_, K1t_, K3t_;
  MatPP K2_;
  MatPPhi K5_;
  std::vector<Basis> distinct_;                    ///< the disturbance's and the leader's, once each
  std::vector<std::size_t> dist_ix_, leader_ix_;  ///< their indices in distinct_
  double values_[3][2 * kMaxBasis] = {};          ///< distinct_ at the step's three time points
};

std::unique_ptr<ChannelStepper> make_stepper(const ChannelConfig& c) {
  const auto n = c.A.rows(), p = c.B.cols();
  if (n == 4 && p == 2) return std::make_unique<ChannelStepperT<4, 2>>(c);
  if (n == 3 && p == 2) return std::make_unique<ChannelStepperT<3, 2>>(c);
  return std::make_unique<ChannelStepperT<Eigen::Dynamic, Eigen::Dynamic>>(c);
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

std::string size_text(const MatrixXd& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

void validate_channel(const ChannelConfig& c, const std::string& where) {
  const auto n = c.A.rows(), p = c.B.cols();
  require(n > 0 && n <= kMaxStates && c.A.cols() == n,
          where + ": A must be square with 1.." + std::to_string(kMaxStates) + " states, got " +
              size_text(c.A));
  require(p > 0 && p <= kMaxInputs && c.B.rows() == n,
          where + ": B must be " + std::to_string(n) + "xp with 1.." + std::to_string(kMaxInputs) +
              " inputs, got " + size_text(c.B));
  require(c.A.allFinite() && c.B.allFinite(), where + ": A or B has a non-finite entry");
  require(c.x0.size() == n && c.x0.allFinite(),
          where + ": initial state must have " + std::to_string(n) + " finite entries");
  require(c.disturbance.size() == 0 || c.disturbance.size() == p,
          where + ": disturbance must have " + std::to_string(p) + " entries");
  c.disturbance.validate();
  require(c.disturbance.basis.size() <= kMaxBasis,
          where + ": at most " + std::to_string(kMaxBasis) + " disturbance basis functions");
  if (c.kind == ControllerKind::kLead) {
    require(c.command.size() == p, where + ": the lead's command must have " +
                                       std::to_string(p) + " entries");
    c.command.validate();
    require(c.command.basis.size() <= kMaxBasis,
            where + ": at most " + std::to_string(kMaxBasis) + " command basis functions");
    return;
  }
  require(c.G.rows() == p && c.G.cols() == n && c.G.allFinite(),
          where + ": G must be " + std::to_string(p) + "x" + std::to_string(n));
  require(c.leader_basis.size() <= kMaxBasis,
          where + ": at most " + std::to_string(kMaxBasis) + " leader basis functions");
  const auto w = regressor_size(n, p, c.disturbance.basis.size(), c.leader_basis.size());
  require(c.theta0.rows() == p && c.theta0.cols() == w && c.theta0.allFinite(),
          where + ": initial gains must be " + std::to_string(p) + "x" + std::to_string(w) +
              ", got " + size_text(c.theta0));
  require(c.fixed_k5.size() == 0 || c.fixed_k5.size() == p,
          where + ": fixed k5 must have " + std::to_string(p) + " entries");
  c.fixed_k5.validate();
  require(std::isfinite(c.projection_bound) && c.projection_bound >= 0,
          where + ": projection bound must be >= 0");
}

}  // namespace

UavSim::UavSim(const UavConfig& config) : id_(config.id), dt_(config.dt) {
  require(std::isfinite(dt_) && dt_ > 0, "UAV " + id_ + ": dt must be > 0 s");
  require(!config.channels.empty() && config.channels.size() <= kMaxChannels,
          "UAV " + id_ + ": 1.." + std::to_string(kMaxChannels) + " channels expected");
  lead_ = config.channels.front().kind == ControllerKind::kLead;
  for (std::size_t c = 0; c < config.channels.size(); ++c) {
    const auto& ch = config.channels[c];
    const std::string where = "UAV " + id_ + ", channel " + std::to_string(c + 1);
    validate_channel(ch, where);
    require((ch.kind == ControllerKind::kLead) == lead_,
            where + ": the lead's channels are all open loop, a follower's all controlled");
    steppers_.push_back(make_stepper(ch));
    channel_states_.push_back(ch.A.rows());
    channel_inputs_.push_back(ch.B.cols());
    nx_ += ch.A.rows();
    nu_ += ch.B.cols();
  }
  sample_.x.resize(nx_);
  sample_.u.resize(nu_);
  sample_.gain_norm.resize(static_cast<Eigen::Index>(steppers_.size()));
}

UavSim::~UavSim() = default;
UavSim::UavSim(UavSim&&) noexcept = default;
UavSim& UavSim::operator=(UavSim&&) noexcept = default;

const Sample& UavSim::step(std::int64_t k, const Sample* leader, bool adapt) {
  if (k != next_)
    throw std::invalid_argument("UAV " + id_ + ": step " + std::to_string(k) + " called, step " +
                                std::to_string(next_) + " expected");
  if (!lead_ && leader) {
    if (leader->step > k || leader->x.size() != nx_ || leader->u.size() != nu_)
      throw std::invalid_argument("UAV " + id_ + ": leader sample of step " +
                                  std::to_string(leader->step) + " with " +
                                  std::to_string(leader->x.size()) + " states does not fit step " +
                                  std::to_string(k) + " with " + std::to_string(nx_) + " states");
  }
  const double t = static_cast<double>(k) * dt_;
  sample_.step = k;
  sample_.t = t;
  Eigen::Index ox = 0, ou = 0;
  for (std::size_t c = 0; c < steppers_.size(); ++c) {
    const auto& s = steppers_[c];
    const double* xm = leader ? leader->x.data() + ox : nullptr;
    const double* um = leader ? leader->u.data() + ou : nullptr;
    sample_.gain_norm[static_cast<Eigen::Index>(c)] =
        lead_ || leader ? s->step(t, dt_, xm, um, sample_.x.data() + ox, sample_.u.data() + ou, adapt)
                        : s->hold(t, dt_, sample_.x.data() + ox, sample_.u.data() + ou);
    ox += channel_states_[c];
    ou += channel_inputs_[c];
  }
  if (!sample_.x.allFinite() || !sample_.u.allFinite())
    throw std::runtime_error("UAV " + id_ + ": state or input is no longer finite at t = " +
                             std::to_string(t) +
                             " s: the closed loop diverged (a smaller dt or adaptation gain S "
                             "may help)");
  ++next_;
  return sample_;
}

VectorXd UavSim::state() const {
  VectorXd x(nx_);
  Eigen::Index o = 0;
  for (const auto& s : steppers_) {
    const VectorXd xc = s->state();
    x.segment(o, xc.size()) = xc;
    o += xc.size();
  }
  return x;
}

MatrixXd UavSim::gains(std::size_t c) const { return steppers_.at(c)->gains(); }

void UavSim::reparent(const UavConfig& config) {
  if (lead_) throw std::invalid_argument("UAV " + id_ + ": the lead follows no one");
  UavSim next(config);
  if (next.lead_ || next.steppers_.size() != steppers_.size() || next.nx_ != nx_ || next.nu_ != nu_)
    throw std::invalid_argument("UAV " + id_ + ": a new leader's plan must keep the channels");
  for (std::size_t c = 0; c < steppers_.size(); ++c) next.steppers_[c]->carry_from(*steppers_[c]);
  steppers_ = std::move(next.steppers_);
}

}  // namespace wingman::core
