// The "Bad input" table of docs/errors.md, row by row, against what the cfw CLI really prints and
// returns: the table is read from docs/errors.md, so it cannot drift from cfw.
#include "support.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Row {
  int line = 0;  // in kTableFile
  std::string command, message;
  int exit_code = -1;
};

std::string inside_backticks(const std::string& cell) {
  REQUIRE_MESSAGE((cell.size() >= 2 && cell.front() == '`' && cell.back() == '`'), "expected `...`: ", cell);
  return cell.substr(1, cell.size() - 2);
}

const char* const kTableFile = "docs/errors.md";

// The rows of the table in the "## Bad input" section of kTableFile.
std::vector<Row> table_rows() {
  std::ifstream in(cfw::test::source_path(kTableFile));
  REQUIRE(in);
  std::vector<Row> rows;
  bool in_section = false;
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (line.rfind("#", 0) == 0) in_section = line == "## Bad input";
    if (!in_section || line.rfind("| `cfw ", 0) != 0) continue;
    INFO(kTableFile << ":" << number << ": " << line);
    REQUIRE(line.size() > 4);
    std::vector<std::string> cells;
    const std::string body = line.substr(2, line.size() - 4);  // without the outer "| " and " |"
    for (std::size_t start = 0;;) {
      const auto bar = body.find(" | ", start);
      cells.push_back(body.substr(start, bar == std::string::npos ? std::string::npos : bar - start));
      if (bar == std::string::npos) break;
      start = bar + 3;
    }
    REQUIRE(cells.size() == 4);
    rows.push_back({number, inside_backticks(cells[0]).substr(4), inside_backticks(cells[2]), std::stoi(cells[3])});
  }
  return rows;
}

// Every file and directory below `root`, for "cfw wrote nothing".
std::set<std::string> tree(const fs::path& root) {
  std::set<std::string> entries;
  for (const auto& entry : fs::recursive_directory_iterator(root)) entries.insert(entry.path().string());
  return entries;
}

// The pieces of `message` between its "…" appear in `output` in order.
bool shows(const std::string& output, const std::string& message) {
  const std::string ellipsis = "…";
  std::size_t at = 0;
  for (std::size_t start = 0;;) {
    const auto gap = message.find(ellipsis, start);
    const std::string piece = message.substr(start, gap == std::string::npos ? std::string::npos : gap - start);
    at = output.find(piece, at);
    if (at == std::string::npos) return false;
    at += piece.size();
    if (gap == std::string::npos) return true;
    start = gap + ellipsis.size();
  }
}

}  // namespace

TEST_CASE("bad inputs: every row of the table in docs/errors.md is what cfw prints and returns, and cfw writes nothing") {
  const std::vector<Row> rows = table_rows();
  REQUIRE(rows.size() >= 60);
  const fs::path directory = cfw::test::source_path("tests/bad_inputs");
  const fs::path previous = fs::current_path();
  fs::current_path(directory);  // the table's commands name files relative to it
  ::setenv("CFW_FIXTURES", CFW_FIXTURE_DIR, 1);  // the test plugins that some rows name
  const std::set<std::string> before = tree(directory);
  for (const Row& row : rows) {
    // Every command takes --output (a JSON file; cfw plot's figure directory): none may appear.
    const cfw::test::CommandResult result = cfw::test::run_cli(row.command + " --output _output");
    INFO(kTableFile << ":" << row.line << ": cfw " << row.command << "\n" << result.output);
    CHECK(result.exit_code == row.exit_code);
    CHECK(shows(result.output, row.message));
    CHECK(result.output.find("internal error") == std::string::npos);
    CHECK(tree(directory) == before);
    fs::remove_all(directory / "_output");
  }
  fs::current_path(previous);
}

TEST_CASE("bad inputs: every file in tests/bad_inputs has a row in the table of docs/errors.md") {
  std::string commands;  // every word of every command, "points=FILE" giving FILE too
  for (const Row& row : table_rows()) commands += " " + row.command + " ";
  std::replace(commands.begin(), commands.end(), '=', ' ');
  for (const auto& entry : fs::directory_iterator(cfw::test::source_path("tests/bad_inputs"))) {
    const std::string name = entry.path().filename().string();
    INFO(name);
    CHECK(commands.find(" " + name + " ") != std::string::npos);
  }
}

TEST_CASE("bad inputs: the check of a row fails on another message, a left-out piece or a wrong order") {
  CHECK(shows("error: a.yaml:3: links: expected a list", "a.yaml:3: links: expected a list"));
  CHECK(shows("error: unknown solver 'x' (searched /p/q)\n", "unknown solver 'x' (searched …)"));
  CHECK_FALSE(shows("error: a.yaml:4: links: expected a list", "a.yaml:3: links: expected a list"));
  CHECK_FALSE(shows("error: b then a", "a…b"));
}
