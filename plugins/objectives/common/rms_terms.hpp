// What the objective plugins share: option weights (one value, or one per joint / harmonic), and
// a weighted sum of RMS terms sqrt(y^T G_k y), y = [x; 1], each G_k a mean-square Gram matrix over
// the duty cycle accumulated once, so an evaluation costs O(variables^2) whatever the number of
// samples. Header-only: each plugin is its own shared object.
#pragma once

#include <cfw/error.hpp>
#include <cfw/objective.hpp>
#include <cfw/options.hpp>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace cfw::objectives {

// The range of every weight option (checked by Options::parse): relative weights need no more,
// and a larger one can make the weighted sum overflow to inf.
inline const OptionRange kWeightRange = at_least(0, 1e6);

// A per-joint weight option (force_weight, moment_weight), `what` naming the quantity it weighs.
inline OptionSpec weight_option(const char* name, const std::string& what) {
  return {name, OptionType::real_list, "0.5", "weight of each joint's " + what + ": one value or one per joint", {},
          kWeightRange};
}

// The `moment` option of an objective that measures moments, with its help text, and its value.
inline OptionSpec moment_option(const std::string& help) {
  return {"moment", OptionType::choice, "full", help, {"full", "constraint"}, {}};
}
inline MomentMode moment_mode(const Options& options) {
  return options.text("moment") == "constraint" ? MomentMode::constraint : MomentMode::full;
}

// rms's options, which rms_direct shares (both evaluations of one request read the same values).
inline std::vector<OptionSpec> rms_options() {
  return {weight_option("force_weight", "RMS force"), weight_option("moment_weight", "RMS moment"),
          moment_option("full: |n| with the drive torque (the paper); constraint: the part the bearings carry")};
}

// One value for every item, or one per item (`what`: "joint", "harmonic").
inline Vector spread_weights(const std::vector<double>& values, const std::string& owner, const char* name, Index count,
                             const char* what = "joint") {
  if (static_cast<Index>(values.size()) != 1 && static_cast<Index>(values.size()) != count)
    throw OptionError(
        fmt::format("{}: {} has {} values; give one, or one per {} ({})", owner, name, values.size(), what, count));
  return values.size() == 1 ? Vector::Constant(count, values[0]) : Vector(Eigen::Map<const Vector>(values.data(), count));
}

// z = sum_k w_k sqrt(y^T G_k y) over the model variables, with exact gradient and Hessian, and
// itself as its certificate form (sqrt(y^T G y) = |R y|, R = Lambda^(1/2) V^T from G = V Lambda V^T).
class RmsTerms {
 public:
  void set(const std::vector<Matrix>& grams, const std::vector<double>& weights, Index variables) {
    variables_ = variables;
    const Index size = variables_ + 1;
    stacked_.resize(static_cast<Index>(grams.size()) * size, size);
    for (std::size_t k = 0; k < grams.size(); ++k) stacked_.middleRows(static_cast<Index>(k) * size, size) = grams[k];
    weights_ = Eigen::Map<const Vector>(weights.data(), static_cast<Index>(weights.size()));
    // A joint's reactions do not depend on the links before it: over phi its Gram's leading rows
    // and columns are exactly zero, and products() skips them (2.4x fewer flops on a 6-link arm).
    begins_.clear();
    for (const Matrix& gram : grams) {
      Index begin = 0;
      while (begin < variables_ && (gram.row(begin).array() == 0).all()) ++begin;
      begins_.push_back(begin);
    }
    roots_.clear();
    for (const Matrix& gram : grams) {  // G is only semidefinite: flat directions have zero eigenvalues
      const Eigen::SelfAdjointEigenSolver<Matrix> eigen(gram);
      roots_.push_back(eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eigen.eigenvectors().transpose());
    }
  }

  double value(const VectorRef& x) const { return weights_.dot(term_values(products(x), x)); }

  Vector gradient(const VectorRef& x) const {
    const Vector gy = products(x);
    const Vector rms = term_values(gy, x);
    const Index size = variables_ + 1;
    Vector g = Vector::Zero(x.size());
    for (Index k = 0; k < weights_.size(); ++k)
      if (rms[k] > 0) g.head(variables_) += weights_[k] / rms[k] * gy.segment(k * size, variables_);
    return g;
  }

  // d^2 sqrt(q)/dx^2 = G_xx / sqrt(q) - (G y)_x (G y)_x^T / q^(3/2), with q = y^T G y.
  Matrix hessian(const VectorRef& x) const {
    const Vector gy = products(x);
    const Vector rms = term_values(gy, x);
    const Index size = variables_ + 1;
    Matrix h = Matrix::Zero(x.size(), x.size());
    auto top = h.topLeftCorner(variables_, variables_);
    for (Index k = 0; k < weights_.size(); ++k) {
      if (!(rms[k] > 0)) continue;
      const auto v = gy.segment(k * size, variables_);
      top += weights_[k] / rms[k] * stacked_.block(k * size, 0, variables_, variables_);
      top.noalias() -= (weights_[k] / (rms[k] * rms[k] * rms[k])) * v * v.transpose();
    }
    return h;
  }

  std::vector<NormTerm> certificate_terms() const {
    std::vector<NormTerm> terms;
    for (std::size_t k = 0; k < roots_.size(); ++k) terms.push_back({weights_[static_cast<Index>(k)], {roots_[k]}});
    return terms;
  }

 private:
  // G_k y for every term, stacked; the rows before a term's begin are zero.
  Vector products(const VectorRef& x) const {
    const Index size = variables_ + 1;
    Vector y(size);
    y << x.head(variables_), 1.0;
    Vector gy = Vector::Zero(stacked_.rows());
    for (Index k = 0; k < weights_.size(); ++k) {
      const Index begin = begins_[static_cast<std::size_t>(k)], rest = size - begin;
      gy.segment(k * size + begin, rest).noalias() = stacked_.block(k * size + begin, begin, rest, rest) * y.tail(rest);
    }
    return gy;
  }

  Vector term_values(const Vector& gy, const VectorRef& x) const {
    const Index size = variables_ + 1;
    Vector rms(weights_.size());
    for (Index k = 0; k < weights_.size(); ++k) {
      const double square = x.head(variables_).dot(gy.segment(k * size, variables_)) + gy[k * size + variables_];
      rms[k] = std::sqrt(std::max(square, 0.0));
    }
    return rms;
  }

  Index variables_ = 0;
  Matrix stacked_;             // the terms' Gram matrices, one (variables+1)^2 block each
  std::vector<Index> begins_;  // per term: its Gram's leading zero rows and columns
  std::vector<Matrix> roots_;  // R_k with R_k^T R_k = G_k
  Vector weights_;
};

}  // namespace cfw::objectives
