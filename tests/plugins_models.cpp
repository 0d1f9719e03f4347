// The model plugin family beyond sevenpoint: eightpoint, fourpoint, cloud, counterweight.
#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/optimization.hpp>
#include <cfw/problem.hpp>
#include <cfw/registry.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <chrono>
#include <random>

using namespace cfw;

namespace {

using Parameters10 = Eigen::Matrix<double, 10, 1>;
using PointSets = std::vector<std::vector<Vector3>>;

std::shared_ptr<Model> make_model(const std::string& name, const OptionAssignments& options = {}) {
  return PluginRegistry().create_model(name, options);
}

// A point mass's ten parameters, written independently of the plugins: m, m p and the inertia
// tensor m (|p|^2 E - p p^T) about the origin.
Parameters10 point_parameters(double mass, const Vector3& p) {
  const Matrix3 inertia = mass * (p.squaredNorm() * Matrix3::Identity() - p * p.transpose());
  Parameters10 phi;
  phi << mass, mass * p, inertia(0, 0), inertia(1, 1), inertia(2, 2), inertia(0, 1), inertia(1, 2), inertia(0, 2);
  return phi;
}

// Writes a point file (the cloud / counterweight format) with every digit of every position.
std::string write_points(const std::string& name, const PointSets& sets, const std::vector<std::string>& names = {}) {
  std::string text = "# written by plugins_models\nlinks:\n";
  for (std::size_t i = 0; i < sets.size(); ++i) {
    text += i < names.size() ? fmt::format("  - name: {}\n    points:", names[i]) : "  - points:";
    if (sets[i].empty()) text += " []";
    text += "\n";
    for (const Vector3& p : sets[i]) text += fmt::format("      - [{:.17g}, {:.17g}, {:.17g}]\n", p.x(), p.y(), p.z());
  }
  const auto path = test::fresh_directory("models_" + name) / (name + ".yaml");
  test::write_file(path, text);
  return path.string();
}

// Per link: the eight vertices of a box around the COM (sides like the inertia's spread) and
// `extra` random points: rank 10, so any link is representable.
PointSets random_clouds(const Robot& robot, int extra, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  PointSets sets;
  for (const Link& link : robot.links) {
    auto& points = sets.emplace_back();
    for (int v = 0; v < 8; ++v)
      points.push_back(link.com + 0.3 * Vector3(v & 1 ? 1 : -1, v & 2 ? 1.2 : -1.2, v & 4 ? 0.8 : -0.8));
    for (int k = 0; k < extra; ++k) points.push_back(link.com + 0.4 * Vector3(u(rng), u(rng), u(rng)));
  }
  return sets;
}

// Three mounting positions per link, the second link none.
PointSets random_mounts(const Robot& robot, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  PointSets sets;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    auto& points = sets.emplace_back();
    if (i == 1) continue;
    for (int k = 0; k < 3; ++k) points.push_back(0.5 * Vector3(u(rng), u(rng), u(rng)));
  }
  return sets;
}

std::string example(const std::string& relative) { return test::source_path(relative); }
const std::string kGrid = "plugins/models/cloud/puma560_grid.yaml";
const std::string kMounts = "plugins/models/counterweight/puma560_mounts.yaml";

struct Named {
  std::string name;
  OptionAssignments options;
};

// Every model with options that suit `robot`.
std::vector<Named> all_models(const Robot& robot, const std::string& tag) {
  return {{"eightpoint", {}},
          {"fourpoint", {}},
          {"cloud", {{"points", write_points(tag + "_cloud", random_clouds(robot, 6, 3))}}},
          {"counterweight", {{"mounts", write_points(tag + "_mounts", random_mounts(robot, 5))}, {"budget", "2"}}}};
}

Parameters10 link_segment(const Vector& stacked, Index link) { return stacked.segment<10>(link * kLinkParameters); }

OptimizationResult solve(const std::string& model, const OptionAssignments& model_options, const std::string& solver,
                         const OptionAssignments& solver_options = {}, const OptionAssignments& objective_options = {}) {
  OptimizationRequest request = test::paper_request(model, "rms", solver);
  request.model_options = model_options;
  request.objective_options = objective_options;
  request.solver_options = solver_options;
  return optimize(PluginRegistry(), request);
}

// The objective re-evaluated from a robot's reactions by direct Newton-Euler (rms_table).
double direct_z(const RmsTable& rms, double force_weight = 0.5, double moment_weight = 0.5) {
  return force_weight * rms.force.sum() + moment_weight * rms.moment.sum();
}

// Ipopt and NLopt SLSQP on one model; both must converge, agree, and match the direct re-evaluation.
std::pair<OptimizationResult, OptimizationResult> both_solvers(const std::string& model, const OptionAssignments& options,
                                                              const OptionAssignments& objective_options = {},
                                                              double force_weight = 0.5, double moment_weight = 0.5) {
  auto ipopt = solve(model, options, "ipopt", {}, objective_options);
  auto slsqp = solve(model, options, "nlopt", {{"algorithm", "slsqp"}}, objective_options);
  for (const OptimizationResult* r : {&ipopt, &slsqp}) {
    INFO(model << ": " << r->summary.brief());
    REQUIRE(is_success(r->solver_status));
    // Ipopt relaxes bounds by 1e-8 of their size (bound_relax_factor): up to 8e-7 kg here.
    CHECK(r->summary.constraint_violation < 1e-6);
    CHECK(direct_z(r->optimized_rms, force_weight, moment_weight) == doctest::Approx(r->optimized_objective).epsilon(1e-9));
    // The start point is the original robot: the objective there is the original robot's.
    CHECK(r->original_objective == doctest::Approx(direct_z(r->original_rms, force_weight, moment_weight)).epsilon(1e-9));
  }
  INFO(model << ": ipopt " << ipopt.summary.brief() << "; slsqp " << slsqp.summary.brief());
  if (ipopt.summary.status == SolverStatus::converged && slsqp.summary.status == SolverStatus::converged) {
    CHECK(ipopt.optimized_objective == doctest::Approx(slsqp.optimized_objective).epsilon(1e-7));
  } else {
    // A point the kernel did not certify (SLSQP on the cloud grid stops 2.5e-6 above Ipopt) is
    // reported uncertified (exit 4), never converged; the two stay within 1e-5.
    for (const OptimizationResult* r : {&ipopt, &slsqp})
      if (r->summary.status != SolverStatus::converged) CHECK(r->summary.status == SolverStatus::uncertified);
    CHECK(slsqp.optimized_objective == doctest::Approx(ipopt.optimized_objective).epsilon(1e-5));
  }
  return {std::move(ipopt), std::move(slsqp)};
}

}  // namespace

TEST_CASE("models: the start point reproduces the original robot exactly (PUMA and a random robot)") {
  for (const Robot& robot : {default_robot(), test::random_robot(7, 21, true)}) {
    const Vector original = robot.inertial_parameters();
    for (const Named& m : all_models(robot, robot.name == "random" ? "random" : "puma")) {
      for (const char* nonnegative : {"false", "true"}) {
        OptionAssignments options = m.options;
        if (m.name != "counterweight") options.emplace_back("nonnegative", nonnegative);
        const Parametrisation p = make_model(m.name, options)->parametrise(robot);
        validate(p);
        const Vector parameters = p.map * p.start + p.offset;
        for (Index i = 0; i < robot.joint_count(); ++i) {
          INFO(m.name << " nonnegative=" << nonnegative << " " << robot.name << " link " << i + 1);
          CHECK((link_segment(parameters, i) - link_segment(original, i)).norm() <= 1e-12 * link_segment(original, i).norm());
        }
        if (m.name == "counterweight") CHECK(p.start.isZero(0));
      }
    }
  }
}

TEST_CASE("models: the point masses reported by point_masses() reproduce each link's ten parameters") {
  for (const Robot& robot : {default_robot(), test::random_robot(7, 21, true)}) {
    const Vector original = robot.inertial_parameters();
    for (const Named& m : all_models(robot, robot.name == "random" ? "random_pm" : "puma_pm")) {
      const auto model = make_model(m.name, m.options);
      const Parametrisation p = model->parametrise(robot);
      std::mt19937 rng(11);
      std::uniform_real_distribution<double> u(0, 1);
      for (const Vector& x : {Vector(p.start), Vector(p.start + Vector::NullaryExpr(p.variable_count(), [&] { return u(rng); }))}) {
        const Vector parameters = p.map * x + p.offset;
        for (Index i = 0; i < robot.joint_count(); ++i) {
          INFO(m.name << " " << robot.name << " link " << i + 1);
          // Counterweight reports the added masses only; the link is the original plus them.
          Parameters10 sum = m.name == "counterweight" ? link_segment(original, i) : Parameters10::Zero();
          for (const PointMass& point : model->point_masses(x, i)) sum += point_parameters(point.mass, point.position);
          CHECK((sum - link_segment(parameters, i)).norm() <= 1e-12 * link_segment(parameters, i).norm());
        }
      }
    }
  }
}

TEST_CASE("eightpoint: sevenpoint's box with the eighth vertex, whose mass is redundant") {
  for (const Robot& robot : {default_robot(), test::random_robot(7, 21, true)}) {
    const Parametrisation seven = make_model("sevenpoint")->parametrise(robot);
    const auto eight_model = make_model("eightpoint");
    const Parametrisation eight = eight_model->parametrise(robot);
    REQUIRE(eight.variable_count() == 8 * robot.joint_count());
    CHECK(eight.linear.count() == robot.joint_count());
    for (Index i = 0; i < robot.joint_count(); ++i) {
      INFO(robot.name << " link " << i + 1);
      const Matrix block = Matrix(eight.map).block(i * 10, i * 8, 10, 8);
      // Masses 1-7 sit where sevenpoint's do; mass 8 at the vertex (-,-,-).
      CHECK((block.leftCols(7) - Matrix(seven.map).block(i * 10, i * 7, 10, 7)).norm() <= 1e-14 * block.norm());
      const auto points = eight_model->point_masses(eight.start, i);
      CHECK((points[7].position + points[0].position).norm() < 1e-15);
      CHECK(Eigen::FullPivLU<Matrix>(block).rank() == 7);
      // +1 on the even vertices, -1 on the odd ones: no parameter and no total mass changes.
      Vector parity(8);
      for (Index j = 0; j < 8; ++j) parity[j] = points[j].position.prod() > 0 ? 1 : -1;
      CHECK(parity.sum() == 0);
      CHECK((block * parity).norm() < 1e-12 * block.norm());
      // The least-norm start has no component along it.
      CHECK(std::abs(parity.dot(eight.start.segment(i * 8, 8))) < 1e-12 * robot.links[i].mass);
    }
  }
}

TEST_CASE("fourpoint: equal masses m/4 on a tetrahedron along the principal axes about the COM") {
  for (const Robot& robot : {default_robot(), test::random_robot(7, 21, true)}) {
    const auto model = make_model("fourpoint", {{"nonnegative", "true"}, {"mass_max_factor", "3"}});
    const Parametrisation p = model->parametrise(robot);
    REQUIRE(p.variable_count() == 4 * robot.joint_count());
    CHECK((p.lower.array() == 0).all());
    for (Index i = 0; i < robot.joint_count(); ++i) {
      const Link& link = robot.links[i];
      INFO(robot.name << " link " << i + 1);
      const auto points = model->point_masses(p.start, i);
      REQUIRE(points.size() == 4);
      Vector3 centroid = Vector3::Zero();
      Matrix3 second = Matrix3::Zero();
      for (const PointMass& point : points) {
        CHECK(point.mass == doctest::Approx(link.mass / 4).epsilon(1e-12));
        centroid += point.position / 4;
      }
      for (const PointMass& point : points) {
        const Vector3 d = point.position - link.com;
        second += link.mass / 4 * d * d.transpose();
        // Every vertex at sqrt(tr I_c / 2m) from the COM.
        CHECK(d.norm() == doctest::Approx(std::sqrt(link.inertia_com.trace() / (2 * link.mass))).epsilon(1e-12));
      }
      CHECK((centroid - link.com).norm() < 1e-12);
      const Matrix3 expected = link.inertia_com.trace() / 2 * Matrix3::Identity() - link.inertia_com;
      CHECK((second - expected).norm() < 1e-12 * link.inertia_com.norm());
      // The tetrahedron's edges between opposite pairs are along the principal axes.
      const Eigen::SelfAdjointEigenSolver<Matrix3> eigen(link.inertia_com);
      const Vector3 edge = (points[0].position + points[1].position - points[2].position - points[3].position) / 4;
      CHECK(std::abs(std::abs(edge.normalized().dot(eigen.eigenvectors().col(0))) - 1) < 1e-9);
      CHECK(Eigen::FullPivLU<Matrix>(Matrix(p.map).block(i * 10, i * 4, 10, 4)).rank() == 4);
      CHECK(p.upper[4 * i] == 3 * link.mass);
      CHECK(p.linear.lower[i] == link.mass);
      CHECK(p.linear.upper[i] == 3 * link.mass);
    }
  }
  Robot bad = default_robot();
  bad.links[2].inertia_com = Vector3(0.1, 0.1, 0.3).asDiagonal();  // 0.3 > 0.1 + 0.1
  CHECK_THROWS_WITH_AS(make_model("fourpoint")->parametrise(bad),
                       doctest::Contains("model fourpoint: link 'link3' has principal moments"), InputError);
}

TEST_CASE("cloud: the start is the least-norm equimomental solution (checked against an SVD pseudo-inverse)") {
  const Robot robot = test::random_robot(5, 8, true);
  const PointSets sets = random_clouds(robot, 12, 17);
  const auto model = make_model("cloud", {{"points", write_points("least_norm", sets)}});
  const Parametrisation p = model->parametrise(robot);
  REQUIRE(p.variable_count() == 20 * robot.joint_count());
  for (Index i = 0; i < robot.joint_count(); ++i) {
    INFO("link " << i + 1);
    Matrix a(10, 20);
    for (Index j = 0; j < 20; ++j) a.col(j) = point_parameters(1, sets[i][j]);
    const Parameters10 phi = link_parameters(robot.links[i].mass, robot.links[i].com, robot.links[i].inertia_com);
    const Eigen::JacobiSVD<Matrix> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Vector& sigma = svd.singularValues();
    REQUIRE(sigma[9] > 1e-8 * sigma[0]);  // rank 10
    const Vector pinv = svd.matrixV().leftCols(10) * (svd.matrixU().transpose() * phi).cwiseQuotient(sigma);
    const Vector m = p.start.segment(i * 20, 20);
    CHECK((m - pinv).norm() <= 1e-10 * pinv.norm());
    // Least norm: no component in the null space of A (the other ten right singular vectors).
    CHECK((svd.matrixV().rightCols(10).transpose() * m).norm() <= 1e-10 * m.norm());
  }
}

TEST_CASE("cloud: redundant points share the mass equally, and a cloud of sevenpoint's vertices is sevenpoint") {
  const Robot robot = default_robot();
  const auto eight = make_model("eightpoint");
  const Parametrisation eight_p = eight->parametrise(robot);
  const auto seven = make_model("sevenpoint");
  const Parametrisation seven_p = seven->parametrise(robot);
  PointSets vertices8, doubled, vertices7;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    auto& v8 = vertices8.emplace_back();
    auto& v2 = doubled.emplace_back();
    for (const PointMass& point : eight->point_masses(eight_p.start, i)) {
      v8.push_back(point.position);
      v2.push_back(point.position);
      v2.push_back(point.position);
    }
    auto& v7 = vertices7.emplace_back();
    for (const PointMass& point : seven->point_masses(seven_p.start, i)) v7.push_back(point.position);
  }
  // Eight vertices: rank 7, and the least-norm solution is eightpoint's start.
  const Parametrisation cloud8 = make_model("cloud", {{"points", write_points("vertices8", vertices8)}})->parametrise(robot);
  CHECK((cloud8.start - eight_p.start).norm() < 1e-12 * eight_p.start.norm());
  // Every vertex twice: each copy gets half of eightpoint's mass.
  const Parametrisation cloud16 = make_model("cloud", {{"points", write_points("doubled", doubled)}})->parametrise(robot);
  for (Index k = 0; k < eight_p.variable_count(); ++k) {
    CHECK(cloud16.start[2 * k] == doctest::Approx(eight_p.start[k] / 2).epsilon(1e-10).scale(1));
    CHECK(cloud16.start[2 * k + 1] == doctest::Approx(eight_p.start[k] / 2).epsilon(1e-10).scale(1));
  }
  // Seven vertices: sevenpoint's unique solution.
  const Parametrisation cloud7 = make_model("cloud", {{"points", write_points("vertices7", vertices7)}})->parametrise(robot);
  CHECK((cloud7.start - seven_p.start).norm() < 1e-10 * seven_p.start.norm());
  CHECK((Matrix(cloud7.map) - Matrix(seven_p.map)).norm() < 1e-14 * seven_p.map.norm());
}

TEST_CASE("cloud: points that cannot represent a link are refused, naming the link, rank and residual") {
  const Robot robot = default_robot();
  PointSets sets = random_clouds(robot, 6, 1);
  SUBCASE("collinear") {
    sets[2].clear();
    for (int k = 0; k < 6; ++k) sets[2].push_back(Vector3(0.1, -0.05, 0.2) + 0.1 * k * Vector3(1, 2, -1));
    CHECK_THROWS_WITH_AS(make_model("cloud", {{"points", write_points("collinear", sets)}})->parametrise(robot),
                         doctest::Contains("model cloud: link 'link3' cannot be represented by its 6 points"), InputError);
    CHECK_THROWS_WITH_AS(make_model("cloud", {{"points", write_points("collinear", sets)}})->parametrise(robot),
                         doctest::Contains("system has rank 3"), InputError);
  }
  SUBCASE("coplanar") {
    sets[4].clear();
    for (int k = 0; k < 9; ++k) sets[4].push_back(Vector3(0.1 * (k % 3), 0.07 * (k / 3) + 0.01 * k * k, 0));
    CHECK_THROWS_WITH_AS(make_model("cloud", {{"points", write_points("coplanar", sets)}})->parametrise(robot),
                         doctest::Contains("model cloud: link 'link5' cannot be represented by its 9 points"), InputError);
    CHECK_THROWS_WITH_AS(make_model("cloud", {{"points", write_points("coplanar", sets)}})->parametrise(robot),
                         doctest::Contains("system has rank 6"), InputError);
  }
  SUBCASE("no points") {
    sets[0].clear();
    CHECK_THROWS_WITH_AS(make_model("cloud", {{"points", write_points("none", sets)}})->parametrise(robot),
                         doctest::Contains("model cloud: link 'link1' cannot be represented by its 0 points"), InputError);
  }
}

TEST_CASE("cloud and counterweight: point file errors name the file, line and field") {
  const Robot robot = default_robot();
  const auto dir = test::fresh_directory("models_files");
  const auto attempt = [&](const std::string& text) {
    const std::string path = (dir / "p.yaml").string();
    test::write_file(path, text);
    make_model("cloud", {{"points", path}})->parametrise(robot);
  };
  const std::string four_more = "  - points: []\n  - points: []\n  - points: []\n  - points: []\n";
  CHECK_THROWS_WITH_AS(attempt("links:\n  - points:\n      - [0, 0, 0]\n      - [0, 0, x]\n"),
                       doctest::Contains("p.yaml:4: links[0].points[1][2]: expected a number, got 'x'"), InputError);
  CHECK_THROWS_WITH_AS(attempt("links:\n  - poinst: []\n"),
                       doctest::Contains("p.yaml:2: links[0].poinst: unknown field (did you mean 'points'?)"), InputError);
  CHECK_THROWS_WITH_AS(attempt("links:\n  - points: [[0, 0]]\n"),
                       doctest::Contains("p.yaml:2: links[0].points[0]: expected a list of three numbers"), InputError);
  CHECK_THROWS_WITH_AS(attempt("link:\n  - points: []\n"), doctest::Contains("p.yaml:1: link: unknown field"), InputError);
  CHECK_THROWS_WITH_AS(attempt("links: [\n"), doctest::Contains("p.yaml:"), InputError);
  CHECK_THROWS_WITH_AS(attempt("links:\n  - points: [[0, 0, 0]]\n"),
                       doctest::Contains("p.yaml:2: links: 1 entries, but the robot"), InputError);
  CHECK_THROWS_WITH_AS(attempt("links:\n  - points: [[0, 0, 0]]\n  - name: arm\n    points: []\n" + four_more),
                       doctest::Contains("p.yaml:3: links[1].name: 'arm', but the robot's link 2 is 'link2'"), InputError);
  CHECK_THROWS_WITH_AS(make_model("cloud", {{"points", (dir / "missing.yaml").string()}}),
                       doctest::Contains("missing.yaml"), InputError);
  CHECK_THROWS_WITH_AS(make_model("cloud"), doctest::Contains("model cloud: option points is required"), OptionError);
  CHECK_THROWS_WITH_AS(make_model("counterweight", {{"budget", "1"}, {"mounts", (dir / "missing.yaml").string()}}),
                       doctest::Contains("missing.yaml"), InputError);
  // The kernel's reader: a duplicate key, a device and a directory are refused in mounts files too.
  test::write_file(dir / "twice.yaml", "links:\n  - points: []\n    points: [[0, 0, 0]]\n");
  CHECK_THROWS_WITH_AS(make_model("counterweight", {{"budget", "1"}, {"mounts", (dir / "twice.yaml").string()}}),
                       doctest::Contains("twice.yaml:3: links[0].points: duplicate key 'points' (first given at line 2)"),
                       InputError);
  CHECK_THROWS_WITH_AS(make_model("counterweight", {{"budget", "1"}, {"mounts", "/dev/zero"}}),
                       "model counterweight: /dev/zero: is not a regular file (a device, FIFO or socket); expected a "
                       "point file",
                       InputError);
  CHECK_THROWS_WITH_AS(make_model("cloud", {{"points", dir.string()}}), doctest::Contains(": is a directory"), InputError);
}

TEST_CASE("counterweight: added masses in [0, budget], the budget as linear constraints, the start at zero") {
  const Robot robot = default_robot();
  const auto model = make_model("counterweight", {{"mounts", example(kMounts)}, {"budget", "1,2,3,4,5,6"}});
  const Parametrisation p = model->parametrise(robot);
  // The example mounts: none on links 1, 4, 5, 6; three on link 2, two on link 3.
  REQUIRE(p.variable_count() == 5);
  CHECK(p.start.isZero(0));
  CHECK(p.offset == robot.inertial_parameters());
  CHECK((p.lower.array() == 0).all());
  CHECK(p.upper == Vector((Vector(5) << 2, 2, 2, 3, 3).finished()));
  REQUIRE(p.linear.count() == 2);
  CHECK(p.linear.matrix == Matrix((Matrix(2, 5) << 1, 1, 1, 0, 0, 0, 0, 0, 1, 1).finished()));
  CHECK(std::isinf(p.linear.lower[0]));
  CHECK(p.linear.upper == Vector((Vector(2) << 2, 3).finished()));
  CHECK(p.linear.names[0] == "link2 added mass budget");
  // Each column is a unit point mass at its mount, on its own link's rows.
  CHECK((Matrix(p.map).col(0).segment<10>(10) - point_parameters(1, Vector3(-0.632, 0, -0.149))).norm() < 1e-15);
  CHECK(Matrix(p.map).col(0).segment<10>(0).isZero(0));
  CHECK((Matrix(p.map).col(4).segment<10>(20) - point_parameters(1, Vector3(-0.02, 0, -0.25))).norm() < 1e-15);
  // One value for every link.
  const Parametrisation one = make_model("counterweight", {{"mounts", example(kMounts)}, {"budget", "2.5"}})->parametrise(robot);
  CHECK((one.upper.array() == 2.5).all());
  CHECK((one.linear.upper.array() == 2.5).all());
  // Bad budgets and missing options.
  CHECK_THROWS_WITH_AS(make_model("counterweight", {{"mounts", example(kMounts)}}),
                       doctest::Contains("model counterweight: option budget is required"), OptionError);
  CHECK_THROWS_WITH_AS(make_model("counterweight", {{"budget", "1"}}),
                       doctest::Contains("model counterweight: option mounts is required"), OptionError);
  CHECK_THROWS_WITH_AS(make_model("counterweight", {{"mounts", example(kMounts)}, {"budget", "1,-2"}}),
                       doctest::Contains("model counterweight: option budget=1,-2 is invalid: out of range: -2 is not in [0, 1e+06]"), OptionError);
  CHECK_THROWS_WITH_AS(make_model("counterweight", {{"mounts", example(kMounts)}, {"budget", "kg"}}),
                       doctest::Contains("model counterweight: option budget=kg is invalid"), OptionError);
  CHECK_THROWS_WITH_AS(make_model("counterweight", {{"mounts", example(kMounts)}, {"budget", "1,2,3,4"}})->parametrise(robot),
                       "model counterweight: option budget=1,2,3,4 is invalid: expected one value or one per link (6), got 4",
                       OptionError);
  CHECK_THROWS_WITH_AS(make_model("counterweight", {{"mounts", example(kMounts)}, {"budget", "1"}, {"nonnegative", "true"}}),
                       doctest::Contains("model counterweight: unknown option 'nonnegative'"), OptionError);
}

TEST_CASE("models: options are declared with help text; bad values are OptionErrors naming the plugin and option") {
  const PluginRegistry registry;
  for (const char* name : {"eightpoint", "fourpoint", "cloud", "counterweight"}) {
    INFO(name);
    const PluginEntry entry = registry.find(PluginKind::model, name);
    CHECK(!entry.info.summary.empty());
    REQUIRE(!entry.info.options.empty());
    for (const OptionSpec& option : entry.info.options) CHECK(option.help.size() > 20);
  }
  for (const std::string name : {"sevenpoint", "eightpoint", "fourpoint", "cloud"}) {
    INFO(name);
    OptionAssignments base;
    if (name == "cloud") base.emplace_back("points", example(kGrid));
    const auto with = [&](const char* key, const char* value) {
      OptionAssignments options = base;
      options.emplace_back(key, value);
      return options;
    };
    CHECK_THROWS_WITH_AS(make_model(name, with("nonnegative", "maybe")),
                         doctest::Contains(("model " + name + ": option nonnegative=maybe is invalid").c_str()), OptionError);
    CHECK_THROWS_WITH_AS(make_model(name, with("mass_min_factor", "0")),
                         doctest::Contains(("model " + name + ": option mass_min_factor=0 is invalid: out of range").c_str()), OptionError);
    CHECK_THROWS_WITH_AS(make_model(name, with("mass_max_factor", "0.5")),
                         doctest::Contains(("model " + name + ": option mass_max_factor (0.5) must be >= mass_min_factor").c_str()),
                         OptionError);
    CHECK_THROWS_WITH_AS(make_model(name, with("mass_factor", "2")),
                         doctest::Contains(("model " + name + ": unknown option 'mass_factor'").c_str()), OptionError);
  }
  const test::CommandResult listed = test::run_cli("plugins");
  CHECK(listed.exit_code == 0);
  for (const char* line : {"model eightpoint", "model fourpoint", "model cloud", "model counterweight", "option points (string",
                           "option mounts (string", "option budget (real list"})
    CHECK(listed.output.find(line) != std::string::npos);
}

TEST_CASE("models: point-set models with signed masses suggest nonnegative=true as their realizable variant") {
  for (const std::string name : {"sevenpoint", "eightpoint", "fourpoint", "cloud"}) {
    INFO(name);
    OptionAssignments options;
    if (name == "cloud") options.emplace_back("points", example(kGrid));
    const auto variant = make_model(name, options)->realizable_variant();
    REQUIRE(variant.has_value());
    CHECK(variant->option == "nonnegative");
    CHECK(variant->value == "true");
    options.emplace_back("nonnegative", "yes");  // the Options boolean rule, not == "true"
    CHECK_FALSE(make_model(name, options)->realizable_variant().has_value());
  }
  // Non-negative by construction: nothing to suggest.
  CHECK_FALSE(make_model("counterweight", {{"mounts", example(kMounts)}, {"budget", "2.5"}})->realizable_variant().has_value());
  CHECK_FALSE(make_model("density", {{"region", "paper_box"}})->realizable_variant().has_value());
}

// Full solves on the PUMA with the paper's job (eq. 28 trajectory, rms with weights 0.5/0.5).
// The values are recorded in docs/plugins.md, Models.

TEST_CASE("eightpoint: ipopt and slsqp agree, at sevenpoint's optimum 394.597114 with signed masses") {
  const double seven = solve("sevenpoint", {}, "ipopt").optimized_objective;
  const auto [ipopt, slsqp] = both_solvers("eightpoint", {});
  CHECK(ipopt.original_objective == doctest::Approx(476.5806).epsilon(1e-6));
  CHECK(ipopt.optimized_objective == doctest::Approx(seven).epsilon(1e-8));
  CHECK(ipopt.optimized_objective == doctest::Approx(394.597114).epsilon(1e-8));
  CHECK(ipopt.pinned_directions == 8);  // sevenpoint's 2 and one redundant mass per link
  // Non-negative: the eighth vertex enlarges the reachable cone, so the realizable optimum can
  // only be lower than sevenpoint's (411.35).
  const double seven_nonnegative = solve("sevenpoint", {{"nonnegative", "true"}}, "ipopt").optimized_objective;
  const auto [ipopt_nn, slsqp_nn] = both_solvers("eightpoint", {{"nonnegative", "true"}});
  CHECK(ipopt_nn.all_realizable());
  CHECK(slsqp_nn.all_realizable());
  CHECK(ipopt_nn.optimized_objective <= seven_nonnegative * (1 + 1e-9));
  CHECK(ipopt_nn.optimized_objective == doctest::Approx(407.511399).epsilon(1e-7));
}

TEST_CASE("fourpoint: ipopt and slsqp agree on the PUMA, signed and non-negative") {
  const auto [ipopt, slsqp] = both_solvers("fourpoint", {});
  CHECK(ipopt.original_objective == doctest::Approx(476.5806).epsilon(1e-6));
  CHECK(ipopt.optimized_objective == doctest::Approx(396.854142).epsilon(1e-7));
  const auto [ipopt_nn, slsqp_nn] = both_solvers("fourpoint", {{"nonnegative", "true"}});
  CHECK(ipopt_nn.all_realizable());
  CHECK(slsqp_nn.summary.x.minCoeff() > -1e-9);
  CHECK(ipopt_nn.optimized_objective == doctest::Approx(409.365265).epsilon(1e-7));
}

TEST_CASE("cloud: ipopt and slsqp agree on sevenpoint's vertices (394.597114) and on the example grid") {
  const Robot robot = default_robot();
  const auto seven = make_model("sevenpoint");
  const Parametrisation seven_p = seven->parametrise(robot);
  PointSets vertices;
  for (Index i = 0; i < robot.joint_count(); ++i) {
    auto& v = vertices.emplace_back();
    for (const PointMass& point : seven->point_masses(seven_p.start, i)) v.push_back(point.position);
  }
  const auto [ipopt, slsqp] = both_solvers("cloud", {{"points", write_points("solve7", vertices)}});
  CHECK(ipopt.optimized_objective == doctest::Approx(394.597114).epsilon(1e-8));
  // The example grid, 27 points per link, non-negative (realizable) masses.
  const auto [ipopt_grid, slsqp_grid] = both_solvers("cloud", {{"points", example(kGrid)}, {"nonnegative", "true"}});
  CHECK(ipopt_grid.all_realizable());
  CHECK(ipopt_grid.optimized_objective == doctest::Approx(406.566392).epsilon(1e-6));
}

TEST_CASE("counterweight: ipopt and slsqp agree; the budget binds at 5 kg, not at 40 kg; with z of eq. (29a) no mass pays") {
  const OptionAssignments moments{{"force_weight", "0"}, {"moment_weight", "1"}};
  const auto options = [](const char* budget) {
    return OptionAssignments{{"mounts", example(kMounts)}, {"budget", budget}};
  };
  // Minimising the sum of RMS moments: the 5 kg budget is spent behind joint 2.
  const auto [ipopt, slsqp] = both_solvers("counterweight", options("5"), moments, 0, 1);
  CHECK(ipopt.original_objective == doctest::Approx(168.7889).epsilon(1e-6));
  CHECK(ipopt.optimized_objective == doctest::Approx(147.136485).epsilon(1e-7));
  CHECK(ipopt.summary.x.minCoeff() > -1e-7);
  CHECK(ipopt.summary.x.sum() == doctest::Approx(5).epsilon(1e-6));
  // The signed seven-point redesign of the same objective does far better: counterweights sit
  // between the original robot and a redesign.
  const double redesign = solve("sevenpoint", {}, "ipopt", {}, moments).optimized_objective;
  CHECK(redesign < ipopt.optimized_objective);
  // 40 kg is more than the optimum uses: the budget is inactive and the optimum interior.
  const auto [ipopt40, slsqp40] = both_solvers("counterweight", options("40"), moments, 0, 1);
  CHECK(ipopt40.summary.x.sum() < 39);
  CHECK(ipopt40.optimized_objective < ipopt.optimized_objective);
  CHECK(ipopt40.optimized_objective == doctest::Approx(89.719478).epsilon(1e-7));
  // With the paper's weights (0.5, 0.5) every added kilogram raises the RMS forces more than it
  // lowers the moments: the optimum is the original robot.
  const auto [ipopt_z, slsqp_z] = both_solvers("counterweight", options("5"));
  CHECK(ipopt_z.optimized_objective == doctest::Approx(476.580555).epsilon(1e-9));
  CHECK(ipopt_z.summary.x.cwiseAbs().maxCoeff() < 1e-6);
  CHECK(slsqp_z.summary.x.cwiseAbs().maxCoeff() < 1e-6);
}

// A cloud file of `count` points per link on a grid of 13 x 13 x ... (rank 10 for count >= 27).
std::filesystem::path cloud_file(const std::string& name, int count) {
  const auto dir = test::fresh_directory("models_" + name);
  std::string text = "links:\n";
  for (int link = 0; link < 6; ++link) {
    text += "  - points: [";
    for (int k = 0; k < count; ++k)
      text += fmt::format("{}[{}, {}, {}]", k ? ", " : "", 0.01 * (k % 13) - 0.06, 0.01 * (k / 13 % 13) - 0.06,
                          0.01 * (k / 169) - 0.06);
    text += "]\n";
  }
  test::write_file(dir / "points.yaml", text);
  return dir / "points.yaml";
}

TEST_CASE("cloud: 2000 points per link runs: objectives work on the inertial parameters") {
  // 12000 variables: before, rms held 12 Gram matrices of 12001^2 doubles (13 GiB) and was
  // refused (InputError); now its Grams are 61^2 and the unbounded variables reduce to at most
  // 60. (Ipopt ends this signed-mass problem in Restoration_Failed, as on the 27-point grid: a
  // known limitation of the signed cloud, not of its size.)
  const auto big = cloud_file("cloud_2000", 2000);
  const auto start = std::chrono::steady_clock::now();
  const OptimizationResult r = solve("cloud", {{"points", big.string()}}, "ipopt");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  INFO(r.summary.brief() << "; " << r.certificate.describe());
  CHECK(r.variable_count == 12000);
  CHECK(r.pinned_directions >= 12000 - 60);
  CHECK(r.optimized_objective < r.original_objective);
  CHECK(direct_z(r.optimized_rms) == doctest::Approx(r.optimized_objective).epsilon(1e-9));
  CHECK(seconds < 60);  // measured: about 2 s of solve
  std::filesystem::remove_all(big.parent_path());
}

TEST_CASE("cloud: 2040 non-negative points: lifted Ipopt, and a valid bound over the inertial parameters (kLargeCertificate)") {
  const auto file = cloud_file("cloud_large", 340);  // bounded: not reduced, above kLargeCertificate
  OptimizationRequest request = test::paper_request("cloud", "rms", "ipopt");
  request.model_options = {{"points", file.string()}, {"nonnegative", "true"}};
  request.trajectory = cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, 3.14159, 10}), 101);
  const OptimizationResult lifted = optimize(PluginRegistry(), request);  // auto: lifted
  // The same optimum from the `variables` formulation (dense Hessian) is checked on 162 variables
  // below; here it took 50 s of the suite (2040^2 Hessian), so the optimum rests on the
  // certificate and the value on direct Newton-Euler.
  INFO(lifted.summary.brief() << "; " << lifted.certificate.describe());
  REQUIRE(lifted.variable_count == 2040);
  CHECK(lifted.solver_status == SolverStatus::converged);
  // The bound over phi: the minorant's linearisation minimised exactly over the box and each
  // link's mass row (Frank-Wolfe), at a point Ipopt found with exact bounds (lifted form): valid
  // and tight (it was 0.15 when the remainders went to the bounds' multipliers).
  INFO("gap " << lifted.certificate.gap);
  CHECK(lifted.certificate.available);
  CHECK(lifted.certificate.lower_bound <= lifted.optimized_objective * (1 + 1e-12));
  CHECK(lifted.certificate.certified());
  CHECK(lifted.summary.status == SolverStatus::converged);
  CHECK(direct_z(lifted.optimized_rms) == doctest::Approx(lifted.optimized_objective).epsilon(1e-9));

  // The same problem over a working set (ipopt's working_set, auto from 10 000 variables): the
  // points that start empty stay out of Ipopt's KKT system until their reduced costs ask for
  // them; the optimum is the full solve's and is certified over all the variables.
  request.solver_options = {{"working_set", "on"}};
  const OptimizationResult rounds = optimize(PluginRegistry(), request);
  INFO(rounds.summary.brief() << "; " << rounds.certificate.describe());
  CHECK(rounds.summary.message.find("Working set: ") != std::string::npos);
  CHECK(rounds.summary.message.find("solved over all the variables instead") == std::string::npos);
  CHECK(rounds.certificate.certified());
  CHECK(rounds.summary.status == SolverStatus::converged);
  CHECK(rounds.optimized_objective == doctest::Approx(lifted.optimized_objective).epsilon(1e-8));
  std::filesystem::remove_all(file.parent_path());
}

TEST_CASE("cloud: 12000 non-negative points: lifted Ipopt certifies in seconds (QAMD, exact bounds)") {
  // 2000 points per link: with MUMPS's automatic ordering this ran > 15 min; with Ipopt's bound
  // relaxation the points pushed back onto their bounds left the design 4.3e-6 above its bound.
  const auto file = cloud_file("cloud_12000", 2000);
  OptimizationRequest request = test::paper_request("cloud", "rms", "ipopt");
  request.model_options = {{"points", file.string()}, {"nonnegative", "true"}};
  request.trajectory = cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, 3.14159, 10}), 101);
  const auto start = std::chrono::steady_clock::now();
  const OptimizationResult r = optimize(PluginRegistry(), request);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  INFO(r.summary.brief() << "; " << r.certificate.describe());
  REQUIRE(r.variable_count == 12000);
  CHECK(r.certificate.certified());
  CHECK(r.summary.status == SolverStatus::converged);
  CHECK(seconds < 120);  // measured: about 3 s
  std::filesystem::remove_all(file.parent_path());
}

TEST_CASE("cloud: Ipopt's lifted formulation (phi as variables) reaches the same certified optimum as the direct one") {
  // 27 non-negative points per link: 162 bounded variables, more than phi's 60, so auto is lifted.
  const OptionAssignments model{{"points", test::source_path("plugins/models/cloud/puma560_grid.yaml")},
                                {"nonnegative", "true"}};
  for (const char* objective : {"rms", "max"}) {
    OptimizationRequest request = test::paper_request("cloud", objective, "ipopt");
    request.model_options = model;
    request.trajectory = cycloidal_trajectory(std::vector<CycloidalJoint>(6, {0, 3.14159, 10}), 101);
    request.solver_options = {{"formulation", "lifted"}};
    const OptimizationResult lifted = optimize(PluginRegistry(), request);
    request.solver_options = {{"formulation", "variables"}};
    const OptimizationResult direct = optimize(PluginRegistry(), request);
    INFO(objective << ": lifted " << lifted.summary.brief() << " " << lifted.certificate.describe() << "; variables "
                   << direct.summary.brief());
    CHECK(lifted.summary.status == SolverStatus::converged);
    CHECK(direct.summary.status == SolverStatus::converged);
    CHECK(lifted.optimized_objective == doctest::Approx(direct.optimized_objective).epsilon(1e-7));
    CHECK(lifted.summary.constraint_violation < 1e-6);
  }
}

