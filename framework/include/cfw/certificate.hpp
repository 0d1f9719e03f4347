// Solver-independent certificate of a returned point: KKT residuals, and a lower bound on the
// optimum from a dual-feasible point built at it. Every cfw objective is convex (a weighted sum
// of norms, or of peaks of norms, of affine maps of the design: docs/conventions.md), so a
// bound within the tolerance of the objective proves the point globally optimal.
#pragma once

#include <cfw/objective.hpp>
#include <cfw/problem.hpp>

#include <limits>
#include <string>

namespace cfw {

// Relative gap below which cfw calls an optimum certified.
inline constexpr double kCertifiedGap = 1e-6;
// How far (relative to max(1, |f|)) the minorant may differ from the objective at the point it
// was given for: round-off, well below kCertifiedGap. Also the most negative gap certified(): a
// point within the solvers' feasibility tolerance can sit that little below the optimum.
inline constexpr double kContractTolerance = 1e-8;

struct Certificate {
  bool available = false;  // the objective gave certificate_terms and the bound could be built
  bool terms_given = false;  // the objective gave certificate_terms (it promises a certificate)
  std::string reason;      // why there is no bound, when not available
  double objective = 0;    // the objective's value at the point (the kernel's: tight auxiliaries)
  double minorant = 0;     // the certificate terms' value at the point (equal to objective: the contract)
  double minorant_tolerance = 0;  // contract_tolerance at the point
  double lower_bound = -std::numeric_limits<double>::infinity();
  double gap = std::numeric_limits<double>::infinity();  // (objective - lower_bound) / max(1, |objective|)
  // KKT at the point, with multipliers fitted by non-negative least squares on the active set
  // (and the subgradient chosen at kinks):
  double stationarity = 0;          // |gradient + constraint terms|_inf / max(1, |gradient|_inf)
  double complementarity = 0;       // sum of multiplier x slack over the active constraints
  double primal_infeasibility = 0;  // largest bound or constraint violation
  double dual_residual = 0;         // |dual equality| after the correction, relative (round-off)
  Index active_constraints = 0;

  // The bound is within the tolerance and the point is feasible to the solvers' tolerance. A
  // negative gap (a bound above the objective) beyond round-off certifies nothing: the point lies
  // outside the feasible set, or (beyond kCertifiedGap at a feasible point) the certificate is
  // broken (check_certificate_contract).
  bool certified() const {
    return available && gap >= -kContractTolerance && gap <= kCertifiedGap && primal_infeasibility <= 1e-6;
  }
  std::string describe() const;  // one line in plain words
};

// Above this many model variables, a composed objective (ComposedObjective) is certified over the
// inertial parameters (its blocks never composed with the map: they would be dense in the
// variables), with the remainders of the dual equality on the bounds' multipliers and without the
// least-norm correction and polishing that smaller problems get (certificate.cpp).
inline constexpr Index kLargeCertificate = 2000;

// x holds the problem's variables (model then auxiliary); the bound concerns the model part.
Certificate certify(const Problem& problem, const Objective& objective, const VectorRef& x);

// sum_k weight_k max_j |blocks_kj [x; 1]|: the value of certificate terms at model variables x.
double minorant_value(const std::vector<NormTerm>& terms, const VectorRef& model_x);

// How far the minorant may differ from the objective at model_x for round-off alone:
// kContractTolerance relative to max(1, |f|), plus, per term, what evaluating a norm of a
// cancelling affine map costs (1e-12 of its squared scale max_j |B_j|_F^2 |[x; 1]|^2, taken
// through the square root): an objective evaluated from Gram matrices loses digits where the
// norm is small against its parts (torque near its optimum).
double contract_tolerance(const std::vector<NormTerm>& terms, const VectorRef& model_x, double objective);

// The contract of Objective::certificate_terms, checked at the certificate's point: the minorant
// equals the objective there (within contract_tolerance), and a bound never exceeds the objective
// of a point feasible to Problem::kFeasible by more than kCertifiedGap (what that infeasibility
// can explain is far less). Throws PluginError naming `objective_plugin` (a plugin_label).
void check_certificate_contract(const Certificate& certificate, const std::string& objective_plugin);

}  // namespace cfw
