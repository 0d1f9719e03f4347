// The objective plugins torque, harmonic, max and sum: derivatives against central finite
// differences, values against direct Newton-Euler, options, and solves on the PUMA where Ipopt
// and NLopt agree and the reported optimum is the optimized robot's direct Newton-Euler value.
#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/optimization.hpp>
#include <cfw/problem.hpp>
#include <cfw/reactions.hpp>
#include <cfw/registry.hpp>
#include <cfw/registry_objectives.hpp>

#include <doctest/doctest.h>

#include <complex>
#include <limits>
#include <numbers>

using namespace cfw;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// An objective prepared, as the kernel does it, on a robot, a trajectory and a parametrisation.
struct Prepared {
  Robot robot;
  Trajectory trajectory;
  std::unique_ptr<Regressor> regressor;
  Parametrisation parametrisation;
  std::shared_ptr<Objective> objective;

  Index model_variables() const { return parametrisation.variable_count(); }
  // Model variables x followed by the auxiliary start at x, each scaled by `aux_scale`.
  Vector full(const Vector& x, double aux_scale = 1) const {
    const Vector aux = objective->auxiliary_start(x);
    Vector y(x.size() + aux.size());
    y << x, aux_scale * aux;
    return y;
  }
  Robot design(const Vector& x) const {
    return robot.with_inertial_parameters(parametrisation.map * x.head(model_variables()) + parametrisation.offset);
  }
};

Prepared prepare(const Robot& robot, const Trajectory& trajectory, const std::string& name,
                 const OptionAssignments& options, const Parametrisation& parametrisation) {
  const PluginRegistry registry;
  Prepared p;
  p.robot = robot;
  p.trajectory = trajectory;
  p.regressor = std::make_unique<Regressor>(robot, trajectory);
  p.parametrisation = parametrisation;
  p.objective = registry.create_objective(name, options);
  p.objective->use_factory(RegistryObjectives(registry));
  p.objective = test::composed(p.objective, *p.regressor, p.parametrisation);
  return p;
}

Parametrisation sevenpoint(const Robot& robot) { return PluginRegistry().create_model("sevenpoint", {})->parametrise(robot); }

// The stacked inertial parameters themselves as the design variables.
Parametrisation parameters_as_variables(const Robot& robot) {
  const Index n = kLinkParameters * robot.joint_count();
  Parametrisation p;
  p.map = Matrix::Identity(n, n).sparseView();
  p.offset = Vector::Zero(n);
  p.lower = Vector::Constant(n, -kInf);
  p.upper = Vector::Constant(n, kInf);
  p.linear.matrix = Matrix(0, n);
  p.start = robot.inertial_parameters();
  for (Index i = 0; i < n; ++i) p.variable_names.push_back("phi" + std::to_string(i));
  return p;
}

Trajectory cycloidal(Index joints, double period, Index samples, double scale = 1) {
  std::vector<CycloidalJoint> spec;
  for (Index j = 0; j < joints; ++j) spec.push_back({0.1 * scale * j, scale * (1.0 + 0.3 * j), period});
  return cycloidal_trajectory(spec, samples);
}

// Two tasks of different durations, sample counts and shares (1 : 3).
Trajectory task_set(Index joints, Index samples_a = 41, Index samples_b = 31) {
  return combine_tasks({{"slow", cycloidal(joints, 4.0, samples_a), 1.0}, {"fast", cycloidal(joints, 1.5, samples_b, -0.7), 3.0}},
                       "<test task set>");
}

Vector random_point(const Vector& around, unsigned seed, double spread = 0.5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-spread, spread);
  return around + Vector::NullaryExpr(around.size(), [&] { return u(rng); });
}

// Central differences of a vector function, step 1e-5 max(1, |x_k|).
template <class F>
Matrix central_differences(F f, const Vector& x) {
  Matrix d;
  for (Index k = 0; k < x.size(); ++k) {
    const double h = 1e-5 * std::max(1.0, std::abs(x[k]));
    Vector plus = x, minus = x;
    plus[k] += h;
    minus[k] -= h;
    const Vector column = (f(plus) - f(minus)) / (2 * h);
    if (k == 0) d.resize(column.size(), x.size());
    d.col(k) = column;
  }
  return d;
}

// Largest row-wise relative difference (rows carry different units: N against N m, ...).
double row_difference(const Matrix& a, const Matrix& b) {
  const double scale = std::max(b.cwiseAbs().maxCoeff(), 1e-300);
  double worst = 0;
  for (Index r = 0; r < a.rows(); ++r)
    worst = std::max(worst, (a.row(r) - b.row(r)).norm() / std::max(b.row(r).norm(), 1e-9 * scale));
  return worst;
}

void check_derivatives(const Objective& o, const Vector& x, unsigned seed) {
  const Vector g = o.gradient(x);
  const Matrix fd_g = central_differences([&](const Vector& y) { return Vector::Constant(1, o.value(y)); }, x);
  CHECK(test::relative_difference(g, fd_g.transpose()) < 1e-7);
  REQUIRE(o.has_hessian());
  const Matrix h = o.hessian(x);
  CHECK(test::relative_difference(h, h.transpose()) < 1e-14);
  // The objectives' Hessians are 0 in the epigraph forms: compare absolutely then.
  const Matrix fd_h = central_differences([&](const Vector& y) { return o.gradient(y); }, x);
  CHECK((h - fd_h).norm() <= 1e-6 * std::max(1.0, fd_h.norm()));
  const Index m = o.constraint_bounds().count();
  if (m == 0) return;
  const Matrix j = o.constraint_jacobian(x);
  REQUIRE(j.rows() == m);
  REQUIRE(j.cols() == x.size());
  CHECK(row_difference(j, central_differences([&](const Vector& y) { return o.constraints(y); }, x)) < 1e-6);
  if (o.has_sparse_jacobian()) {
    // The sparse Jacobian is the dense one, in a pattern that does not depend on x.
    SparseRowMatrix sparse = o.sparse_constraint_jacobian(x), elsewhere = o.sparse_constraint_jacobian(2 * x);
    sparse.makeCompressed();
    elsewhere.makeCompressed();
    CHECK((Matrix(sparse) - j).cwiseAbs().maxCoeff() == 0);
    REQUIRE(sparse.nonZeros() == elsewhere.nonZeros());
    CHECK(std::equal(sparse.innerIndexPtr(), sparse.innerIndexPtr() + sparse.nonZeros(), elsewhere.innerIndexPtr()));
    CHECK(std::equal(sparse.outerIndexPtr(), sparse.outerIndexPtr() + sparse.rows() + 1, elsewhere.outerIndexPtr()));
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.1, 1.0);
  const Vector lambda = Vector::NullaryExpr(m, [&] { return u(rng); });
  const Matrix ch = o.constraint_hessian(x, lambda);
  const Matrix fd_ch =
      central_differences([&](const Vector& y) { return Vector(o.constraint_jacobian(y).transpose() * lambda); }, x);
  CHECK(test::relative_difference(ch, ch.transpose()) < 1e-14);
  CHECK(test::relative_difference(ch, fd_ch) < 1e-6);
}

// Tasks as (first, count, share); one task of every sample without a task set.
struct Span {
  Index first, count;
  double share;
};
std::vector<Span> spans(const Trajectory& trajectory) {
  if (trajectory.tasks.empty()) return {{0, trajectory.sample_count(), 1.0}};
  double total = 0;
  for (const Task& task : trajectory.tasks) total += task.weight;
  std::vector<Span> result;
  for (const Task& task : trajectory.tasks) result.push_back({task.first, task.count, task.weight / total});
  return result;
}

// The harmonic objective from direct Newton-Euler wrenches: per task, c_k = (2/T) int v e^(-2 pi i k t/T) dt
// by the trapezoid rule over each sample interval, |c_k| over the complex components.
double direct_harmonic(const Robot& robot, const Trajectory& trajectory, const std::vector<int>& harmonics,
                       const std::vector<double>& harmonic_weights, const Vector& force_weights, const Vector& moment_weights,
                       MomentMode mode) {
  const ReactionHistory history = reaction_history(robot, trajectory);
  double z = 0;
  for (const Span& span : spans(trajectory)) {
    const double t0 = trajectory.time[span.first], T = trajectory.time[span.first + span.count - 1] - t0;
    for (Index j = 0; j < robot.joint_count(); ++j)
      for (const auto& [quantity, weight] : {std::pair{Quantity::force, force_weights[j]}, {Quantity::moment, moment_weights[j]}}) {
        const std::vector<Index> rows = wrench_rows(robot.links[j].joint, quantity, mode);
        for (std::size_t k = 0; k < harmonics.size(); ++k) {
          std::vector<std::complex<double>> c(rows.size());
          const auto e = [&](Index s) { return std::polar(1.0, -2 * std::numbers::pi * harmonics[k] * (trajectory.time[s] - t0) / T); };
          for (Index s = span.first; s + 1 < span.first + span.count; ++s) {
            const double dt = trajectory.time[s + 1] - trajectory.time[s];
            for (std::size_t r = 0; r < rows.size(); ++r)
              c[r] += 0.5 * dt * (history.wrench[s][j][rows[r]] * e(s) + history.wrench[s + 1][j][rows[r]] * e(s + 1));
          }
          double square = 0;
          for (const auto& value : c) square += std::norm(2 / T * value);
          z += weight * harmonic_weights[k] * span.share * std::sqrt(square);
        }
      }
  }
  return z;
}

// sum_i w_f,i max_t |f_i(t)| + w_n,i max_t |n_i(t)| of a reaction history.
double direct_peaks(const ReactionHistory& history, const Vector& force_weights, const Vector& moment_weights,
                    MomentMode mode) {
  const bool full = mode == MomentMode::full;
  const Matrix& force = full ? history.force : history.force_constraint;
  const Matrix& moment = full ? history.moment : history.moment_constraint;
  return force_weights.dot(force.colwise().maxCoeff().transpose()) + moment_weights.dot(moment.colwise().maxCoeff().transpose());
}

// sum_i w_i RMS(drive effort_i) over the duty cycle, from direct Newton-Euler wrenches.
double direct_torque(const Robot& robot, const Trajectory& trajectory, const Vector& weights) {
  const ReactionHistory history = reaction_history(robot, trajectory);
  double z = 0;
  for (Index j = 0; j < robot.joint_count(); ++j) {
    double mean_square = 0;
    for (const Span& span : spans(trajectory))
      for (Index s = span.first; s < span.first + span.count; ++s)
        mean_square += span.share / static_cast<double>(span.count) *
                       std::pow(drive_effort(robot.links[j].joint, history.wrench[s][j]), 2);
    z += weights[j] * std::sqrt(mean_square);
  }
  return z;
}

// The rms objective's z of a result from its direct Newton-Euler tables, weights 0.5.
double direct_rms(const RmsTable& rms) { return 0.5 * (rms.force.sum() + rms.moment.sum()); }

OptimizationResult solve(const std::string& objective, const OptionAssignments& objective_options, const std::string& solver,
                         const OptionAssignments& solver_options, Index samples = 1001) {
  OptimizationRequest request;
  request.robot = default_robot();
  request.trajectory = samples == 1001 ? default_trajectory(6) : cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, std::numbers::pi, 10}), samples);
  request.model = "sevenpoint";
  request.objective = objective;
  request.objective_options = objective_options;
  request.solver = solver;
  request.solver_options = solver_options;
  return optimize(PluginRegistry(), request);
}

// On the epigraph of peaks Ipopt takes half the iterations with a monotone barrier from a small mu.
const OptionAssignments kIpoptForPeaks{{"mu_strategy", "monotone"}, {"ipopt.mu_init", "1e-4"}};

void check_solved(const OptimizationResult& r) {
  INFO(r.summary.brief());
  REQUIRE(is_success(r.solver_status));
  CHECK(r.summary.constraint_violation < 1e-6);
  CHECK(r.optimized_objective < r.original_objective);
}

}  // namespace

TEST_CASE("objectives: gradients, Hessians, constraint Jacobians and Hessians agree with central finite differences") {
  struct Case {
    const char* name;
    OptionAssignments options;
  };
  const std::vector<Case> cases{
      {"torque", {}},
      {"torque", {{"weight", "1,0.5,2,3"}}},
      {"harmonic", {{"form", "norm"}}},
      {"harmonic", {{"form", "norm"}, {"moment", "constraint"}, {"harmonics", "1,2,5"}, {"harmonic_weight", "1,0.5,2"}}},
      {"harmonic", {{"form", "epigraph"}}},
      {"harmonic", {{"form", "epigraph"}, {"moment", "constraint"}, {"force_weight", "0"}, {"harmonics", "2"}}},
      {"max", {}},
      {"max", {{"moment", "constraint"}, {"force_weight", "0"}, {"moment_weight", "1,2,3,4"}}},
      {"max", {{"force_weight", "1"}, {"moment_weight", "0"}}},
      {"sum", {{"terms", "rms:1,torque:0.01,max:0.3,harmonic:0.5"}, {"term.max.moment", "constraint"}}},
  };
  for (const Robot& r : {test::random_robot(4, 9, true), default_robot()}) {
    for (const Case& c : cases) {
      OptionAssignments options = c.options;
      // Per-joint lists are written for 4 joints: widen them to the PUMA's 6.
      if (r.joint_count() == 6)
        for (auto& [key, value] : options)
          if (value == "1,0.5,2,3" || value == "1,2,3,4") value += ",0.7,0.2";
      const Prepared p = prepare(r, task_set(r.joint_count()), c.name, options, sevenpoint(r));
      const Vector x = random_point(p.parametrisation.start, 4);
      INFO(c.name << " on robot " << r.name);
      for (double aux_scale : {1.0, 1.4}) {
        INFO("auxiliary variables at " << aux_scale << " x their start");
        check_derivatives(*p.objective, p.full(x, aux_scale), 11);
      }
    }
  }
}

TEST_CASE("torque: the value equals the RMS drive effort of direct Newton-Euler, by duty-cycle share") {
  const Robot robot = test::random_robot(5, 31, true);  // joints 2 and 5 prismatic: their effort is force_z
  const Trajectory trajectory = task_set(5);
  const Prepared p = prepare(robot, trajectory, "torque", {{"weight", "1,2,3,4,5"}}, sevenpoint(robot));
  for (unsigned seed : {8u, 9u}) {
    const Vector x = random_point(p.parametrisation.start, seed);
    CHECK(p.objective->value(x) == doctest::Approx(direct_torque(p.design(x), trajectory, Vector::LinSpaced(5, 1, 5))).epsilon(1e-10));
  }
  // A plain trajectory: plain means.
  const Trajectory plain = cycloidal(5, 3.0, 57);
  const Prepared q = prepare(robot, plain, "torque", {}, sevenpoint(robot));
  const Vector x = random_point(q.parametrisation.start, 3);
  CHECK(q.objective->value(x) == doctest::Approx(direct_torque(q.design(x), plain, Vector::Ones(5))).epsilon(1e-10));
}

TEST_CASE("harmonic: the value equals the trapezoid rule on direct Newton-Euler wrenches, per task by share") {
  const Robot robot = test::random_robot(4, 17, true);
  const Trajectory trajectory = task_set(4, 53, 37);
  const std::vector<int> harmonics{1, 3};
  const std::vector<double> harmonic_weights{1, 0.25};
  const Vector force{{1, 2, 0.5, 3}}, moment = Vector::Constant(4, 0.7);
  for (const char* mode : {"full", "constraint"})
    for (const char* form : {"norm", "epigraph"}) {
      const Prepared p = prepare(robot, trajectory, "harmonic",
                                 {{"harmonics", "1,3"}, {"harmonic_weight", "1,0.25"}, {"force_weight", "1,2,0.5,3"},
                                  {"moment_weight", "0.7"}, {"moment", mode}, {"form", form}},
                                 sevenpoint(robot));
      const Vector x = random_point(p.parametrisation.start, 5);
      const double expected = direct_harmonic(p.design(x), trajectory, harmonics, harmonic_weights, force, moment,
                                              std::string(mode) == "full" ? MomentMode::full : MomentMode::constraint);
      INFO("moment=" << mode << " form=" << form);
      CHECK(p.objective->value(p.full(x)) == doctest::Approx(expected).epsilon(1e-10));
    }
}

TEST_CASE("harmonic: a sampled pure sinusoid has its amplitude at its own harmonic and none at the others") {
  // One vertical prismatic link, COM on the axis: the reaction is f_z = m (g + q''), no moment.
  Robot robot;
  robot.name = "slider";
  robot.source = "<test>";
  Link link;
  link.name = "slider";
  link.joint = JointType::prismatic;
  set_dh_parameters(link, DhParameters{});
  link.mass = 2.5;
  link.com = Vector3(0, 0, 0.1);
  link.inertia_com = Vector3(0.1, 0.1, 0.05).asDiagonal();
  robot.links.push_back(link);
  // q = a sin(2 pi k t / T) over [0, T]: q'' = -a w^2 sin(w t), so |c_k| of f_z is m a w^2.
  const auto sinusoid = [](double T, int k, double a, Index samples) {
    Trajectory t;
    t.time = Vector::LinSpaced(samples, 0, T);
    const double w = 2 * std::numbers::pi * k / T;
    t.q = Matrix((a * (w * t.time.array()).sin()).matrix());
    t.qd = Matrix((a * w * (w * t.time.array()).cos()).matrix());
    t.qdd = Matrix((-a * w * w * (w * t.time.array()).sin()).matrix());
    return t;
  };
  const double T = 2, a = 0.3, m = 2.5, w = 2 * std::numbers::pi * 3 / T;
  const Trajectory one = sinusoid(T, 3, a, 201);
  const OptionAssignments force_only{{"force_weight", "1"}, {"moment_weight", "0"}, {"form", "norm"}};
  const auto value = [&](const Trajectory& trajectory, const char* harmonics) {
    OptionAssignments options = force_only;
    options.emplace_back("harmonics", harmonics);
    const Prepared p = prepare(robot, trajectory, "harmonic", options, parameters_as_variables(robot));
    return p.objective->value(p.parametrisation.start);
  };
  CHECK(value(one, "3") == doctest::Approx(m * a * w * w).epsilon(1e-12));
  CHECK(value(one, "1,2,4,5") < 1e-10 * m * a * w * w);
  // Per task, each by its own duration, weighted by share: 1/4 and 3/4.
  const double T2 = 0.8, a2 = 0.05, w1 = 2 * std::numbers::pi / T, w2 = 2 * std::numbers::pi / T2;
  const Trajectory both = combine_tasks({{"long", sinusoid(T, 1, a, 101), 1.0}, {"short", sinusoid(T2, 1, a2, 77), 3.0}}, "<two>");
  CHECK(value(both, "1") == doctest::Approx(0.25 * m * a * w1 * w1 + 0.75 * m * a2 * w2 * w2).epsilon(1e-12));
}

TEST_CASE("max: at the auxiliary start the value is the direct Newton-Euler peak, and every constraint holds, tight at the peak") {
  const Robot robot = test::random_robot(4, 23, true);
  const Trajectory trajectory = task_set(4);
  const Vector force{{1, 0.5, 2, 0.25}}, moment{{0.3, 3, 1, 2}};
  for (const char* mode : {"full", "constraint"}) {
    const Prepared p = prepare(robot, trajectory, "max",
                               {{"force_weight", "1,0.5,2,0.25"}, {"moment_weight", "0.3,3,1,2"}, {"moment", mode}},
                               sevenpoint(robot));
    const Vector x = random_point(p.parametrisation.start, 6);
    const Vector y = p.full(x);
    const MomentMode m = std::string(mode) == "full" ? MomentMode::full : MomentMode::constraint;
    INFO("moment=" << mode);
    CHECK(p.objective->auxiliary_count() == 8);
    CHECK(p.objective->value(y) == doctest::Approx(direct_peaks(reaction_history(p.design(x), trajectory), force, moment, m)).epsilon(1e-10));
    const Vector c = p.objective->constraints(y);
    const Index N = trajectory.sample_count();
    REQUIRE(c.size() == 8 * N);
    for (Index j = 0; j < 8; ++j) {
      CHECK(c.segment(j * N, N).maxCoeff() <= 1e-12 * y[x.size() + j]);
      CHECK(c.segment(j * N, N).maxCoeff() >= -1e-12 * y[x.size() + j]);  // active at the peak sample
    }
    CHECK(p.objective->constraint_bounds().upper.cwiseAbs().maxCoeff() == 0);
    CHECK((p.objective->auxiliary_lower().array() > 0).all());
    // Sparse rows: the 7 point masses of each link from the term's joint to the tip, and its s_j.
    REQUIRE(p.objective->has_sparse_jacobian());
    SparseRowMatrix sparse = p.objective->sparse_constraint_jacobian(y);
    sparse.makeCompressed();
    for (Index joint = 0; joint < 4; ++joint)
      for (Index q = 0; q < 2; ++q) {
        const Index row = (2 * joint + q) * N;
        CHECK(sparse.outerIndexPtr()[row + 1] - sparse.outerIndexPtr()[row] == 7 * (4 - joint) + 1);
      }
  }
}

TEST_CASE("sum: the terms' values, auxiliary variables and constraints are combined at offsets, and options reach the terms") {
  const Robot robot = test::random_robot(4, 5, true);
  const Trajectory trajectory = task_set(4);
  const Parametrisation p7 = sevenpoint(robot);
  const Prepared sum = prepare(robot, trajectory, "sum",
                               {{"terms", "rms:1,max:0.5,torque:0.01,harmonic:2"}, {"term.max.moment", "constraint"},
                                {"term.harmonic.harmonics", "2"}},
                               p7);
  const Prepared rms = prepare(robot, trajectory, "rms", {}, p7);
  const Prepared max = prepare(robot, trajectory, "max", {{"moment", "constraint"}}, p7);
  const Prepared torque = prepare(robot, trajectory, "torque", {}, p7);
  const Prepared harmonic = prepare(robot, trajectory, "harmonic", {{"harmonics", "2"}}, p7);
  const Index nx = p7.variable_count(), na_max = max.objective->auxiliary_count(), na_h = harmonic.objective->auxiliary_count();
  REQUIRE(sum.objective->auxiliary_count() == na_max + na_h);
  const Vector x = random_point(p7.start, 12);
  const Vector y = sum.full(x, 1.2);
  const Vector y_max = max.full(x, 1.2), y_h = harmonic.full(x, 1.2);
  CHECK(y.tail(na_max + na_h).isApprox((Vector(na_max + na_h) << y_max.tail(na_max), y_h.tail(na_h)).finished()));
  CHECK(sum.objective->value(y) ==
        doctest::Approx(rms.objective->value(x) + 0.5 * max.objective->value(y_max) + 0.01 * torque.objective->value(x) +
                        2 * harmonic.objective->value(y_h))
            .epsilon(1e-12));
  const Index m_max = max.objective->constraint_bounds().count(), m_h = harmonic.objective->constraint_bounds().count();
  const Vector c = sum.objective->constraints(y);
  REQUIRE(c.size() == m_max + m_h);
  CHECK(c.head(m_max).isApprox(max.objective->constraints(y_max)));
  CHECK(c.tail(m_h).isApprox(harmonic.objective->constraints(y_h)));
  const Matrix j = sum.objective->constraint_jacobian(y);
  CHECK(j.block(0, nx + na_max, m_max, na_h).norm() == 0);  // max's rows do not see harmonic's bounds
  CHECK(j.block(m_max, nx, m_h, na_max).norm() == 0);
  const Vector g = sum.objective->gradient(y);
  CHECK(g.segment(nx, na_max).isApprox(0.5 * max.objective->gradient(y_max).tail(na_max)));
  // A term's moment is given as its own option, and the sum reports it (for the report tables).
  const Prepared own = prepare(robot, trajectory, "sum", {{"terms", "torque,rms:2"}, {"term.rms.moment", "constraint"}}, p7);
  const Prepared rms_constraint = prepare(robot, trajectory, "rms", {{"moment", "constraint"}}, p7);
  CHECK(rms_constraint.objective->value(x) != doctest::Approx(rms.objective->value(x)));
  CHECK(own.objective->value(x) ==
        doctest::Approx(torque.objective->value(x) + 2 * rms_constraint.objective->value(x)).epsilon(1e-14));
  CHECK(own.objective->moment_mode() == MomentMode::constraint);
}

TEST_CASE("objectives: each reports the moment it measures, torque none, sum its terms'") {
  const PluginRegistry registry;
  const RegistryObjectives factory(registry);
  const auto mode = [&](const std::string& name, const OptionAssignments& options) {
    const auto objective = registry.create_objective(name, options);
    objective->use_factory(factory);
    return objective->moment_mode();
  };
  for (const char* name : {"rms", "max", "harmonic"}) {
    CAPTURE(name);
    CHECK(mode(name, {}) == MomentMode::full);
    CHECK(mode(name, {{"moment", "constraint"}}) == MomentMode::constraint);
  }
  CHECK_FALSE(mode("torque", {}).has_value());
  CHECK_FALSE(mode("sum", {{"terms", "torque"}}).has_value());
  CHECK(mode("sum", {{"terms", "torque,max"}, {"term.max.moment", "constraint"}}) == MomentMode::constraint);
  // torque measures no moment and sum forwards none: neither declares the option.
  CHECK_THROWS_AS(registry.create_objective("torque", {{"moment", "full"}}), OptionError);
  CHECK_THROWS_AS(registry.create_objective("sum", {{"terms", "rms"}, {"moment", "full"}}), OptionError);
}

TEST_CASE("objectives: bad options are refused with an OptionError naming the plugin and the option") {
  const PluginRegistry registry;
  struct Bad {
    const char* name;
    OptionAssignments options;
    const char* message;
  };
  for (const Bad& bad : std::vector<Bad>{
           {"torque", {{"weight", "-1"}}, "objective torque: option weight=-1 is invalid: out of range: expected a value in [0, 1e+06]"},
           {"rms", {{"force_weight", "1e308"}}, "objective rms: option force_weight=1e308 is invalid: out of range"},
           {"max", {{"moment_weight", "1,2e6"}}, "objective max: option moment_weight=1,2e6 is invalid: out of range: 2e+06 is not in [0, 1e+06]"},
           {"torque", {{"weight", "1,nan"}}, "objective torque: option weight=1,nan is invalid"},
           {"harmonic", {{"harmonics", "0"}}, "objective harmonic: option harmonics=0 is invalid: out of range"},
           {"harmonic", {{"harmonics", "1.5"}}, "objective harmonic: option harmonics=1.5 is invalid"},
           {"harmonic", {{"harmonics", "2,2"}}, "objective harmonic: option harmonics=2,2 is invalid: harmonic 2 is listed twice"},
           {"harmonic", {{"form", "socp"}}, "objective harmonic: option form=socp is invalid: expected one of norm, epigraph"},
           {"harmonic", {{"form", "norm"}, {"floor", "1e-3"}}, "objective harmonic: option floor is only used by form=epigraph"},
           {"harmonic", {{"moment_weight", "-0.5"}}, "objective harmonic: option moment_weight=-0.5 is invalid"},
           {"max", {{"floor", "0"}}, "objective max: option floor=0 is invalid: out of range: expected a value in (0, 1e+06]"},
           {"harmonic", {{"floor", "0"}}, "objective harmonic: option floor=0 is invalid: out of range: expected a value in (0, 1e+06]"},
           {"max", {{"force_weight", "1,-2"}}, "objective max: option force_weight=1,-2 is invalid"},
           {"max", {{"moment", "bearing"}}, "objective max: option moment=bearing is invalid"},
           {"sum", {}, "objective sum: option terms is required"},
           {"sum", {{"terms", "rms:x"}}, "objective sum: option terms=rms:x is invalid: weight 'x' of rms"},
           {"sum", {{"terms", "rms:-1"}}, "objective sum: option terms=rms:-1 is invalid"},
           {"sum", {{"terms", "rms:2e6"}},
            "objective sum: option terms=rms:2e6 is invalid: weight '2e6' of rms is not a number in [0, 1e+06]"},
           {"sum", {{"terms", "rms,rms:2"}}, "objective sum: option terms=rms,rms:2 is invalid: rms is listed twice"},
           {"sum", {{"terms", "rms,:2"}}, "objective sum: option terms=rms,:2 is invalid"},
           {"sum", {{"terms", "rms"}, {"term.max.floor", "1"}}, "objective sum: option term.max.floor=1 names no term; the terms are rms"},
           {"sum", {{"terms", "rms"}, {"term.rms", "1"}}, "objective sum: option term.rms=1 is invalid: expected term.<objective>.<option>=value"},
       }) {
    INFO(bad.name);
    CHECK_THROWS_WITH_AS(registry.create_objective(bad.name, bad.options), doctest::Contains(bad.message), OptionError);
  }
  // Faults that show when the objective meets the robot or its terms meet the registry.
  const Robot robot = default_robot();
  const Regressor regressor(robot, cycloidal(6, 2, 21));
  const Parametrisation p = sevenpoint(robot);
  for (const Bad& bad : std::vector<Bad>{
           {"torque", {{"weight", "1,2"}}, "objective torque: option weight=1,2 is invalid: expected one value or one per joint (6), got 2"},
           {"harmonic", {{"force_weight", "1,2,3"}}, "objective harmonic: option force_weight=1,2,3 is invalid: expected one value or one per joint (6), got 3"},
           {"harmonic", {{"harmonics", "1,2"}, {"harmonic_weight", "1,2,3"}},
            "objective harmonic: option harmonic_weight=1,2,3 is invalid: expected one value or one per harmonic (2), got 3"},
           {"max", {{"moment_weight", "1,2"}}, "objective max: option moment_weight=1,2 is invalid: expected one value or one per joint (6), got 2"},
       }) {
    INFO(bad.name);
    const auto objective = registry.create_objective(bad.name, bad.options);
    CHECK_THROWS_WITH_AS(objective->prepare(ReactionModel(regressor)), bad.message, OptionError);
  }
  const auto sum = registry.create_objective("sum", {{"terms", "rms"}, {"term.rms.moment", "bearing"}});
  CHECK_THROWS_WITH_AS(sum->use_factory(RegistryObjectives(registry)), doctest::Contains("objective rms: option moment=bearing is invalid"),
                       OptionError);
  const auto unknown = registry.create_objective("sum", {{"terms", "rms,peak"}});
  CHECK_THROWS_AS(unknown->use_factory(RegistryObjectives(registry)), PluginError);
  const auto not_ready = registry.create_objective("sum", {{"terms", "rms"}});
  CHECK_THROWS_WITH(not_ready->prepare(ReactionModel(regressor)), doctest::Contains("use_factory() was not called"));
}

TEST_CASE("objectives: cfw plugins lists every option with its help") {
  const test::CommandResult r = test::run_cli("plugins");
  REQUIRE(r.exit_code == 0);
  for (const char* line : {"objective torque 1.0.0", "option weight (real list, default 1): weight of each joint's RMS drive effort",
                           "objective harmonic 1.0.0", "option harmonics (real list, default 1,2,3)", "option harmonic_weight",
                           "option form (choice, default epigraph)", "objective max 1.0.0", "option floor (real, default 1e-4)",
                           "objective sum 1.0.0", "option terms (string, default \"\")", "term.<objective>.<option>=value"})
    CHECK_MESSAGE(r.output.find(line) != std::string::npos, line);
}

// Solves on the PUMA (sevenpoint, the paper's signed problem, eq. 28).

TEST_CASE("torque: ipopt and slsqp agree on the PUMA, and the optimum is the RMS drive effort of direct Newton-Euler") {
  const OptimizationResult ipopt = solve("torque", {}, "ipopt", {});
  const OptimizationResult slsqp = solve("torque", {}, "nlopt", {{"algorithm", "slsqp"}});
  for (const OptimizationResult* r : {&ipopt, &slsqp}) {
    check_solved(*r);
    CHECK(r->original_objective == doctest::Approx(direct_torque(default_robot(), default_trajectory(6), Vector::Ones(6))).epsilon(1e-10));
    CHECK(r->optimized_objective == doctest::Approx(r->optimized_rms.effort.sum()).epsilon(1e-9));
  }
  CHECK(ipopt.certificate.certified());
  CHECK(ipopt.optimized_objective == doctest::Approx(slsqp.optimized_objective).epsilon(1e-6));
}

TEST_CASE("harmonic: ipopt and slsqp agree on the PUMA, and the optimum is the trapezoid amplitudes of direct Newton-Euler") {
  const OptimizationResult ipopt = solve("harmonic", {}, "ipopt", {});
  const OptimizationResult slsqp = solve("harmonic", {}, "nlopt", {{"algorithm", "slsqp"}});
  const std::vector<int> harmonics{1, 2, 3};
  const std::vector<double> ones(3, 1.0);
  const Vector half = Vector::Constant(6, 0.5);
  for (const OptimizationResult* r : {&ipopt, &slsqp}) {
    check_solved(*r);
    CHECK(r->original_objective ==
          doctest::Approx(direct_harmonic(default_robot(), default_trajectory(6), harmonics, ones, half, half, MomentMode::full)).epsilon(1e-10));
    // The epigraph's bounds exceed vanishing amplitudes by at most their floor, 1e-4 each.
    const double direct = direct_harmonic(r->optimized_robot, default_trajectory(6), harmonics, ones, half, half, MomentMode::full);
    CHECK(r->optimized_objective >= direct - 1e-7);
    CHECK(r->optimized_objective <= direct + 36 * 0.5 * 1e-4);
    CHECK(r->optimized_objective == doctest::Approx(direct).epsilon(1e-6));
  }
  CHECK(ipopt.optimized_objective == doctest::Approx(slsqp.optimized_objective).epsilon(1e-6));
  // Forces only, the optimum has no vanishing amplitude, and the kernel certifies it (with
  // vanishing ones, at kinks, its certificate cannot: see docs/plugins.md, Objectives).
  const OptimizationResult forces = solve("harmonic", {{"moment_weight", "0"}}, "ipopt", {});
  check_solved(forces);
  CHECK(forces.certificate.certified());
}

TEST_CASE("max: ipopt and slsqp agree on the PUMA, and the optimum is the peak of direct Newton-Euler") {
  // 201 samples of eq. (28): 12 peak variables and 2412 constraint rows (1001 samples: see docs/performance.md).
  const OptimizationResult ipopt = solve("max", {}, "ipopt", kIpoptForPeaks, 201);
  const OptimizationResult slsqp = solve("max", {}, "nlopt", {{"algorithm", "slsqp"}}, 201);
  const Vector half = Vector::Constant(6, 0.5);
  for (const OptimizationResult* r : {&ipopt, &slsqp}) {
    check_solved(*r);
    CHECK(r->original_objective == doctest::Approx(direct_peaks(r->original_history, half, half, MomentMode::full)).epsilon(1e-12));
    CHECK(r->optimized_objective == doctest::Approx(direct_peaks(r->optimized_history, half, half, MomentMode::full)).epsilon(1e-7));
  }
  CHECK(ipopt.certificate.certified());
  CHECK(ipopt.optimized_objective == doctest::Approx(slsqp.optimized_objective).epsilon(1e-6));
}

TEST_CASE("sum: ipopt and slsqp agree on the PUMA for rms + torque and rms + max, each the direct Newton-Euler sum") {
  {
    const OptionAssignments options{{"terms", "rms:1,torque:0.01"}};
    const OptimizationResult ipopt = solve("sum", options, "ipopt", {});
    const OptimizationResult slsqp = solve("sum", options, "nlopt", {{"algorithm", "slsqp"}});
    for (const OptimizationResult* r : {&ipopt, &slsqp}) {
      check_solved(*r);
      CHECK(r->optimized_objective ==
            doctest::Approx(direct_rms(r->optimized_rms) + 0.01 * r->optimized_rms.effort.sum()).epsilon(1e-9));
    }
    CHECK(ipopt.certificate.certified());
    CHECK(ipopt.optimized_objective == doctest::Approx(slsqp.optimized_objective).epsilon(1e-6));
  }
  {
    const OptionAssignments options{{"terms", "rms:1,max:0.1"}};
    const OptimizationResult ipopt = solve("sum", options, "ipopt", kIpoptForPeaks, 201);
    const OptimizationResult slsqp = solve("sum", options, "nlopt", {{"algorithm", "slsqp"}}, 201);
    const Vector half = Vector::Constant(6, 0.5);
    for (const OptimizationResult* r : {&ipopt, &slsqp}) {
      check_solved(*r);
      CHECK(r->optimized_objective ==
            doctest::Approx(direct_rms(r->optimized_rms) + 0.1 * direct_peaks(r->optimized_history, half, half, MomentMode::full))
                .epsilon(1e-7));
    }
    CHECK(ipopt.certificate.certified());
    CHECK(ipopt.optimized_objective == doctest::Approx(slsqp.optimized_objective).epsilon(1e-6));
  }
}

TEST_CASE("max: per-sample rows beyond the memory limit are refused with their estimate before they are built") {
  // The estimate is the check's, not the machine's: CFW_MEMORY_LIMIT makes 10^5 samples exceed it
  // (at 10^6 samples and the default limit this was std::bad_alloc, exit 1).
  const auto dir = test::fresh_directory("objectives_memory");
  test::write_file(dir / "long.yaml", "type: cycloidal\nsamples: 100000\n");
  const std::string run = "run --trajectory " + (dir / "long.yaml").string() + " --model sevenpoint --solver ipopt --output " +
                          (dir / "out.json").string() + " --objective ";
  const test::CommandResult max = test::run_cli(run + "max", "CFW_MEMORY_LIMIT=1G");
  INFO(max.output);
  CHECK(max.exit_code == 2);
  // Rows over the 60 inertial parameters (+1), whatever the model's variable count (40 here).
  CHECK(max.output.find("the objective's per-sample rows, 300000 x 61 (3 rows x 100000 samples) (12 of them, one per "
                        "joint and force or moment, over 60 inertial parameters) would need about 1.6 GiB of memory, "
                        "more than the limit of 1.0 GiB") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "out.json"));
  const test::CommandResult bogus = test::run_cli(run + "max", "CFW_MEMORY_LIMIT=lots");
  CHECK(bogus.exit_code == 2);
  CHECK(bogus.output.find("CFW_MEMORY_LIMIT: expected a positive number of bytes, optionally with K, M, G or T (e.g. "
                          "64G), got 'lots'") != std::string::npos);
  std::filesystem::remove_all(dir);
}
