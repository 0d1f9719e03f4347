// Solver-independent certificate of a returned point: KKT residuals, and a lower bound on the
// optimum from a dual-feasible point built at it. Every cfw objective is convex (a weighted sum
// of norms, or of peaks of norms, of affine maps of the design: NOTES.md section 3), so a
// bound within the tolerance of the objective proves the point globally optimal.
#pragma once

#include <cfw/objective.hpp>
#include <cfw/problem.hpp>

#include <limits>
#include <string>

namespace cfw {

// Relative gap below which cfw calls an optimum certified.
inline constexpr double kCertifiedGap = 1e-6;

struct Certificate {
  bool available = false;  // the objective gave certificate_terms and the bound could be built
  std::string reason;      // why there is no bound, when not available
  double objective = 0;    // the objective's value at the point (the kernel's: tight auxiliaries)
  double lower_bound = -std::numeric_limits<double>::infinity();
  double gap = std::numeric_limits<double>::infinity();  // (objective - lower_bound) / max(1, |objective|)
  // KKT at the point, with multipliers fitted by non-negative least squares on the active set
  // (and the subgradient chosen at kinks):
  double stationarity = 0;          // |gradient + constraint terms|_inf / max(1, |gradient|_inf)
  double complementarity = 0;       // sum of multiplier x slack over the active constraints
  double primal_infeasibility = 0;  // largest bound or constraint violation
  double dual_residual = 0;         // |dual equality| after the correction, relative (round-off)
  Index active_constraints = 0;

  // The bound is within the tolerance and the point is feasible to the solvers' tolerance.
  bool certified() const { return available && gap <= kCertifiedGap && primal_infeasibility <= 1e-6; }
  std::string describe() const;  // one line in plain words
};

// x holds the problem's variables (model then auxiliary); the bound concerns the model part.
Certificate certify(const Problem& problem, const Objective& objective, const VectorRef& x);

}  // namespace cfw
