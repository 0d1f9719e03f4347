// The README's example outputs are real: every ```console block whose first line is
// `$ cfw ...` is run (from the source directory) and each line shown under it must appear in the
// command's output, in order. Numbers match to 1e-6 relative (residuals below 1e-5 count as
// equal: they are round-off, not results); a line `...` stands for lines left out.
#include "support.hpp"

#include <doctest/doctest.h>

#include <charconv>
#include <fstream>
#include <sstream>
#include <vector>

namespace {

struct Example {
  int line = 0;  // of the command in README.md
  std::string command;
  std::vector<std::string> shown;
};

std::vector<Example> readme_examples() {
  std::ifstream in(cfw::test::source_path("README.md"));
  std::vector<Example> examples;
  std::string text;
  int number = 0;
  bool in_block = false;
  while (std::getline(in, text)) {
    ++number;
    if (!in_block) {
      in_block = text == "```console";
      continue;
    }
    if (text == "```") {
      in_block = false;
      continue;
    }
    Example* current = examples.empty() ? nullptr : &examples.back();
    if (text.rfind("$ cfw ", 0) == 0) {
      examples.push_back({number, text.substr(6), {}});
    } else if (current != nullptr && !current->command.empty() && current->command.back() == '\\' &&
               current->shown.empty()) {
      current->command.back() = ' ';
      current->command += text;
    } else if (current != nullptr && current->line > 0) {
      current->shown.push_back(text);
    }
  }
  return examples;
}

std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> result;
  for (std::string token; in >> token;) result.push_back(token);
  return result;
}

bool as_number(std::string token, double& value) {
  while (!token.empty() && std::string("(,;:)").find(token.back()) != std::string::npos) token.pop_back();
  while (!token.empty() && token.front() == '(') token.erase(0, 1);
  if (token.empty()) return false;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  return error == std::errc() && end == token.data() + token.size();
}

bool same_line(const std::string& shown, const std::string& actual) {
  const auto a = tokens(shown), b = tokens(actual);
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] == b[i]) continue;
    double x = 0, y = 0;
    if (!as_number(a[i], x) || !as_number(b[i], y)) return false;
    const bool round_off = std::abs(x) < 1e-5 && std::abs(y) < 1e-5;
    if (!round_off && std::abs(x - y) > 1e-6 * std::max(std::abs(x), std::abs(y))) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("every example output in the README is what cfw prints") {
  const std::vector<Example> examples = readme_examples();
  REQUIRE(examples.size() >= 12);  // one per shipped plugin at least
  std::filesystem::current_path(CFW_SOURCE_DIR);  // the examples name files relative to it
  for (const Example& example : examples) {
    CAPTURE(example.line);
    CAPTURE(example.command);
    REQUIRE(!example.shown.empty());
    const cfw::test::CommandResult result = cfw::test::run_cli(example.command);
    CHECK(result.exit_code == 0);
    std::istringstream in(result.output);
    std::vector<std::string> actual;
    for (std::string text; std::getline(in, text);) actual.push_back(text);
    std::size_t next = 0;
    for (const std::string& shown : example.shown) {
      if (shown == "...") continue;
      CAPTURE(shown);
      while (next < actual.size() && !same_line(shown, actual[next])) ++next;
      CHECK_MESSAGE(next < actual.size(), "not in the output (in this order):\n", result.output);
      if (next == actual.size()) break;
      ++next;
    }
  }
}
