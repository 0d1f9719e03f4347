// Helpers shared by the tests: the paper's tables, random states, running the CLI.
#pragma once

#include "regressor.hpp"  // the kernel's private Regressor (cfw::internal)

#include <cfw/dynamics.hpp>
#include <cfw/objective.hpp>
#include <cfw/reactions.hpp>
#include <cfw/optimization.hpp>
#include <cfw/robot.hpp>

#include "../bench/composed.hpp"     // composed
#include "../bench/random_arms.hpp"  // random_robot, random_states

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace cfw::test {

// Table 2 of the paper, "Original" row.
inline constexpr std::array<double, 6> kPaperForce{367.975, 264.788, 110.219, 24.138, 13.797, 3.452};
inline constexpr std::array<double, 6> kPaperMoment{73.119, 75.613, 14.474, 5.433, 0.111, 0.0755};
inline constexpr double kPaperOptimizedZ = 395.23;

inline std::string source_path(const std::string& relative) { return std::string(CFW_SOURCE_DIR) + "/" + relative; }

inline double relative_difference(const Eigen::Ref<const Eigen::MatrixXd>& a, const Eigen::Ref<const Eigen::MatrixXd>& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

// The paper's PUMA on its eq. (28) trajectory with the given plugins (options left empty).
inline OptimizationRequest paper_request(const std::string& model, const std::string& objective, const std::string& solver) {
  OptimizationRequest request;
  request.robot = default_robot();
  request.trajectory = default_trajectory(6);
  request.model = model;
  request.objective = objective;
  request.solver = solver;
  return request;
}

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs a shell command line and collects what it prints on stdout.
inline CommandResult run_shell(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) result.output += buffer.data();
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// Runs the cfw executable with `arguments` (a shell-quoted string), after `environment`
// assignments (e.g. "PATH=/empty") when given.
inline CommandResult run_cli(const std::string& arguments, const std::string& environment = "") {
  return run_shell((environment.empty() ? "" : environment + " ") + "'" + CFW_CLI + "' " + arguments + " 2>&1");
}

// A fresh, empty directory under the system temporary directory.
inline std::filesystem::path fresh_directory(const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() / ("cfw_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(path);
  std::filesystem::create_directories(path);
  return path;
}

inline nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  FILE* f = std::fopen(path.c_str(), "wb");
  std::fputs(text.c_str(), f);
  std::fclose(f);
}

}  // namespace cfw::test
