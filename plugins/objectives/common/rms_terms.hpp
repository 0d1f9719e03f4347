// A weighted sum of RMS terms sqrt(y^T G_k y), y = [x; 1], each G_k a mean-square Gram matrix over
// the duty cycle accumulated once, so an evaluation costs O(variables^2) whatever the number of
// samples (rms, torque). Header-only: each plugin is its own shared object.
#pragma once

#include "reaction_terms.hpp"

#include <cfw/objective.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <vector>

namespace cfw::objectives {

// z = sum_k w_k sqrt(y^T G_k y) over the model variables, with exact gradient and Hessian, and
// itself as its certificate form (sqrt(y^T G y) = |R y|, R = Lambda^(1/2) V^T from G = V Lambda V^T).
class RmsTerms {
 public:
  void set(const ReactionModel& reactions, const std::vector<ReactionTerm>& terms) {
    variables_ = reactions.variable_count();
    const Index size = variables_ + 1;
    std::vector<Matrix> grams;
    weights_.resize(static_cast<Index>(terms.size()));
    for (std::size_t k = 0; k < terms.size(); ++k) {
      grams.push_back(reactions.mean_square_gram(terms[k].joint, terms[k].rows));
      weights_[static_cast<Index>(k)] = terms[k].weight;
    }
    stacked_.resize(static_cast<Index>(grams.size()) * size, size);
    for (std::size_t k = 0; k < grams.size(); ++k) stacked_.middleRows(static_cast<Index>(k) * size, size) = grams[k];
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
