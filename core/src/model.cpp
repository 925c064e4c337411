#include "wingman/core/model.h"

#include <sstream>
#include <stdexcept>

#include "wingman/core/linalg.h"

namespace wingman::core {
namespace {

constexpr double kMatchTol = 1e-8;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

double rel(const MatrixXd& diff, const MatrixXd& ref) {
  return diff.norm() / std::max(ref.norm(), 1.0);
}

void require_size(const MatrixXd& M, Eigen::Index r, Eigen::Index c, const std::string& what) {
  if (M.rows() != r || M.cols() != c)
    throw std::invalid_argument(what + " must be " + std::to_string(r) + "x" + std::to_string(c) +
                                ", got " + std::to_string(M.rows()) + "x" +
                                std::to_string(M.cols()));
}

}  // namespace

void ChannelModel::validate() const {
  const std::string ch = "channel '" + name + "'";
  if (A.rows() == 0 || A.rows() != A.cols())
    throw std::invalid_argument(ch + ": A must be square and non-empty");
  if (A.rows() > kMaxStates)
    throw std::invalid_argument(ch + ": " + std::to_string(A.rows()) + " states; at most " +
                                std::to_string(kMaxStates) + " are supported");
  if (B.rows() != A.rows() || B.cols() == 0)
    throw std::invalid_argument(ch + ": B must have " + std::to_string(A.rows()) +
                                " rows and at least one column");
  if (B.cols() > kMaxInputs)
    throw std::invalid_argument(ch + ": " + std::to_string(B.cols()) + " inputs; at most " +
                                std::to_string(kMaxInputs) + " are supported");
  if (static_cast<Eigen::Index>(states.size()) != n() || state_units.size() != states.size())
    throw std::invalid_argument(ch + ": " + std::to_string(states.size()) +
                                " state names for " + std::to_string(n()) + " states");
  if (static_cast<Eigen::Index>(inputs.size()) != p() || input_units.size() != inputs.size())
    throw std::invalid_argument(ch + ": " + std::to_string(inputs.size()) +
                                " input names for " + std::to_string(p()) + " inputs");
  if (!A.allFinite() || !B.allFinite())
    throw std::invalid_argument(ch + ": A or B has a non-finite entry");
  Eigen::ColPivHouseholderQR<MatrixXd> qr(B);
  if (qr.rank() < p())
    throw std::invalid_argument(ch + ": B has rank " + std::to_string(qr.rank()) + " < " +
                                std::to_string(p()) + " inputs (inputs not independent)");
}

std::vector<ChannelModel> silver_fox() {
  ChannelModel lon;
  lon.name = "longitudinal";
  lon.states = {"V", "alpha", "q", "theta"};
  lon.state_units = {"m/s", "rad", "rad/s", "rad"};
  lon.inputs = {"delta_e", "delta_T"};
  lon.input_units = {"rad", "1"};
  lon.A.resize(4, 4);
  lon.A << -0.0785, 6.0293, -1.6485, -9.7783,  //
      -0.0489, -3.9919, -0.7386, 0.0326,       //
      -0.0003, -96.9781, -260.2504, 0,         //
      0, 0, 1, 0;
  lon.B.resize(4, 2);
  lon.B << -2.1657, 1.4976,  //
      -0.575, -0.0052,       //
      -95.5596, 0,           //
      0, 0;
  ChannelModel lat;
  lat.name = "lateral";
  lat.states = {"beta", "p", "r"};
  lat.state_units = {"rad", "rad/s", "rad/s"};
  lat.inputs = {"delta_a", "delta_r"};
  lat.input_units = {"rad", "rad"};
  lat.A.resize(3, 3);
  lat.A << -0.1798, 0.069, -0.9976,  //
      -22.4565, -8.213, 2.0046,      //
      15.0747, -0.6578, -0.7095;
  lat.B.resize(3, 2);
  lat.B << 0.0000, 0.0873,  //
      99.5144, 2.4034,      //
      -7.9397, -10.1124;
  return {lon, lat};
}

Matching solve_matching(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Am,
                        const MatrixXd& Bm, const MatrixXd& Ae, const MatrixXd& Be,
                        const MatrixXd& S) {
  const Eigen::Index n = A.rows(), p = B.cols();
  require_size(A, n, n, "A");
  require_size(B, n, p, "B");
  require_size(Am, n, n, "leader A");
  require_size(Bm, n, p, "leader B");
  require_size(Ae, n, n, "Ae");
  require_size(Be, n, p, "Be");
  require_size(S, p, p, "S");
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(B);
  if (qr.rank() < p) throw std::runtime_error("B does not have full column rank");
  Matching m;
  m.k1 = qr.solve(Ae - A).transpose();
  m.k2 = qr.solve(Bm);
  m.k3 = qr.solve(Am - A).transpose();
  m.k4 = qr.solve(Be);
  m.Ms = m.k4 * S;
  m.residual_Ae = rel(A + B * m.k1.transpose() - Ae, Ae);
  m.residual_Bm = rel(B * m.k2 - Bm, Bm);
  m.residual_Am = rel(A + B * m.k3.transpose() - Am, Am);
  m.residual_Be = rel(B * m.k4 - Be, Be);
  auto check = [](double r, const std::string& what) {
    if (!(r <= kMatchTol))
      throw std::runtime_error("matching condition " + what + " cannot hold: relative residual " +
                               fmt(r) + " (the difference is not in the range of B)");
  };
  check(m.residual_Ae, "Ae = A + B k1*^T");
  check(m.residual_Bm, "Bm = B k2*");
  check(m.residual_Am, "Am = A + B k3*^T");
  check(m.residual_Be, "Be = B k4*");
  if (!is_spd(m.Ms, 1e-12))
    throw std::runtime_error("Assumption 2 fails: Ms = k4* S is not symmetric positive definite");
  return m;
}

ChannelDesign design_channel(const ChannelModel& f, const ChannelModel& l,
                             const DesignWeights& w) {
  f.validate();
  l.validate();
  const Eigen::Index n = f.n(), p = f.p();
  if (l.n() != n || l.p() != p)
    throw std::invalid_argument("channel '" + f.name + "': the leader's channel is " +
                                std::to_string(l.n()) + "x" + std::to_string(l.p()) +
                                ", the follower's " + std::to_string(n) + "x" + std::to_string(p));
  require_size(w.lq_Q, n, n, "LQ weight Q");
  require_size(w.lq_R, p, p, "LQ weight R");
  require_size(w.lyap_Q, n, n, "Lyapunov Q");
  require_size(w.S, p, p, "S");
  if (!is_spd(w.lyap_Q))
    throw std::invalid_argument("Lyapunov Q must be symmetric positive definite");
  ChannelDesign d;
  const LqrResult lq = lqr(f.A, f.B, w.lq_Q, w.lq_R);
  d.Ae = f.A - f.B * lq.K;
  d.Be = w.Be.size() ? w.Be : f.B;
  require_size(d.Be, n, p, "Be");
  d.S = w.S;
  d.nominal = solve_matching(f.A, f.B, l.A, l.B, d.Ae, d.Be, d.S);
  d.P = lyapunov(d.Ae, w.lyap_Q);
  if (!is_spd(d.P)) throw std::runtime_error("P of Ae'P + P Ae = -Q is not positive definite");
  d.G = -d.S.transpose() * d.Be.transpose() * d.P;
  d.eig_Ae = eigenvalues(d.Ae);
  return d;
}

}  // namespace wingman::core
