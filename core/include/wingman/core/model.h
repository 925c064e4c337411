// wingman/core/model.h: linearised channel models and the MRAC design (paper, Assumptions 1-2).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace wingman::core {

using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Largest channel sizes (fixed-capacity Eigen storage: no heap allocation per step).
inline constexpr int kMaxStates = 12;  ///< n per channel
inline constexpr int kMaxInputs = 6;   ///< p per channel
inline constexpr int kMaxBasis = 8;    ///< basis functions per disturbance signal

/// One decoupled channel of a UAV, x' = A x + B u + B d (paper eq. 6). Units are SI and radians;
/// `state_units` / `input_units` name them ("m/s", "rad", "rad/s", "1").
struct ChannelModel {
  std::string name;                       ///< e.g. "longitudinal"
  std::vector<std::string> states, state_units, inputs, input_units;
  MatrixXd A;  ///< n x n
  MatrixXd B;  ///< n x p

  Eigen::Index n() const { return A.rows(); }
  Eigen::Index p() const { return B.cols(); }
  /// Throws std::invalid_argument: sizes inconsistent with the names, n or p beyond kMax*,
  /// non-finite entries, B without full column rank.
  void validate() const;
};

/// The Silver Fox UAV of the paper, eq. (32)-(33): channels "longitudinal" (V alpha q theta;
/// delta_e delta_T) and "lateral" (beta p r; delta_a delta_r).
std::vector<ChannelModel> silver_fox();

/// The designer's choices for one follower channel.
struct DesignWeights {
  MatrixXd lq_Q;    ///< n x n symmetric PSD: LQ state weight behind k1* (Assumption 1)
  MatrixXd lq_R;    ///< p x p symmetric PD: LQ input weight
  MatrixXd lyap_Q;  ///< n x n symmetric PD: Q of Ae'P + P Ae = -Q
  MatrixXd S;       ///< p x p: the known S of Assumption 2 (adaptation gain)
  MatrixXd Be;      ///< n x p known Be = B k4*; empty: the follower's nominal B (k4* = I)
};

/// Ideal gains that satisfy the matching conditions (Assumption 1) for given plants:
///   Ae = A + B k1^T,  Bm = B k2,  Am = A + B k3^T,  Be = B k4,  Ms = k4 S.
/// Residuals are relative Frobenius norms ||lhs - rhs|| / max(||rhs||, 1).
struct Matching {
  MatrixXd k1;  ///< n x p
  MatrixXd k2;  ///< p x p
  MatrixXd k3;  ///< n x p
  MatrixXd k4;  ///< p x p
  MatrixXd Ms;  ///< p x p, k4 S (symmetric positive definite by Assumption 2)
  double residual_Ae = 0, residual_Bm = 0, residual_Am = 0, residual_Be = 0;
};

/// Least-squares solution of the matching conditions for follower plant (A, B), leader plant
/// (Am, Bm) and the designer's Ae, Be, S. Throws std::runtime_error naming the condition that
/// fails (residual above 1e-8: the difference is not in the range of B) or when Ms = k4 S is not
/// symmetric positive definite (Assumption 2); std::invalid_argument on size mismatches.
Matching solve_matching(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Am,
                        const MatrixXd& Bm, const MatrixXd& Ae, const MatrixXd& Be,
                        const MatrixXd& S);

/// The nominal design of one follower channel tracking its leader's channel.
struct ChannelDesign {
  Matching nominal;       ///< k1* (LQ: k1*^T = -R^-1 B'X), k2*, k3*, k4* on the nominal models
  MatrixXd Ae;            ///< n x n, A + B k1*^T (Hurwitz)
  MatrixXd Be;            ///< n x p
  MatrixXd S;             ///< p x p
  MatrixXd P;             ///< n x n, Ae'P + P Ae = -lyap_Q, symmetric positive definite
  MatrixXd G;             ///< p x n, -S' Be' P: the adaptive laws use g = G e
  Eigen::VectorXcd eig_Ae;
};

/// Design (Assumptions 1-2) from the nominal follower and leader models. Throws
/// std::invalid_argument for bad weights (naming them) and std::runtime_error when a matching
/// condition cannot hold, (A, B) is not stabilizable, or P is not positive definite.
ChannelDesign design_channel(const ChannelModel& follower, const ChannelModel& leader,
                             const DesignWeights& weights);

}  // namespace wingman::core
