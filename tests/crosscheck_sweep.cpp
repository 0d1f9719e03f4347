// The solver sweep (issue 11 section 4): every solver (ipopt and each NLopt algorithm) x every
// objective x signed and non-negative point masses on the paper's problem (sevenpoint, eq. 28
// at 51 samples, a time limit of 1 s per solve). A run may end any way but one: a status that exits 0
// (is_success) for a point the certificate does not certify, or no better than its start.
#include <cfw/certificate.hpp>
#include <cfw/error.hpp>
#include <cfw/optimization.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <numbers>

using namespace cfw;

namespace {

struct SolverChoice {
  const char* solver;
  const char* algorithm;  // NLopt's, or nullptr
};

}  // namespace

TEST_CASE("sweep: no solver x objective x nonnegative run exits 0 uncertified") {
  const PluginRegistry registry;
  const SolverChoice solvers[] = {{"ipopt", nullptr},     {"nlopt", "slsqp"},  {"nlopt", "mma"},
                                  {"nlopt", "ccsaq"},     {"nlopt", "cobyla"}, {"nlopt", "auglag"}};
  const char* objectives[] = {"rms", "torque", "harmonic", "max", "sum"};
  const auto started = std::chrono::steady_clock::now();
  int runs = 0, certified = 0, refused = 0;
  for (const bool nonnegative : {false, true})
    for (const char* objective : objectives)
      for (const SolverChoice& choice : solvers) {
        OptimizationRequest request;
        request.robot = default_robot();
        request.trajectory = cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, std::numbers::pi, 10}), 51);
        request.model = "sevenpoint";
        request.objective = objective;
        request.solver = choice.solver;
        if (nonnegative) request.model_options.emplace_back("nonnegative", "true");
        if (std::string(objective) == "sum")
          request.objective_options.emplace_back("terms", "rms:1,torque:0.01,harmonic:0.1,max:0.1");
        // COBYLA on the epigraph objectives (hundreds of rows) spends minutes inside one of its own
        // iterations, where the time limit (checked at evaluations) cannot stop it: left out.
        const bool epigraph = std::string(objective) == "max" || std::string(objective) == "sum";
        if (epigraph && choice.algorithm && std::string(choice.algorithm) == "cobyla") continue;
        if (choice.algorithm) request.solver_options.emplace_back("algorithm", choice.algorithm);
        request.time_limit = 1;
        const std::string run = fmt::format("{} {} nonnegative={}", objective,
                                            choice.algorithm ? fmt::format("nlopt {}", choice.algorithm) : "ipopt",
                                            nonnegative);
        CAPTURE(run);
        ++runs;
        try {
          const OptimizationResult result = optimize(registry, request);
          const SolverSummary& s = result.summary;
          MESSAGE(fmt::format("{}: {} (solver: {}), z {:.6g} from {:.6g}, gap {:.2g}, {:.2f} s", run,
                              to_string(s.status), to_string(result.solver_status), result.optimized_objective,
                              result.start.objective, result.certificate.gap, s.seconds));
          REQUIRE(result.certificate.terms_given);  // every in-tree objective offers a certificate
          if (is_success(s.status)) {
            CHECK(s.status == SolverStatus::converged);
            CHECK(result.certificate.certified());
            CHECK(result.optimized_objective < result.start.objective);
          }
          certified += result.certificate.certified();
        } catch (const OptionError& refusal) {  // a solver that cannot take the problem: exit 2
          MESSAGE(run << ": refused: " << refusal.what());
          ++refused;
        }
      }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  MESSAGE(fmt::format("{} runs, {} certified, {} refused, {:.1f} s", runs, certified, refused, seconds));
  CHECK(certified > 0);  // the sweep reaches certified optima, not only refusals and limits
}
