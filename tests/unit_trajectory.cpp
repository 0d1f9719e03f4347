#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/dynamics.hpp>
#include <cfw/trajectory.hpp>

#include <doctest/doctest.h>

#include <fmt/format.h>

#include <Eigen/LU>

#include <cmath>
#include <numbers>
#include <random>

using namespace cfw;

namespace {

// i (i-1) ... (i-d+1): the d-th derivative of x^i is that times x^(i-d).
double falling(int i, int d) {
  double product = 1;
  for (int k = 0; k < d; ++k) product *= i - k;
  return product;
}

// The least-squared-jerk path through vias built independently of cfw: a quintic in t - t0 plus
// truncated fifth powers (t - t_k)_+^5 at the inner vias (each continuous up to the fourth
// derivative there), fitted densely to the vias and to rest at both ends.
class TruncatedPowerSpline {
 public:
  TruncatedPowerSpline(std::vector<double> times, const std::vector<double>& positions) : times_(std::move(times)) {
    const Index n = static_cast<Index>(times_.size());
    Matrix system(n + 4, n + 4);
    Vector rhs = Vector::Zero(n + 4);
    for (Index k = 0; k < n; ++k) {
      system.row(k) = basis(times_[k], 0);
      rhs[k] = positions[k];
    }
    system.row(n) = basis(times_.front(), 1);
    system.row(n + 1) = basis(times_.front(), 2);
    system.row(n + 2) = basis(times_.back(), 1);
    system.row(n + 3) = basis(times_.back(), 2);
    coefficients_ = system.fullPivLu().solve(rhs);
  }
  // The d-th derivative at t.
  double operator()(double t, int d) const { return basis(t, d).dot(coefficients_); }

 private:
  Eigen::RowVectorXd basis(double t, int d) const {
    const Index inner = static_cast<Index>(times_.size()) - 2;
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(6 + inner);
    for (int i = d; i < 6; ++i) row[i] = falling(i, d) * std::pow(t - times_.front(), i - d);
    for (Index k = 0; k < inner; ++k)
      if (t > times_[k + 1]) row[6 + k] = falling(5, d) * std::pow(t - times_[k + 1], 5 - d);
    return row;
  }
  std::vector<double> times_;
  Vector coefficients_;
};

// Gaussian samples that are the same with every standard library (Box-Muller on mt19937's
// specified output; std::normal_distribution is implementation-defined).
class Gaussian {
 public:
  explicit Gaussian(unsigned seed) : rng_(seed) {}
  double operator()() {
    const double u1 = (rng_() + 0.5) / 4294967296.0;
    const double u2 = (rng_() + 0.5) / 4294967296.0;
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }

 private:
  std::mt19937 rng_;
};

double rms(const Matrix& m) { return std::sqrt(m.squaredNorm() / static_cast<double>(m.size())); }

}  // namespace

TEST_CASE("trajectory: the default is eq. (28), 0 to 180 degrees in 10 s, 1001 samples") {
  const Trajectory t = default_trajectory(6);
  REQUIRE(t.sample_count() == 1001);
  CHECK(t.time[1000] == 10.0);
  CHECK(t.q(0, 3) == 0.0);
  CHECK(t.q(1000, 3) == doctest::Approx(std::numbers::pi).epsilon(1e-14));
  CHECK(t.q(500, 0) == doctest::Approx(std::numbers::pi / 2).epsilon(1e-14));
  CHECK(t.qd(500, 0) == doctest::Approx(2 * std::numbers::pi / 10).epsilon(1e-14));  // peak speed 2 dtheta / T
  CHECK(t.qdd(250, 0) == doctest::Approx(std::numbers::pi / 10 * 2 * std::numbers::pi / 10).epsilon(1e-14));
}

TEST_CASE("trajectory: spline differentiation recovers velocities and accelerations of sampled positions") {
  const Trajectory exact = cycloidal_trajectory({{0, std::numbers::pi, 10}, {0.3, -1.0, 10}}, 2001);
  Matrix qd, qdd;
  differentiate_by_spline(exact.time, exact.q, qd, qdd);
  CHECK((qd - exact.qd).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((qdd - exact.qdd).cwiseAbs().maxCoeff() < 1e-4);
  // Cubic polynomials are reproduced exactly by a not-a-knot spline, on uneven samples too.
  Vector time(7);
  time << 0, 0.1, 0.35, 0.4, 0.9, 1.3, 2.0;
  const Matrix q = (1 - 2 * time.array() + 0.5 * time.array().square() + 0.25 * time.array().cube()).matrix();
  differentiate_by_spline(time, q, qd, qdd);
  const Vector expected_qd = (-2 + time.array() + 0.75 * time.array().square()).matrix();
  const Vector expected_qdd = (1 + 1.5 * time.array()).matrix();
  CHECK((qd.col(0) - expected_qd).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((qdd.col(0) - expected_qdd).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("trajectory: files, and their errors with file, line and field") {
  const auto dir = test::fresh_directory("trajectory");
  SUBCASE("CSV of positions") {
    const Trajectory exact = cycloidal_trajectory({{0, 1, 2}, {0, -1, 2}}, 401);
    std::string csv = "time,q1,q2\n";
    for (Index s = 0; s < exact.sample_count(); ++s)
      csv += fmt::format("{:.17g},{:.17g},{:.17g}\n", exact.time[s], exact.q(s, 0), exact.q(s, 1));
    test::write_file(dir / "t.csv", csv);
    const Trajectory loaded = load_trajectory((dir / "t.csv").string(), 2);
    CHECK(loaded.sample_count() == 401);
    CHECK((loaded.qdd - exact.qdd).cwiseAbs().maxCoeff() < 1e-3);
  }
  SUBCASE("CSV with derivative columns is taken as given") {
    test::write_file(dir / "d.csv", "0,0,1,2\n1,1,1,2\n2,2,1,2\n3,3,1,2\n");
    const Trajectory loaded = load_trajectory((dir / "d.csv").string(), 1);
    CHECK(loaded.qdd(2, 0) == 2.0);
  }
  SUBCASE("CSV errors") {
    test::write_file(dir / "back.csv", "0,0\n1,1\n1,2\n3,3\n");
    CHECK_THROWS_WITH_AS(load_trajectory((dir / "back.csv").string(), 1),
                         doctest::Contains("back.csv:3: time must increase strictly (1 after 1)"), InputError);
    test::write_file(dir / "cols.csv", "0,0,0\n1,1,1\n");
    CHECK_THROWS_WITH_AS(load_trajectory((dir / "cols.csv").string(), 1),
                         doctest::Contains("cols.csv:1: expected 2 columns (time,q1..q1) or 4"), InputError);
    test::write_file(dir / "nan.csv", "0,0\n1,nan\n");
    CHECK_THROWS_WITH_AS(load_trajectory((dir / "nan.csv").string(), 1),
                         doctest::Contains("nan.csv:2: column 2: value must be finite, got 'nan'"), InputError);
    test::write_file(dir / "text.csv", "time,q1\n0,0\n1,x\n");
    CHECK_THROWS_WITH_AS(load_trajectory((dir / "text.csv").string(), 1),
                         doctest::Contains("text.csv:3: column 2: expected a number, got 'x'"), InputError);
  }
  SUBCASE("CSV header: only its documented names, columns by joint name in any order") {
    // Each first row below used to be taken for a header and dropped without a word.
    for (const auto& [first, message] :
         {std::pair{"zero,0,0\n", "f.csv:1: column 1: expected a number, got 'zero' (a header line starts with 'time')"},
          std::pair{"-1,1e999,0\n", "f.csv:1: column 2: value out of the range of doubles, got '1e999'"},
          std::pair{"-1,0x10,0\n", "f.csv:1: column 2: expected a number, got '0x10'"}}) {
      test::write_file(dir / "f.csv", std::string(first) + "1,0,0\n2,0,0\n3,0,0\n4,0,0\n");
      CHECK_THROWS_WITH_AS(load_trajectory((dir / "f.csv").string(), 2), doctest::Contains(message), InputError);
    }
    const std::vector<std::string> names{"shoulder", "elbow"};
    test::write_file(dir / "named.csv", "time,elbow,shoulder\n0,0,1\n1,1,3\n2,4,5\n3,9,7\n");
    test::write_file(dir / "plain.csv", "0,1,0\n1,3,1\n2,5,4\n3,7,9\n");
    const Trajectory named = load_trajectory((dir / "named.csv").string(), 2, names);
    const Trajectory plain = load_trajectory((dir / "plain.csv").string(), 2, names);
    CHECK(named.q == plain.q);
    CHECK(named.qdd == plain.qdd);
    test::write_file(dir / "derivatives.csv", "time,qdd_elbow,qd2,elbow,q1,qd_shoulder,qdd1\n0,6,5,4,3,2,1\n1,6,5,4,3,2,1\n"
                                              "2,6,5,4,3,2,1\n3,6,5,4,3,2,1\n");
    const Trajectory derivatives = load_trajectory((dir / "derivatives.csv").string(), 2, names);
    CHECK(derivatives.q.row(0) == Eigen::RowVector2d(3, 4));
    CHECK(derivatives.qd.row(0) == Eigen::RowVector2d(2, 5));
    CHECK(derivatives.qdd.row(0) == Eigen::RowVector2d(1, 6));
    const auto error = [&](const std::string& text) {
      test::write_file(dir / "h.csv", text);
      try {
        load_trajectory((dir / "h.csv").string(), 2, names);
      } catch (const InputError& e) {
        return std::string(e.what());
      }
      return std::string("accepted");
    };
    CHECK(error("time,q1,wrist\n0,0,0\n") ==
          (dir / "h.csv").string() + ":1: column 3: 'wrist' is not a column name: expected time, then q1..q2 or the joint "
                                     "names (shoulder, elbow, ...), then optionally qd1..qd2 and qdd1..qdd2 (or qd_<joint>, "
                                     "qdd_<joint>)");
    CHECK(error("time,q1,shoulder\n0,0,0\n") ==
          (dir / "h.csv").string() + ":1: column 3: 'shoulder' is the same joint and quantity as column 2 ('q1')");
    CHECK(error("time,qd1,qd2\n0,0,0\n") ==
          (dir / "h.csv").string() + ":1: column 2: 'qd1' is not a column name: expected time, then q1..q2 or the joint "
                                     "names (shoulder, elbow, ...), then optionally qd1..qd2 and qdd1..qdd2 (or qd_<joint>, "
                                     "qdd_<joint>)");
    CHECK(error("time,q1\n0,0\n") ==
          (dir / "h.csv").string() + ":1: header: expected 3 columns (time,q1..q2) or 7 (with velocities and accelerations), got 2");
    CHECK(error("time,q1,q2\n0,0,0,1,1,1,1\n") == (dir / "h.csv").string() + ":2: 7 columns, but the header has 3");
  }
  SUBCASE("YAML cycloidal") {
    test::write_file(dir / "c.yaml", "type: cycloidal\nsamples: 11\nperiod: 2\nend: 90\n");
    const Trajectory loaded = load_trajectory((dir / "c.yaml").string(), 3);
    CHECK(loaded.sample_count() == 11);
    CHECK(loaded.q(10, 2) == doctest::Approx(std::numbers::pi / 2).epsilon(1e-14));
    test::write_file(dir / "bad.yaml", "type: cycloidal\nsamples: 11\njoints:\n  - {start: 0, ende: 3}\n");
    CHECK_THROWS_WITH_AS(load_trajectory((dir / "bad.yaml").string(), 1),
                         doctest::Contains("bad.yaml:4: joints[0].ende: unknown field (did you mean 'end'?)"),
                         InputError);
    test::write_file(dir / "count.yaml", "type: cycloidal\njoints:\n  - {end: 3}\n");
    CHECK_THROWS_WITH_AS(load_trajectory((dir / "count.yaml").string(), 2),
                         doctest::Contains("count.yaml:3: joints: expected a list of 2 entries"), InputError);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("trajectory: quintic point to point against its closed form") {
  // Joint 1 moves 0.2 -> 1.4 in 2 s and then rests; joint 2 moves 0 -> -1 in 4 s. Samples 0.01 s apart.
  const Trajectory t = quintic_trajectory({{0.2, 1.4, 2}, {0, -1, 4}}, 401);
  REQUIRE(t.sample_count() == 401);
  CHECK(t.time[400] == 4.0);
  const double starts[] = {0.2, 0}, spans[] = {1.2, -1}, durations[] = {2, 4};
  for (Index j = 0; j < 2; ++j) {
    const double T = durations[j], d = spans[j];
    for (Index s = 0; s < t.sample_count(); ++s) {
      // The closed form, expanded (cfw evaluates it factored); at rest after T.
      const double x = std::min(t.time[s] / T, 1.0), moving = t.time[s] <= T ? 1 : 0;
      const double q = starts[j] + d * (10 * std::pow(x, 3) - 15 * std::pow(x, 4) + 6 * std::pow(x, 5));
      const double qd = moving * d / T * (30 * x * x - 60 * std::pow(x, 3) + 30 * std::pow(x, 4));
      const double qdd = moving * d / (T * T) * (60 * x - 180 * x * x + 120 * std::pow(x, 3));
      CHECK(std::abs(t.q(s, j) - q) < 1e-13);
      CHECK(std::abs(t.qd(s, j) - qd) < 1e-13);
      CHECK(std::abs(t.qdd(s, j) - qdd) < 1e-13);
    }
  }
  // Boundary conditions: the end values, zero velocity and acceleration at both ends.
  for (const Index s : {Index{0}, Index{200}}) {
    CHECK(t.q(s, 0) == doctest::Approx(s == 0 ? 0.2 : 1.4).epsilon(1e-15));
    CHECK(std::abs(t.qd(s, 0)) < 1e-15);
    CHECK(std::abs(t.qdd(s, 0)) < 1e-15);
  }
  CHECK(t.q(400, 1) == doctest::Approx(-1).epsilon(1e-15));
  CHECK(std::abs(t.qd(400, 1)) < 1e-15);
  CHECK(std::abs(t.qdd(400, 1)) < 1e-15);
  CHECK(t.q(300, 0) == 1.4);  // resting at the end value
  CHECK(t.qd(300, 0) == 0.0);
  CHECK(t.qdd(300, 0) == 0.0);
  CHECK(t.qd(100, 0) == doctest::Approx(15.0 / 8 * 1.2 / 2).epsilon(1e-14));  // peak speed 15/8 dq/T
  // Velocity and acceleration are the derivatives of the positions: central differences, whose
  // errors dt^2/6 max|q'''| and dt^2/6 max|q''''| are 1.6e-5 and 2.3e-5 for joint 2.
  for (Index s = 1; s < 400; ++s) {
    CHECK(std::abs((t.q(s + 1, 1) - t.q(s - 1, 1)) / 0.02 - t.qd(s, 1)) < 1.7e-5);
    CHECK(std::abs((t.qd(s + 1, 1) - t.qd(s - 1, 1)) / 0.02 - t.qdd(s, 1)) < 2.4e-5);
  }
}

TEST_CASE("trajectory: a via path passes through its vias with continuous acceleration") {
  const std::vector<double> times{0, 1, 2.5, 4}, positions{0, 1, -0.5, 0.3};
  // Joint 2 waits until 0.5 s; joint 3 has just two vias.
  const std::vector<ViaJoint> vias{{times, positions}, {{0.5, 1.5, 3}, {0, 2, 1}}, {{0, 3}, {1, -1}}};
  const double dt = 1e-3;
  const Trajectory t = via_trajectory(vias, 4001);
  REQUIRE(t.sample_count() == 4001);
  CHECK(t.time[4000] == 4.0);
  const auto sample = [&](double time) { return static_cast<Index>(std::lround(time / dt)); };

  SUBCASE("through the vias, at rest at both ends") {
    for (Index j = 0; j < 3; ++j)
      for (std::size_t k = 0; k < vias[j].times.size(); ++k)
        CHECK(t.q(sample(vias[j].times[k]), j) == doctest::Approx(vias[j].positions[k]).scale(1).epsilon(1e-12));
    for (Index j = 0; j < 3; ++j) {
      const Index first = sample(vias[j].times.front()), last = sample(vias[j].times.back());
      CHECK(std::abs(t.qd(first, j)) < 1e-12);
      CHECK(std::abs(t.qdd(first, j)) < 1e-12);
      CHECK(std::abs(t.qd(last, j)) < 1e-12);
      CHECK(std::abs(t.qdd(last, j)) < 1e-12);
    }
    for (Index s = 0; s < sample(0.5); ++s) CHECK((t.q(s, 1) == 0.0 && t.qd(s, 1) == 0.0 && t.qdd(s, 1) == 0.0));
    for (Index s = sample(3) + 1; s <= 4000; ++s)
      CHECK((t.q(s, 2) == t.q(sample(3), 2) && t.qd(s, 2) == 0.0 && t.qdd(s, 2) == 0.0));
  }
  SUBCASE("velocity, acceleration and jerk have equal left and right limits at the inner vias") {
    // Limits from either side by linear extrapolation of the two nearest samples (error O(dt^2));
    // a jump of acceleration at a via would show as a difference of order 1.
    double worst_velocity = 0, worst_acceleration = 0, worst_jerk = 0;
    for (const auto& [joint, time] : std::vector<std::pair<Index, double>>{{0, 1}, {0, 2.5}, {1, 1.5}}) {
      const Index k = sample(time);
      const auto left = [&](const Matrix& m) { return 2 * m(k - 1, joint) - m(k - 2, joint); };
      const auto right = [&](const Matrix& m) { return 2 * m(k + 1, joint) - m(k + 2, joint); };
      worst_velocity = std::max(worst_velocity, std::abs(left(t.qd) - right(t.qd)));
      worst_acceleration = std::max(worst_acceleration, std::abs(left(t.qdd) - right(t.qdd)));
      CHECK(std::abs(left(t.qdd) - t.qdd(k, joint)) < 2e-4);  // measured 8.8e-5: the extrapolation's dt^2 q''''
      // One-sided second-order differences of the acceleration (error O(dt^2)).
      const double jerk_left = (3 * t.qdd(k, joint) - 4 * t.qdd(k - 1, joint) + t.qdd(k - 2, joint)) / (2 * dt);
      const double jerk_right = (-3 * t.qdd(k, joint) + 4 * t.qdd(k + 1, joint) - t.qdd(k + 2, joint)) / (2 * dt);
      worst_jerk = std::max(worst_jerk, std::abs(jerk_left - jerk_right));
    }
    MESSAGE(fmt::format("jumps at the vias: velocity {:.2g}, acceleration {:.2g}, jerk {:.2g}", worst_velocity,
                        worst_acceleration, worst_jerk));
    CHECK(worst_velocity < 1e-6);
    CHECK(worst_acceleration < 1e-5);
    CHECK(worst_jerk < 1e-3);  // the jerk is continuous too (a cubic spline's would jump by order 1)
  }
  SUBCASE("matches an independent construction, and two vias are the quintic profile") {
    double worst = 0;
    for (Index j = 0; j < 2; ++j) {
      const TruncatedPowerSpline independent(vias[j].times, vias[j].positions);
      for (Index s = sample(vias[j].times.front()); s <= sample(vias[j].times.back()); ++s) {
        worst = std::max({worst, std::abs(t.q(s, j) - independent(t.time[s], 0)),
                          std::abs(t.qd(s, j) - independent(t.time[s], 1)),
                          std::abs(t.qdd(s, j) - independent(t.time[s], 2))});
      }
    }
    MESSAGE(fmt::format("largest difference from the truncated-power construction: {:.2g}", worst));
    CHECK(worst < 1e-9);
    const Trajectory quintic = quintic_trajectory({{1, -1, 3}, {0, 0, 4}}, 4001);  // the second joint spans 4 s
    CHECK((t.q.col(2) - quintic.q.col(0)).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((t.qd.col(2) - quintic.qd.col(0)).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((t.qdd.col(2) - quintic.qdd.col(0)).cwiseAbs().maxCoeff() < 1e-12);
  }
}

namespace {

// Two joints' exact motion, with zero acceleration at both ends as the smoothing spline's natural
// ends assume, sampled every 0.01 s over 10 s, and the positions with Gaussian noise of 1e-3.
struct NoisySines {
  Vector time = Vector::LinSpaced(1001, 0, 10);
  Matrix q, qd, qdd, measured;
  explicit NoisySines(double sigma) : q(1001, 2), qd(1001, 2), qdd(1001, 2), measured(1001, 2) {
    const double w1 = 2 * std::numbers::pi / 5, w2 = std::numbers::pi / 10;
    q.col(0) = (w1 * time.array()).sin();
    qd.col(0) = w1 * (w1 * time.array()).cos();
    qdd.col(0) = -w1 * w1 * (w1 * time.array()).sin();
    q.col(1) = 0.3 * (w2 * time.array()).sin() + 0.1 * time.array();
    qd.col(1) = 0.3 * w2 * (w2 * time.array()).cos() + 0.1;
    qdd.col(1) = -0.3 * w2 * w2 * (w2 * time.array()).sin();
    Gaussian noise(20240611);
    for (Index s = 0; s < 1001; ++s)
      for (Index j = 0; j < 2; ++j) measured(s, j) = q(s, j) + sigma * noise();
  }
};

}  // namespace

TEST_CASE("trajectory: a smoothing spline differentiates noisy positions far better than interpolation") {
  const double sigma = 1e-3;
  const NoisySines data(sigma);
  Matrix interpolated_qd, interpolated_qdd;
  differentiate_by_spline(data.time, data.measured, interpolated_qd, interpolated_qdd);
  Matrix smoothed, qd, qdd;
  smooth_by_spline(data.time, data.measured, Vector::Constant(2, sigma), smoothed, qd, qdd);

  const double qd_error = rms(qd - data.qd), qdd_error = rms(qdd - data.qdd);
  const double qd_max = (qd - data.qd).cwiseAbs().maxCoeff(), qdd_max = (qdd - data.qdd).cwiseAbs().maxCoeff();
  const double interpolated_qd_error = rms(interpolated_qd - data.qd);
  const double interpolated_qdd_error = rms(interpolated_qdd - data.qdd);
  MESSAGE(fmt::format(
      "RMS (max) error, smoothing spline: velocity {:.3g} ({:.3g}) rad/s, acceleration {:.3g} ({:.3g}) rad/s^2",
      qd_error, qd_max, qdd_error, qdd_max));
  MESSAGE(fmt::format("RMS error, interpolating spline: velocity {:.3g} rad/s, acceleration {:.3g} rad/s^2",
                      interpolated_qd_error, interpolated_qdd_error));
  MESSAGE(fmt::format("RMS of positions: smoothed - measured {:.4g}, smoothed - exact {:.3g}",
                      rms(smoothed - data.measured), rms(smoothed - data.q)));
  // Bounds: the measured errors (fixed seed) times 1.5. The interpolating spline follows the noise:
  // its errors are 57 and 4660 times larger.
  CHECK(qd_error < 3e-3);     // measured 2.04e-3 rad/s
  CHECK(qdd_error < 1.9e-2);  // measured 1.23e-2 rad/s^2
  CHECK(qd_max < 3e-2);       // measured 1.99e-2, at t = 0 (the ends have data on one side only)
  CHECK(qdd_max < 0.12);      // measured 8.1e-2
  CHECK(interpolated_qd_error > 30 * qd_error);
  CHECK(interpolated_qdd_error > 1000 * qdd_error);
  // The documented meaning of the noise: each joint's RMS residual equals it; and the smoothed
  // positions are closer to the exact ones than the measurements are.
  for (Index j = 0; j < 2; ++j) {
    CHECK(rms(smoothed.col(j) - data.measured.col(j)) == doctest::Approx(sigma).epsilon(1e-6));
    CHECK(rms(smoothed.col(j) - data.q.col(j)) < 0.5 * sigma);
  }
  // Natural ends: g'' = 0 there.
  CHECK(qdd(0, 0) == 0.0);
  CHECK(qdd(1000, 1) == 0.0);
}

TEST_CASE("trajectory: smoothing 0 is interpolation; tiny noise tends to it; a joint at rest stays at rest") {
  const NoisySines data(1e-3);
  Matrix qd, qdd, smoothed, smoothed_qd, smoothed_qdd;
  differentiate_by_spline(data.time, data.measured, qd, qdd);
  smooth_by_spline(data.time, data.measured, Vector::Zero(2), smoothed, smoothed_qd, smoothed_qdd);
  CHECK(smoothed == data.measured);
  CHECK(smoothed_qd == qd);
  CHECK(smoothed_qdd == qdd);
  // Only the joint with noise is smoothed.
  smooth_by_spline(data.time, data.measured, Vector{{0, 1e-3}}, smoothed, smoothed_qd, smoothed_qdd);
  CHECK(smoothed.col(0) == data.measured.col(0));
  CHECK(smoothed_qdd.col(0) == qdd.col(0));
  CHECK(smoothed_qdd.col(1) != qdd.col(1));

  // Noise -> 0 tends to interpolation (through the samples; a natural rather than not-a-knot spline,
  // which differ only near the ends).
  differentiate_by_spline(data.time, data.q, qd, qdd);
  smooth_by_spline(data.time, data.q, Vector::Constant(2, 1e-10), smoothed, smoothed_qd, smoothed_qdd);
  CHECK(rms(smoothed - data.q) == doctest::Approx(1e-10).epsilon(1e-3));
  CHECK((smoothed - data.q).cwiseAbs().maxCoeff() < 1e-8);  // the largest residuals are at the ends
  CHECK((smoothed_qd - qd).middleRows(100, 801).cwiseAbs().maxCoeff() < 1e-7);
  CHECK((smoothed_qdd - qdd).middleRows(100, 801).cwiseAbs().maxCoeff() < 1e-5);

  // A joint that does not move: its least-squares line is within the noise.
  Gaussian noise(7);
  Matrix still(1001, 1);
  for (Index s = 0; s < 1001; ++s) still(s, 0) = 0.5 + 1e-3 * noise();
  smooth_by_spline(data.time, still, Vector::Constant(1, 2e-3), smoothed, smoothed_qd, smoothed_qdd);
  CHECK(std::abs(smoothed(0, 0) - 0.5) < 1e-3);
  CHECK(smoothed_qd.cwiseAbs().maxCoeff() < 1e-4);
  CHECK(smoothed_qdd.cwiseAbs().maxCoeff() == 0.0);
  CHECK_THROWS_WITH_AS(
      smooth_by_spline(data.time, data.q, Vector::Constant(2, -1), smoothed, smoothed_qd, smoothed_qdd),
      doctest::Contains("must be finite and non-negative, got -1"), InputError);
}

TEST_CASE("trajectory: quintic, via-point and smoothed CSV files, and their errors with file, line and field") {
  const auto dir = test::fresh_directory("trajectory_formats");
  const auto load = [&](const std::string& name, const std::string& text, Index joints) {
    test::write_file(dir / name, text);
    return load_trajectory((dir / name).string(), joints);
  };
  const auto error = [&](const std::string& name, const std::string& text, Index joints) -> std::string {
    try {
      load(name, text, joints);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  const auto contains = [](const std::string& text) { return doctest::Contains(text.c_str()); };
  const double deg = std::numbers::pi / 180;

  SUBCASE("quintic: top-level defaults and per-joint overrides, like cycloidal") {
    const Trajectory t = load("q.yaml", "type: quintic\nsamples: 201\nduration: 2\nend: 90\njoints:\n  - {}\n"
                                        "  - {start: 10, end: -30, duration: 1}\n", 2);
    const Trajectory expected = quintic_trajectory({{0, 90 * deg, 2}, {10 * deg, -30 * deg, 1}}, 201);
    CHECK(t.source == (dir / "q.yaml").string());
    CHECK(t.time == expected.time);
    CHECK(t.q == expected.q);
    CHECK(t.qdd == expected.qdd);
    const Trajectory radians = load("r.yaml", "type: quintic\nangle_unit: rad\nend: 1.5\n", 1);
    CHECK(radians.sample_count() == 1001);
    CHECK(radians.time[1000] == 10.0);  // default duration 10 s
    CHECK(radians.q(1000, 0) == doctest::Approx(1.5).epsilon(1e-15));
  }
  SUBCASE("via: shared times, per-joint times, degrees") {
    const Trajectory t = load("v.yaml",
                              "type: via\nsamples: 101\ntimes: [0, 1, 3]\njoints:\n  - {positions: [0, 45, 90]}\n"
                              "  - {times: [1, 2], positions: [10, 20]}\n",
                              2);
    const Trajectory expected =
        via_trajectory({{{0, 1, 3}, {0, 45 * deg, 90 * deg}}, {{1, 2}, {10 * deg, 20 * deg}}}, 101);
    CHECK(t.q == expected.q);
    CHECK(t.qd == expected.qd);
    CHECK(t.qdd == expected.qdd);
    CHECK(t.q(100, 0) == doctest::Approx(90 * deg).epsilon(1e-12));
    CHECK(t.q(0, 1) == doctest::Approx(10 * deg).epsilon(1e-12));  // at rest until its first time, 1 s
    const Trajectory shared = load("s.yaml", "type: via\nangle_unit: rad\ntimes: [0, 2]\npositions: [0, 1]\n", 3);
    CHECK(shared.q.col(2) == shared.q.col(0));
  }
  SUBCASE("the shipped examples load for the PUMA's 6 joints") {
    for (const char* name : {"quintic.yaml", "via.yaml"}) {
      const Trajectory t = load_trajectory(test::source_path(std::string("data/trajectories/") + name), 6);
      CHECK(t.joint_count() == 6);
      CHECK(t.qd.row(0).cwiseAbs().maxCoeff() < 1e-12);  // starting at rest
    }
  }
  SUBCASE("csv with smoothing: the file next to the YAML file, smoothing per joint or for all") {
    const NoisySines data(1e-3);
    std::string csv = "time,q1,q2\n";
    for (Index s = 0; s < data.time.size(); ++s)
      csv += fmt::format("{:.17g},{:.17g},{:.17g}\n", data.time[s], data.measured(s, 0), data.measured(s, 1));
    test::write_file(dir / "run.csv", csv);
    const Trajectory raw = load_trajectory((dir / "run.csv").string(), 2);
    const Trajectory zero = load("zero.yaml", "type: csv\nfile: run.csv\nsmoothing: 0\n", 2);
    CHECK(zero.q == raw.q);  // smoothing 0 is the interpolation of a plain CSV file
    CHECK(zero.qd == raw.qd);
    CHECK(zero.qdd == raw.qdd);
    const Trajectory unset = load("unset.yaml", "type: csv\nfile: run.csv\n", 2);
    CHECK(unset.qdd == raw.qdd);
    const Trajectory smooth = load("smooth.yaml", "type: csv\nfile: run.csv\nsmoothing: 1e-3\n", 2);
    Matrix smoothed, qd, qdd;
    smooth_by_spline(raw.time, raw.q, Vector::Constant(2, 1e-3), smoothed, qd, qdd);
    CHECK(smooth.q == smoothed);
    CHECK(smooth.qd == qd);
    CHECK(smooth.qdd == qdd);
    CHECK(rms(smooth.qdd - data.qdd) < 1.9e-2);
    const Trajectory mixed = load("mixed.yaml", "type: csv\nfile: run.csv\nsmoothing: [0, 1e-3]\n", 2);
    CHECK(mixed.qdd.col(0) == raw.qdd.col(0));
    CHECK(mixed.qdd.col(1) == qdd.col(1));
    std::filesystem::create_directories(dir / "sub");
    test::write_file(dir / "sub" / "up.yaml", "type: csv\nfile: ../run.csv\n");
    CHECK(load_trajectory((dir / "sub" / "up.yaml").string(), 2).q == raw.q);
  }
  SUBCASE("errors") {
    const auto f = [&](const char* name) { return (dir / name).string(); };
    CHECK(error("t.yaml", "type: quintik\n", 1) ==
          f("t.yaml") + ":1: type: expected cycloidal, quintic, via, csv or tasks, got 'quintik'");
    CHECK(error("q1.yaml", "type: quintic\nduration: 0\n", 1) ==
          f("q1.yaml") + ":2: duration: must be positive, got 0");
    CHECK(error("q2.yaml", "type: quintic\njoints:\n  - {duration: -1}\n", 1) ==
          f("q2.yaml") + ":3: joints[0].duration: must be positive, got -1");
    CHECK_THROWS_WITH_AS(load("q3.yaml", "type: quintic\nperiod: 2\n", 1),
                         contains(f("q3.yaml") + ":2: period: unknown field"), InputError);
    CHECK_THROWS_WITH_AS(load("q4.yaml", "type: quintic\nend: .inf\n", 1),
                         contains(f("q4.yaml") + ":2: end: must be finite, got '.inf'"), InputError);
    CHECK(error("v1.yaml", "type: via\ntimes: [0, 1, 1]\npositions: [0, 1, 2]\n", 1) ==
          f("v1.yaml") + ":2: times[2]: times must increase strictly (1 after 1)");
    CHECK(error("v2.yaml",
                "type: via\njoints:\n  - {times: [0, 1], positions: [0, 1]}\n  - {times: [0, 2, 1.5], positions: [0, "
                "1, 2]}\n",
                2) == f("v2.yaml") + ":4: joints[1].times[2]: times must increase strictly (1.5 after 2)");
    CHECK(error("v3.yaml", "type: via\ntimes: [0, 1, 2]\njoints:\n  - {positions: [0, 1]}\n", 1) ==
          f("v3.yaml") + ":4: joints[0].positions: expected 3 positions (one per time of times), got 2");
    CHECK(error("v4.yaml", "type: via\ntimes: [0, 1]\njoints:\n  - {positions: [0, 1]}\n  - {times: [0, 1]}\n", 2) ==
          f("v4.yaml") + ":5: joints[1].positions: missing required field");
    CHECK(error("v5.yaml", "type: via\npositions: [0, 1]\n", 1) == f("v5.yaml") + ":1: times: missing required field");
    CHECK(error("v6.yaml", "type: via\ntimes: [0, 1]\npositions: [0, .nan]\n", 1) ==
          f("v6.yaml") + ":3: positions[1]: must be finite, got '.nan'");
    CHECK(error("v7.yaml", "type: via\ntimes: [-1, 1]\npositions: [0, 1]\n", 1) ==
          f("v7.yaml") + ":2: times[0]: must not be negative, got -1");
    CHECK(error("v8.yaml", "type: via\ntimes: [1]\npositions: [0]\n", 1) ==
          f("v8.yaml") + ":2: times: expected at least 2 via times");
    CHECK(error("v9.yaml", "type: via\ntimes: 3\npositions: [0]\n", 1) ==
          f("v9.yaml") + ":2: times: expected a list of numbers");
    CHECK_THROWS_WITH_AS(
        load("v10.yaml", "type: via\ntimes: [0, 1]\njoints:\n  - {positions: [0, 1]}\n", 2),
        contains(f("v10.yaml") + ":4: joints: expected a list of 2 entries (one per joint of the robot)"), InputError);
    CHECK_THROWS_WITH_AS(
        load("v11.yaml", "type: via\ntimes: [0, 1]\njoints:\n  - {positions: [0, 1], time: [0, 1]}\n", 1),
        contains(f("v11.yaml") + ":4: joints[0].time: unknown field (did you mean 'times'?)"), InputError);
    CHECK_THROWS_WITH_AS(load("v12.yaml", "type: via\ntimes: [0, 1]\npositions: [0, 1]\nend: 3\n", 1),
                         contains(f("v12.yaml") + ":4: end: unknown field"), InputError);
    CHECK(error("v13.yaml", "type: via\ntimes: [0, x]\npositions: [0, 1]\n", 1) ==
          f("v13.yaml") + ":2: times[1]: expected a number, got 'x'");

    test::write_file(dir / "p.csv", "0,0\n1,1\n2,4\n3,9\n");
    test::write_file(dir / "d.csv", "0,0,1,2\n1,1,1,2\n2,2,1,2\n3,3,1,2\n");
    CHECK(error("c1.yaml", "type: csv\nsmoothing: 1\n", 1) == f("c1.yaml") + ":1: file: missing required field");
    CHECK(error("c2.yaml", "type: csv\nfile: none.csv\n", 1) ==
          f("c2.yaml") + ":2: file: no such file '" + f("none.csv") + "'");
    CHECK(error("c3.yaml", "type: csv\nfile: c1.yaml\n", 1) ==
          f("c3.yaml") + ":2: file: expected a .csv file, got 'c1.yaml'");
    CHECK(error("c4.yaml", "type: csv\nfile: p.csv\nsmoothing: -1\n", 1) ==
          f("c4.yaml") + ":3: smoothing: must not be negative (0 interpolates), got -1");
    CHECK(error("c5.yaml", "type: csv\nfile: p.csv\nsmoothing: [0.1, .inf]\n", 2) ==
          f("c5.yaml") + ":3: smoothing[1]: must be finite, got '.inf'");
    CHECK(error("c6.yaml", "type: csv\nfile: p.csv\nsmoothing: [0.1]\n", 2) ==
          f("c6.yaml") + ":3: smoothing: expected a number or a list of 2 (one per joint of the robot)");
    CHECK(error("c7.yaml", "type: csv\nfile: d.csv\nsmoothing: 0.1\n", 1) ==
          f("c7.yaml") + ":3: smoothing: " + f("d.csv") +
              " gives velocities and accelerations: only positions can be smoothed");
    CHECK_THROWS_WITH_AS(load("c8.yaml", "type: csv\nfile: p.csv\nangle_unit: deg\n", 1),
                         contains(f("c8.yaml") + ":3: angle_unit: unknown field"), InputError);
    // Errors in the CSV file itself name that file.
    test::write_file(dir / "back.csv", "0,0\n1,1\n1,2\n3,3\n");
    CHECK_THROWS_WITH_AS(load("c9.yaml", "type: csv\nfile: back.csv\nsmoothing: 0.1\n", 1),
                         contains(f("back.csv") + ":3: time must increase strictly"), InputError);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("trajectory: a task set weighs each task's mean square by its share of the duty cycle") {
  const Robot robot = default_robot();
  Trajectory a = cycloidal_trajectory(std::vector<CycloidalJoint>(6, CycloidalJoint{0, 3.0, 10}), 301);
  Trajectory b = quintic_trajectory(std::vector<QuinticJoint>(6, QuinticJoint{-1.0, 0.5, 2}), 101);
  const Trajectory set = combine_tasks({{"a", a, 3}, {"b", b, 1}}, "<two tasks>");
  REQUIRE(set.sample_count() == 402);
  CHECK(set.sample_weights().sum() == doctest::Approx(1).epsilon(1e-14));
  CHECK(set.sample_weights()[0] == doctest::Approx(0.75 / 301).epsilon(1e-15));
  CHECK(set.sample_weights()[401] == doctest::Approx(0.25 / 101).epsilon(1e-15));

  // RMS over the duty cycle from the task set's history equals the shares' combination of each
  // task's own mean squares.
  const RmsTable rms_a = rms_table(reaction_history(robot, a)), rms_b = rms_table(reaction_history(robot, b));
  const RmsTable rms_set = rms_table(reaction_history(robot, set));
  for (Index j = 0; j < 6; ++j) {
    CHECK(rms_set.force[j] == doctest::Approx(std::sqrt(0.75 * rms_a.force[j] * rms_a.force[j] +
                                                        0.25 * rms_b.force[j] * rms_b.force[j])).epsilon(1e-12));
    CHECK(rms_set.moment[j] == doctest::Approx(std::sqrt(0.75 * rms_a.moment[j] * rms_a.moment[j] +
                                                         0.25 * rms_b.moment[j] * rms_b.moment[j])).epsilon(1e-12));
  }
  // The regressor's Gram matrices combine the same way (what the rms objective minimises).
  const Regressor ra(robot, a), rb(robot, b), rs(robot, set);
  for (Index j = 0; j < 6; j += 5)
    for (Index r = 0; r < kWrenchRows; ++r)
      CHECK(test::relative_difference(rs.row_gram(j, r), 0.75 * ra.row_gram(j, r) + 0.25 * rb.row_gram(j, r)) < 1e-12);
  // One task of weight 5 is the trajectory itself.
  const Trajectory single = combine_tasks({{"a", a, 5}}, "<one task>");
  CHECK(test::relative_difference(rms_table(reaction_history(robot, single)).moment, rms_a.moment) < 1e-15);
}

TEST_CASE("trajectory: task set files") {
  const auto dir = test::fresh_directory("tasks");
  test::write_file(dir / "pick.yaml", "type: cycloidal\nsamples: 201\nstart: 0\nend: 90\nperiod: 4\n");
  test::write_file(dir / "weld.yaml", "type: quintic\nsamples: 51\nstart: 10\nend: -20\nduration: 2\n");
  test::write_file(dir / "shift.yaml", R"(type: tasks
tasks:
  - {name: pick, trajectory: pick.yaml, weight: 3}
  - {name: weld, trajectory: weld.yaml}
)");
  const Trajectory set = load_trajectory((dir / "shift.yaml").string(), 6);
  REQUIRE(set.tasks.size() == 2);
  CHECK(set.tasks[1].name == "weld");
  CHECK(set.tasks[1].first == 201);
  CHECK(set.tasks[1].count == 51);
  CHECK(set.tasks[1].weight == 1);
  CHECK(set.q(201, 0) == doctest::Approx(10 * std::numbers::pi / 180).epsilon(1e-15));

  const auto fails = [&](const std::string& name, const std::string& text, const std::string& message) {
    test::write_file(dir / name, text);
    CHECK_THROWS_WITH_AS(load_trajectory((dir / name).string(), 6), doctest::Contains(message.c_str()), InputError);
  };
  fails("negative.yaml", "type: tasks\ntasks:\n  - {name: pick, trajectory: pick.yaml, weight: -1}\n",
        "negative.yaml:3: tasks[0].weight: must be positive, got -1");
  fails("twice.yaml", "type: tasks\ntasks:\n  - {name: pick, trajectory: pick.yaml}\n  - {name: pick, trajectory: weld.yaml}\n",
        "twice.yaml:4: tasks[1].name: task 'pick' is named twice");
  fails("nested.yaml", "type: tasks\ntasks:\n  - {trajectory: shift.yaml}\n",
        "nested.yaml:3: tasks[0].trajectory: '" + (dir / "shift.yaml").string() + "' is itself a task set");
  // A set that names itself once recursed until the stack overflowed (exit 139, no message).
  fails("self.yaml", "type: tasks\ntasks:\n  - {trajectory: self.yaml}\n",
        "self.yaml:3: tasks[0].trajectory: '" + (dir / "self.yaml").string() + "' is itself a task set");
  fails("missing.yaml", "type: tasks\ntasks:\n  - {trajectory: nowhere.yaml}\n", "nowhere.yaml");
  fails("empty.yaml", "type: tasks\ntasks: []\n", "empty.yaml:2: tasks: expected a non-empty list of tasks");
}
