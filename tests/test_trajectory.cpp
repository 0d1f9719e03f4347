#include "support.hpp"

#include <cfw/error.hpp>
#include <cfw/trajectory.hpp>

#include <doctest/doctest.h>

#include <fmt/format.h>

#include <numbers>

using namespace cfw;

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
                         doctest::Contains("text.csv:3: expected numbers"), InputError);
  }
  SUBCASE("YAML cycloidal") {
    test::write_file(dir / "c.yaml", "type: cycloidal\nsamples: 11\nperiod: 2\nend: 90\n");
    const Trajectory loaded = load_trajectory((dir / "c.yaml").string(), 3);
    CHECK(loaded.sample_count() == 11);
    CHECK(loaded.q(10, 2) == doctest::Approx(std::numbers::pi / 2).epsilon(1e-14));
    test::write_file(dir / "bad.yaml", "type: cycloidal\nsamples: 11\njoints:\n  - {start: 0, ende: 3}\n");
    CHECK_THROWS_WITH_AS(load_trajectory((dir / "bad.yaml").string(), 1),
                         doctest::Contains("bad.yaml:4: joints[0].ende: unknown field (did you mean 'end'?)"), InputError);
    test::write_file(dir / "count.yaml", "type: cycloidal\njoints:\n  - {end: 3}\n");
    CHECK_THROWS_WITH_AS(load_trajectory((dir / "count.yaml").string(), 2),
                         doctest::Contains("count.yaml:3: joints: expected a list of 2 entries"), InputError);
  }
  std::filesystem::remove_all(dir);
}
