#include "wingman/core/linalg.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

// SLICOT's Fortran entry points (libslicot, gfortran ABI: every argument by reference, hidden
// character lengths appended as size_t, LOGICAL is a 4-byte int).
extern "C" {
void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo,
             const char* jobl, const char* sort, const int* n, const int* m, const int* p,
             const double* a, const int* lda, const double* b, const int* ldb, const double* q,
             const int* ldq, const double* r, const int* ldr, const double* l, const int* ldl,
             double* rcond, double* x, const int* ldx, double* alfar, double* alfai,
             double* beta, double* s, const int* lds, double* t, const int* ldt, double* u,
             const int* ldu, const double* tol, int* iwork, double* dwork, const int* ldwork,
             int* bwork, int* info, std::size_t, std::size_t, std::size_t, std::size_t,
             std::size_t, std::size_t);
void sb03md_(const char* dico, const char* job, const char* fact, const char* trana,
             const int* n, double* a, const int* lda, double* u, const int* ldu, double* c,
             const int* ldc, double* scale, double* sep, double* ferr, double* wr, double* wi,
             int* iwork, double* dwork, const int* ldwork, int* info, std::size_t, std::size_t,
             std::size_t, std::size_t);
}

namespace wingman::core {
namespace {

constexpr double kResidualTol = 1e-8;  // relative; SLICOT reaches ~1e-14 on our cases

std::string dims(const MatrixRef& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void require_square(const MatrixRef& M, const char* name) {
  require(M.rows() == M.cols() && M.rows() > 0,
          std::string(name) + " must be square and non-empty, got " + dims(M));
}

void require_finite(const MatrixRef& M, const char* name) {
  require(all_finite(M), std::string(name) + " has a non-finite entry");
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

}  // namespace

bool all_finite(const MatrixRef& M) { return M.allFinite(); }

bool is_symmetric(const MatrixRef& M, double tol) {
  if (M.rows() != M.cols()) return false;
  const double scale = std::max(M.norm(), 1e-300);
  return (M - M.transpose()).norm() <= tol * scale;
}

bool is_spd(const MatrixRef& M, double tol) {
  if (!is_symmetric(M, 1e-10) || !M.allFinite()) return false;
  const MatrixXd S = 0.5 * (M + M.transpose());
  Eigen::LLT<MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) return false;
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(S, Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff() > tol * std::max(1.0, es.eigenvalues().maxCoeff());
}

bool is_spsd(const MatrixRef& M, double tol) {
  if (!is_symmetric(M, 1e-10) || !M.allFinite()) return false;
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff() >= -tol * std::max(1.0, es.eigenvalues().cwiseAbs().maxCoeff());
}

Eigen::VectorXcd eigenvalues(const MatrixRef& A) {
  require_square(A, "A");
  Eigen::EigenSolver<MatrixXd> es(A, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("eigenvalue computation failed");
  return es.eigenvalues();
}

double spectral_abscissa(const MatrixRef& A) { return eigenvalues(A).real().maxCoeff(); }

bool is_hurwitz(const MatrixRef& A) { return spectral_abscissa(A) < 0.0; }

namespace {
bool pbh(const MatrixRef& A, const MatrixRef& B, double tol, bool unstable_only) {
  require_square(A, "A");
  require(B.rows() == A.rows(), "B must have as many rows as A");
  const Eigen::Index n = A.rows();
  const double scale = std::max({A.norm(), B.norm(), 1e-300});
  const Eigen::VectorXcd lambda = eigenvalues(A);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (unstable_only && lambda[i].real() < -tol * scale) continue;
    Eigen::MatrixXcd M(n, n + B.cols());
    M.leftCols(n) = lambda[i] * Eigen::MatrixXcd::Identity(n, n) - A.cast<std::complex<double>>();
    M.rightCols(B.cols()) = B.cast<std::complex<double>>();
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
    if (svd.singularValues()[n - 1] <= tol * scale) return false;
  }
  return true;
}
}  // namespace

bool is_controllable(const MatrixRef& A, const MatrixRef& B, double tol) {
  return pbh(A, B, tol, false);
}
bool is_stabilizable(const MatrixRef& A, const MatrixRef& B, double tol) {
  return pbh(A, B, tol, true);
}

double care_residual(const MatrixRef& A, const MatrixRef& B, const MatrixRef& Q,
                     const MatrixRef& R, const MatrixRef& X) {
  const MatrixXd AX = A.transpose() * X;
  const MatrixXd XBRBX = X * B * R.llt().solve(B.transpose() * X);
  const MatrixXd res = AX + AX.transpose() - XBRBX + Q;
  return res.norm() / std::max(2 * AX.norm() + XBRBX.norm() + Q.norm(), 1e-300);
}

double lyapunov_residual(const MatrixRef& A, const MatrixRef& Q, const MatrixRef& P) {
  const MatrixXd AP = A.transpose() * P;
  return (AP + AP.transpose() + Q).norm() / std::max(2 * AP.norm() + Q.norm(), 1e-300);
}

LqrResult lqr(const MatrixRef& A, const MatrixRef& B, const MatrixRef& Q, const MatrixRef& R) {
  require_square(A, "A");
  const int n = static_cast<int>(A.rows());
  require(B.rows() == n && B.cols() > 0, "B must be " + std::to_string(n) + "xp, got " + dims(B));
  const int m = static_cast<int>(B.cols());
  require(Q.rows() == n && Q.cols() == n,
          "LQ weight Q must be " + std::to_string(n) + "x" + std::to_string(n) + ", got " + dims(Q));
  require(R.rows() == m && R.cols() == m,
          "LQ weight R must be " + std::to_string(m) + "x" + std::to_string(m) + ", got " + dims(R));
  require_finite(A, "A");
  require_finite(B, "B");
  require_finite(Q, "LQ weight Q");
  require_finite(R, "LQ weight R");
  require(is_spsd(Q), "LQ weight Q must be symmetric positive semidefinite");
  require(is_spd(R), "LQ weight R must be symmetric positive definite");
  if (!is_stabilizable(A, B))
    throw std::runtime_error("(A, B) is not stabilizable: no LQ gain exists");

  const int two_n = 2 * n, ldst = 2 * n + m, p = n;
  MatrixXd a = A, b = B, q = 0.5 * (Q + Q.transpose()), r = 0.5 * (R + R.transpose());
  MatrixXd l = MatrixXd::Zero(n, m), x(n, n), s(ldst, ldst), t(ldst, two_n), u(two_n, two_n);
  VectorXd alfar(two_n), alfai(two_n), beta(two_n);
  const int ldwork = std::max({7 * (2 * n + 1) + 16, 16 * n, 2 * n + m, 3 * m}) * 4;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  std::vector<int> iwork(static_cast<std::size_t>(std::max({1, m, two_n})));
  std::vector<int> bwork(static_cast<std::size_t>(two_n));
  double rcond = 0, tol = 0;
  int info = 0;
  sb02od_("C", "B", "N", "U", "Z", "S", &n, &m, &p, a.data(), &n, b.data(), &n, q.data(), &n,
          r.data(), &m, l.data(), &n, &rcond, x.data(), &n, alfar.data(), alfai.data(),
          beta.data(), s.data(), &ldst, t.data(), &ldst, u.data(), &two_n, &tol, iwork.data(),
          dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1, 1);
  if (info != 0) {
    std::string why;
    switch (info) {
      case 1: why = "the extended Hamiltonian pencil is singular"; break;
      case 2: why = "the QZ algorithm failed"; break;
      case 3: why = "reordering of the generalized Schur form failed"; break;
      case 4: why = "reordering changed eigenvalues (ill-conditioned problem)"; break;
      case 5: why = "the Hamiltonian has eigenvalues on the imaginary axis ((A, B) not "
                    "stabilizable or (Q, A) not detectable)"; break;
      case 6: why = "the stable subspace is singular ((A, B) not stabilizable or (Q, A) not "
                    "detectable)"; break;
      default: why = "SB02OD error " + std::to_string(info); break;
    }
    throw std::runtime_error("Riccati equation (CARE) failed: " + why);
  }
  LqrResult res;
  res.X = 0.5 * (x + x.transpose());
  res.K = R.llt().solve(B.transpose() * res.X);
  const double resid = care_residual(A, B, Q, R, res.X);
  if (!(resid < kResidualTol))
    throw std::runtime_error("Riccati equation (CARE) solution inaccurate: relative residual " +
                             fmt(resid));
  if (!is_hurwitz(A - B * res.K))
    throw std::runtime_error("Riccati equation (CARE): closed loop A - BK is not Hurwitz");
  return res;
}

MatrixXd lyapunov(const MatrixRef& A, const MatrixRef& Q) {
  require_square(A, "A");
  const int n = static_cast<int>(A.rows());
  require(Q.rows() == n && Q.cols() == n,
          "Lyapunov Q must be " + std::to_string(n) + "x" + std::to_string(n) + ", got " + dims(Q));
  require_finite(A, "A");
  require_finite(Q, "Lyapunov Q");
  require(is_symmetric(Q), "Lyapunov Q must be symmetric");
  if (!is_hurwitz(A))
    throw std::runtime_error("Lyapunov equation: A is not Hurwitz (largest real part of an "
                             "eigenvalue " + fmt(spectral_abscissa(A)) + ")");
  MatrixXd a = A, u(n, n), c = -0.5 * (Q + Q.transpose());
  VectorXd wr(n), wi(n);
  const int ldwork = std::max(1, 2 * n * n + 8 * n) * 2;
  std::vector<double> dwork(static_cast<std::size_t>(ldwork));
  std::vector<int> iwork(static_cast<std::size_t>(n * n + 1));
  double scale = 1, sep = 0, ferr = 0;
  int info = 0;
  sb03md_("C", "X", "N", "N", &n, a.data(), &n, u.data(), &n, c.data(), &n, &scale, &sep, &ferr,
          wr.data(), wi.data(), iwork.data(), dwork.data(), &ldwork, &info, 1, 1, 1, 1);
  if (info != 0)
    throw std::runtime_error(info == n + 1
                                 ? "Lyapunov equation: A and -A' have (nearly) common "
                                   "eigenvalues; the solution is not unique"
                                 : "Lyapunov equation: the QR algorithm failed (SB03MD " +
                                       std::to_string(info) + ")");
  MatrixXd P = c / scale;
  P = 0.5 * (P + P.transpose());
  const double resid = lyapunov_residual(A, Q, P);
  if (!(resid < kResidualTol))
    throw std::runtime_error("Lyapunov equation solution inaccurate: relative residual " +
                             fmt(resid));
  return P;
}

}  // namespace wingman::core
