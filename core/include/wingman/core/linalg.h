// wingman/core/linalg.h: the control numerics the design needs.
//
// Continuous algebraic Riccati and Lyapunov equations are solved with SLICOT (SB02OD, SB03MD:
// the Fortran reference that MATLAB's and python-control's solvers build on); every result is
// checked by its residual before it is returned. Error policy: invalid arguments (sizes,
// non-finite entries, Q or R not symmetric (semi)definite) throw std::invalid_argument; a
// numerical failure throws std::runtime_error naming the cause.
#pragma once

#include <Eigen/Dense>
#include <complex>

namespace wingman::core {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using MatrixRef = Eigen::Ref<const Eigen::MatrixXd>;

/// Result of the continuous-time LQ design: minimise int x'Qx + u'Ru with u = -K x.
struct LqrResult {
  MatrixXd K;  ///< p x n optimal gain (u = -K x)
  MatrixXd X;  ///< n x n stabilizing solution of the CARE, symmetric positive semidefinite
};

/// Solves A'X + XA - XBR^-1B'X + Q = 0 (SLICOT SB02OD, generalized Schur method) and returns
/// K = R^-1 B'X. A: n x n, B: n x p, Q: n x n symmetric PSD, R: p x p symmetric PD.
/// Throws std::invalid_argument on bad sizes or weights, std::runtime_error when (A, B) is not
/// stabilizable, the Hamiltonian has eigenvalues on the imaginary axis, or the residual is large.
LqrResult lqr(const MatrixRef& A, const MatrixRef& B, const MatrixRef& Q, const MatrixRef& R);

/// Solves A'P + PA = -Q (SLICOT SB03MD, Bartels-Stewart) for P. A: n x n Hurwitz, Q symmetric.
/// Throws std::invalid_argument on bad sizes, std::runtime_error when A is not Hurwitz (no
/// unique positive solution) or the residual is large.
MatrixXd lyapunov(const MatrixRef& A, const MatrixRef& Q);

/// Relative residual ||A'X + XA - XBR^-1B'X + Q||_F / (||A'X||_F + ||XBR^-1B'X||_F + ||Q||_F).
double care_residual(const MatrixRef& A, const MatrixRef& B, const MatrixRef& Q,
                     const MatrixRef& R, const MatrixRef& X);

/// Relative residual ||A'P + PA + Q||_F / (2 ||A'P||_F + ||Q||_F).
double lyapunov_residual(const MatrixRef& A, const MatrixRef& Q, const MatrixRef& P);

/// Eigenvalues of a square matrix.
Eigen::VectorXcd eigenvalues(const MatrixRef& A);

/// Largest real part of the eigenvalues; A is Hurwitz when this is < 0.
double spectral_abscissa(const MatrixRef& A);
bool is_hurwitz(const MatrixRef& A);

/// PBH test: rank [A - lambda I, B] = n for every eigenvalue lambda of A (all of them for
/// controllability; those with Re(lambda) >= 0 for stabilizability). Scale-aware: the smallest
/// singular value is compared with `tol` times ||[A B]||.
bool is_controllable(const MatrixRef& A, const MatrixRef& B, double tol = 1e-9);
bool is_stabilizable(const MatrixRef& A, const MatrixRef& B, double tol = 1e-9);

/// Symmetric (within `tol` relative) and positive definite (Cholesky succeeds and the smallest
/// eigenvalue exceeds `tol` times the largest).
bool is_symmetric(const MatrixRef& M, double tol = 1e-10);
bool is_spd(const MatrixRef& M, double tol = 1e-12);
bool is_spsd(const MatrixRef& M, double tol = 1e-12);

/// Every entry finite.
bool all_finite(const MatrixRef& M);

}  // namespace wingman::core
