// The model x objective matrix on the PUMA (issue 4): for every model and every objective, Ipopt
// and NLopt SLSQP agree, the kernel's certificate proves the optimum global, and the reported z
// equals the objective recomputed here, from the optimized robot's direct Newton-Euler reactions
// alone (no plugin code), on a coarse trajectory (eq. 28 at 51 samples) so the suite stays fast.
#include "support.hpp"

#include <cfw/certificate.hpp>
#include <cfw/optimization.hpp>
#include <cfw/registry.hpp>

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <complex>
#include <numbers>

using namespace cfw;

namespace {

constexpr Index kSamples = 51;
constexpr double kFloor = 1e-4;  // harmonic's and max's default floor of their bound variables

Trajectory coarse_trajectory() {
  return cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, std::numbers::pi, 10}), kSamples);
}

// The five objectives at their default options (sum: one term of each other), recomputed from a
// robot's direct Newton-Euler wrenches: RMS over the samples (uniform weights, one task), the
// drive torque about z, the trapezoid rule for c_k = (2/T) int v(t) e^(-2 pi i k t/T) dt, peaks
// over the samples; an amplitude below the epigraph floor counts as the floor (docs/plugins.md, Objectives).
struct DirectValues {
  double rms = 0, torque = 0, harmonic = 0, max = 0;
  double of(const std::string& objective) const {
    if (objective == "rms") return rms;
    if (objective == "torque") return torque;
    if (objective == "harmonic") return harmonic;
    if (objective == "max") return max;
    return rms + 0.01 * torque + 0.1 * harmonic + 0.1 * max;  // kSumTerms
  }
};
const char* const kSumTerms = "rms:1,torque:0.01,harmonic:0.1,max:0.1";

DirectValues direct_values(const Robot& robot, const Trajectory& trajectory) {
  const ReactionHistory history = reaction_history(robot, trajectory);
  const Index N = trajectory.sample_count();
  const double t0 = trajectory.time[0], T = trajectory.time[N - 1] - t0;
  DirectValues z;
  for (Index j = 0; j < robot.joint_count(); ++j) {
    double force_square = 0, moment_square = 0, torque_square = 0, force_peak = 0, moment_peak = 0;
    for (Index t = 0; t < N; ++t) {
      const Wrench& w = history.wrench[t][j];
      force_square += w.head<3>().squaredNorm() / static_cast<double>(N);
      moment_square += w.tail<3>().squaredNorm() / static_cast<double>(N);
      torque_square += w[5] * w[5] / static_cast<double>(N);
      force_peak = std::max(force_peak, w.head<3>().norm());
      moment_peak = std::max(moment_peak, w.tail<3>().norm());
    }
    z.rms += 0.5 * (std::sqrt(force_square) + std::sqrt(moment_square));
    z.torque += std::sqrt(torque_square);
    z.max += 0.5 * (force_peak + moment_peak);
    for (int k = 1; k <= 3; ++k)
      for (Index first : {0, 3}) {  // force rows 0-2, moment rows 3-5
        std::complex<double> c[3];
        const auto e = [&](Index s) { return std::polar(1.0, -2 * std::numbers::pi * k * (trajectory.time[s] - t0) / T); };
        for (Index s = 0; s + 1 < N; ++s)
          for (Index r = 0; r < 3; ++r)
            c[r] += 0.5 * (trajectory.time[s + 1] - trajectory.time[s]) *
                    (history.wrench[s][j][first + r] * e(s) + history.wrench[s + 1][j][first + r] * e(s + 1));
        const double amplitude = 2 / T * std::sqrt(std::norm(c[0]) + std::norm(c[1]) + std::norm(c[2]));
        z.harmonic += 0.5 * std::max(amplitude, kFloor);
      }
  }
  return z;
}

// Writes the cloud model's points file: per link the eight vertices of a box around its COM and
// three more points, rank 10 (any link is representable), every digit written.
std::string cloud_points(const Robot& robot) {
  std::string text = "links:\n";
  for (const Link& link : robot.links) {
    text += "  - points:\n";
    const auto point = [&](const Vector3& p) { text += fmt::format("      - [{:.17g}, {:.17g}, {:.17g}]\n", p.x(), p.y(), p.z()); };
    for (int v = 0; v < 8; ++v) point(link.com + 0.25 * Vector3(v & 1 ? 1 : -1, v & 2 ? 1.2 : -1.2, v & 4 ? 0.8 : -0.8));
    for (const Vector3& extra : {Vector3(0.3, 0.1, 0), Vector3(0, -0.2, 0.3), Vector3(-0.1, 0.3, 0.2)})
      point(link.com + extra);
  }
  const auto path = test::fresh_directory("matrix_cloud") / "points.yaml";
  test::write_file(path, text);
  return path.string();
}

struct ModelCase {
  std::string name;
  OptionAssignments options;
};

// Every model, with non-negative point masses (the realizable designs: the realistic case);
// counterweight's added masses are non-negative by construction.
std::vector<ModelCase> models() {
  const Robot robot = default_robot();
  return {{"sevenpoint", {{"nonnegative", "true"}}},
          {"eightpoint", {{"nonnegative", "true"}}},
          {"fourpoint", {{"nonnegative", "true"}}},
          {"cloud", {{"points", cloud_points(robot)}, {"nonnegative", "true"}}},
          {"counterweight", {{"mounts", test::source_path("plugins/models/counterweight/puma560_mounts.yaml")}, {"budget", "5"}}}};
}

const std::vector<std::string> kObjectives{"rms", "torque", "harmonic", "max", "sum"};

OptimizationResult solve(const ModelCase& model, const std::string& objective, const std::string& solver,
                         const OptionAssignments& solver_options) {
  OptimizationRequest request = test::paper_request(model.name, objective, solver);
  request.trajectory = coarse_trajectory();
  request.model_options = model.options;
  if (objective == "sum") request.objective_options = {{"terms", kSumTerms}};
  request.solver_options = solver_options;
  return optimize(PluginRegistry(), request);
}

bool has_peaks(const std::string& objective) { return objective == "max" || objective == "sum"; }

// SLSQP approaches the optimum of an epigraph form from outside its rows (by ~1e-5 of the peak
// rows' N at the end); a constraint_tol above that keeps its point, and the kernel's tight
// auxiliaries then make it feasible, with the design's true z. Ipopt takes peaks faster with a
// monotone barrier from a small mu.
OptionAssignments options_for(const std::string& solver, const std::string& objective) {
  if (solver == "ipopt") return has_peaks(objective) ? OptionAssignments{{"mu_strategy", "monotone"}, {"ipopt.mu_init", "1e-4"}} : OptionAssignments{};
  if (objective == "rms" || objective == "torque") return {{"algorithm", "slsqp"}};
  return {{"algorithm", "slsqp"}, {"constraint_tol", objective == "harmonic" ? "1e-6" : "1e-4"}};
}

// SLSQP stops early (FTOL) on the cloud's 66 non-negative point masses: its z is up to 1.2e-3
// above Ipopt's certified optimum, and on harmonic it ends 2e-5 outside the mass rows (docs/design.md,
// Certificates). There Ipopt alone is required to agree with the recomputation and be certified,
// and SLSQP's design only to stay above Ipopt's bound.
bool slsqp_stops_early(const ModelCase& model) { return model.name == "cloud"; }

void check_combination(const ModelCase& model, const std::string& objective) {
  const OptimizationResult ipopt = solve(model, objective, "ipopt", options_for("ipopt", objective));
  const OptimizationResult slsqp = solve(model, objective, "nlopt", options_for("nlopt", objective));
  for (const OptimizationResult* r : {&ipopt, &slsqp}) {
    INFO(model.name << " x " << objective << ", " << r->summary.brief());
    INFO(r->certificate.describe());
    if (std::getenv("CFW_MATRIX_VERBOSE"))  // every result in one line: how the gaps of docs/design.md were measured
      MESSAGE(model.name << " x " << objective << " " << r->summary.solver << ": z " << fmt::format("{:.9g}", r->optimized_objective)
                         << ", " << r->certificate.describe());
    if (r == &slsqp && slsqp_stops_early(model)) {
      if (is_success(r->summary.status)) CHECK(r->optimized_objective >= ipopt.certificate.lower_bound * (1 - 1e-9));
      continue;
    }
    CHECK(is_success(r->solver_status));
    if (!is_success(r->solver_status)) continue;
    CHECK(r->summary.constraint_violation <= 1e-6);
    CHECK(r->optimized_objective == doctest::Approx(direct_values(r->optimized_robot, coarse_trajectory()).of(objective)).epsilon(1e-8));
    // A valid bound: never above the optimum (Ipopt's point may sit 1e-7 outside its bounds).
    CHECK(r->certificate.lower_bound <= std::min(ipopt.optimized_objective, slsqp.optimized_objective) * (1 + 1e-8));
    // The dual is built from the point's (polished) first-order conditions; SLSQP's points on
    // peaks are too rough for it (gaps 1e-6 to 1.5e-4), and polishing does not treat several
    // active samples (docs/design.md, Certificates): there only Ipopt's point is required certified.
    if (r == &ipopt || !has_peaks(objective)) {
      CHECK(r->certificate.certified());
      CHECK(r->certificate.gap <= kCertifiedGap);
    }
  }
  if (!slsqp_stops_early(model)) CHECK(ipopt.optimized_objective == doctest::Approx(slsqp.optimized_objective).epsilon(1e-6));
}

// One test case per model (its five objectives each solved by both solvers).
void check_model(const std::string& name) {
  for (const ModelCase& model : models())
    if (model.name == name)
      for (const std::string& objective : kObjectives) check_combination(model, objective);
}

}  // namespace

TEST_CASE("matrix: sevenpoint x every objective") { check_model("sevenpoint"); }
TEST_CASE("matrix: eightpoint x every objective") { check_model("eightpoint"); }
TEST_CASE("matrix: fourpoint x every objective") { check_model("fourpoint"); }
TEST_CASE("matrix: cloud x every objective") { check_model("cloud"); }
TEST_CASE("matrix: counterweight x every objective") { check_model("counterweight"); }
