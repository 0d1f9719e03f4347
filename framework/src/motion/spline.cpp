// Velocities and accelerations of sampled positions: interpolating and smoothing cubic splines.
#include <cfw/error.hpp>
#include <cfw/spline.hpp>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace cfw {

namespace {

// First derivatives at the knots of the cubic spline with values q and second derivatives M there.
Matrix spline_velocities(const Vector& h, const Matrix& q, const Matrix& M) {
  const Index N = q.rows();
  Matrix qd(N, q.cols());
  for (Index i = 0; i < N - 1; ++i)
    qd.row(i) = (q.row(i + 1) - q.row(i)) / h[i] - h[i] * (2 * M.row(i) + M.row(i + 1)) / 6;
  qd.row(N - 1) = (q.row(N - 1) - q.row(N - 2)) / h[N - 2] + h[N - 2] * (M.row(N - 2) + 2 * M.row(N - 1)) / 6;
  return qd;
}

}  // namespace

void differentiate_by_spline(const Vector& time, const Matrix& q, Matrix& qd, Matrix& qdd) {
  const Index N = time.size();
  if (N < 4) throw InputError(fmt::format("spline differentiation needs at least 4 samples, got {}", N));
  const Vector h = time.tail(N - 1) - time.head(N - 1);
  // Second derivatives M at the samples: continuity of the first derivative at interior knots
  // and not-a-knot ends (third derivative continuous at the second and second-last knots).
  std::vector<Eigen::Triplet<double>> entries;
  entries.emplace_back(0, 0, h[1]);
  entries.emplace_back(0, 1, -(h[0] + h[1]));
  entries.emplace_back(0, 2, h[0]);
  for (Index i = 1; i < N - 1; ++i) {
    entries.emplace_back(i, i - 1, h[i - 1]);
    entries.emplace_back(i, i, 2 * (h[i - 1] + h[i]));
    entries.emplace_back(i, i + 1, h[i]);
  }
  entries.emplace_back(N - 1, N - 3, h[N - 2]);
  entries.emplace_back(N - 1, N - 2, -(h[N - 3] + h[N - 2]));
  entries.emplace_back(N - 1, N - 1, h[N - 3]);
  Eigen::SparseMatrix<double> system(N, N);
  system.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(system);
  if (lu.info() != Eigen::Success) throw InputError("spline differentiation: singular system (repeated times?)");

  Matrix rhs = Matrix::Zero(N, q.cols());
  for (Index i = 1; i < N - 1; ++i)
    rhs.row(i) = 6 * ((q.row(i + 1) - q.row(i)) / h[i] - (q.row(i) - q.row(i - 1)) / h[i - 1]);
  qdd = lu.solve(rhs);
  qd = spline_velocities(h, q, qdd);
}

void smooth_by_spline(const Vector& time, const Matrix& q, const Vector& noise, Matrix& smoothed, Matrix& qd,
                      Matrix& qdd) {
  const Index N = time.size();
  if (noise.size() != q.cols())
    throw InputError(fmt::format("smoothing: {} noise values for {} joints", noise.size(), q.cols()));
  // Joints without noise are interpolated, exactly as differentiate_by_spline does.
  differentiate_by_spline(time, q, qd, qdd);
  smoothed = q;
  if ((noise.array() == 0).all()) return;
  const Vector h = time.tail(N - 1) - time.head(N - 1);
  // In Green & Silverman's notation, with gamma the second derivatives at the N-2 inner knots:
  // Q^T g are g's jumps of slope at the inner knots, and integral g''^2 = gamma^T R gamma.
  std::vector<Eigen::Triplet<double>> q_entries, r_entries;
  for (Index i = 1; i < N - 1; ++i) {
    q_entries.emplace_back(i - 1, i - 1, 1 / h[i - 1]);
    q_entries.emplace_back(i, i - 1, -1 / h[i - 1] - 1 / h[i]);
    q_entries.emplace_back(i + 1, i - 1, 1 / h[i]);
    r_entries.emplace_back(i - 1, i - 1, (h[i - 1] + h[i]) / 3);
    if (i < N - 2) {
      r_entries.emplace_back(i - 1, i, h[i] / 6);
      r_entries.emplace_back(i, i - 1, h[i] / 6);
    }
  }
  Eigen::SparseMatrix<double> Q(N, N - 2), R(N - 2, N - 2);
  Q.setFromTriplets(q_entries.begin(), q_entries.end());
  R.setFromTriplets(r_entries.begin(), r_entries.end());
  const Eigen::SparseMatrix<double> QtQ = Q.transpose() * Q;
  // R + lambda Q^T Q is symmetric positive definite and pentadiagonal: one pattern for every lambda.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  ldlt.analyzePattern(R + QtQ);

  for (Index j = 0; j < q.cols(); ++j) {
    if (noise[j] == 0) continue;
    if (!(noise[j] > 0) || !std::isfinite(noise[j]))
      throw InputError(fmt::format("smoothing: noise of joint {} must be finite and non-negative, got {}", j + 1,
                                   noise[j]));
    const Vector y = q.col(j);
    const double target = N * noise[j] * noise[j];  // sum of squared residuals: RMS residual = noise
    // The least-squares line, the limit lambda -> infinity: taken when it already fits within the noise.
    const double t_mean = time.mean(), y_mean = y.mean();
    const Vector dt = time.array() - t_mean;
    const double slope = dt.dot(y) / dt.squaredNorm();
    const Vector line = (y_mean + slope * dt.array()).matrix();
    if ((y - line).squaredNorm() <= target) {
      smoothed.col(j) = line;
      qd.col(j).setConstant(slope);
      qdd.col(j).setZero();
      continue;
    }
    // Minimising sum (y - g)^2 + lambda integral g''^2 gives (R + lambda Q^T Q) gamma = Q^T y and
    // g = y - lambda Q gamma; the residual grows with lambda (s^3) from 0, so bisect log lambda.
    Vector gamma, g;
    const auto residual = [&](double lambda) {
      ldlt.factorize(R + lambda * QtQ);
      if (ldlt.info() != Eigen::Success) throw InputError("smoothing spline: singular system (repeated times?)");
      gamma = ldlt.solve(Q.transpose() * y);
      g = y - lambda * (Q * gamma);
      return (y - g).squaredNorm();
    };
    // A start near the sample spacing: the spline's smoothing width is about (lambda * spacing)^(1/4).
    const double spacing = (time[N - 1] - time[0]) / (N - 1);
    double low = std::pow(spacing, 3), high = low;
    // 60 decades of lambda either way (15 of width) reach far below the spacing and beyond any duration.
    for (int k = 0; k < 60 && residual(low) > target; ++k) low /= 10;
    for (int k = 0; k < 60 && residual(high) < target; ++k) high *= 10;
    while (high > low * (1 + 1e-9)) {
      const double middle = std::sqrt(low * high);
      if (residual(middle) < target)
        low = middle;
      else
        high = middle;
    }
    residual(std::sqrt(low * high));
    Matrix M = Matrix::Zero(N, 1);
    M.col(0).segment(1, N - 2) = gamma;
    smoothed.col(j) = g;
    qd.col(j) = spline_velocities(h, g, M);
    qdd.col(j) = M;
  }
}

}  // namespace cfw
