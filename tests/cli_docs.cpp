// The documentation's example outputs are real: every ```console block of README.md and docs/*.md
// whose first line is `$ cfw ...` is run (from the source directory) and each line shown under it
// must appear in the command's output, in order. Numbers match to 1e-6 relative (residuals below
// 1e-5 count as equal: they are round-off, not results); a line `...` stands for lines left out
// (docs/ only: README.md's blocks show the whole output, every line); a word `…` stands for any one
// word, and `…TEXT` for any word ending in TEXT (a file's directory, a hash, a time: what differs
// between machines and runs). The option tables of docs/plugins.md are what `cfw describe` prints,
// and every relative link in the documentation leads to a file and heading that exist.
#include "support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kAnyWord = "…";

struct Example {
  std::string file;  // relative to the source directory
  int line = 0;      // of the command
  std::string command;
  std::vector<std::string> shown;
};

// README.md and every docs/*.md, relative to the source directory.
std::vector<std::string> documentation_files() {
  std::vector<std::string> files{"README.md"};
  for (const auto& entry : fs::directory_iterator(cfw::test::source_path("docs")))
    if (entry.path().extension() == ".md") files.push_back("docs/" + entry.path().filename().string());
  std::sort(files.begin() + 1, files.end());
  return files;
}

std::vector<std::string> lines_of(const std::string& file) {
  std::ifstream in(cfw::test::source_path(file));
  REQUIRE_MESSAGE(in, file);
  std::vector<std::string> lines;
  for (std::string text; std::getline(in, text);) lines.push_back(text);
  return lines;
}

std::vector<Example> examples_in(const std::string& file) {
  std::vector<Example> examples;
  bool in_block = false;
  const std::vector<std::string> lines = lines_of(file);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& text = lines[i];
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
      examples.push_back({file, static_cast<int>(i + 1), text.substr(6), {}});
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

bool same_word(const std::string& shown, const std::string& actual) {
  if (shown == actual) return true;
  if (shown.rfind(kAnyWord, 0) == 0) {
    const std::string ending = shown.substr(kAnyWord.size());
    return actual.size() >= ending.size() && actual.compare(actual.size() - ending.size(), ending.size(), ending) == 0;
  }
  double x = 0, y = 0;
  if (!as_number(shown, x) || !as_number(actual, y)) return false;
  const bool round_off = std::abs(x) < 1e-5 && std::abs(y) < 1e-5;
  return round_off || std::abs(x - y) <= 1e-6 * std::max(std::abs(x), std::abs(y));
}

bool same_line(const std::string& shown, const std::string& actual) {
  const auto a = tokens(shown), b = tokens(actual);
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same_word(a[i], b[i])) return false;
  return true;
}

// The lines of `shown` that are missing from `actual`, or out of order ("..." skips); with
// `complete`, every line of `actual` must be shown, and no "..." is allowed.
std::vector<std::string> mismatches(const std::vector<std::string>& shown, const std::vector<std::string>& actual,
                                    bool complete) {
  std::vector<std::string> missing;
  if (complete) {
    for (std::size_t i = 0; i < std::max(shown.size(), actual.size()); ++i) {
      const std::string s = i < shown.size() ? shown[i] : "(nothing)", a = i < actual.size() ? actual[i] : "(nothing)";
      if (i >= shown.size() || i >= actual.size() || !same_line(s, a))
        missing.push_back("line " + std::to_string(i + 1) + ": shown '" + s + "', printed '" + a + "'");
    }
    return missing;
  }
  std::size_t next = 0;
  for (const std::string& line : shown) {
    if (line == "...") continue;
    while (next < actual.size() && !same_line(line, actual[next])) ++next;
    if (next == actual.size()) {
      missing.push_back(line);
      break;
    }
    ++next;
  }
  return missing;
}

std::vector<std::string> output_lines(const std::string& output) {
  std::istringstream in(output);
  std::vector<std::string> lines;
  for (std::string text; std::getline(in, text);) lines.push_back(text);
  return lines;
}

// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens.
std::string anchor_of(const std::string& heading) {
  std::string anchor;
  for (const unsigned char c : heading) {
    if (std::isalnum(c) || c == '-' || c == '_' || c >= 0x80) anchor += static_cast<char>(std::tolower(c));
    else if (c == ' ') anchor += '-';
  }
  return anchor;
}

std::set<std::string> anchors_in(const std::string& file) {
  std::set<std::string> anchors;
  bool in_code = false;
  for (const std::string& line : lines_of(file)) {
    if (line.rfind("```", 0) == 0) in_code = !in_code;
    if (in_code || line.rfind("#", 0) != 0) continue;
    const auto text = line.find_first_not_of('#');
    if (text != std::string::npos && line[text] == ' ') anchors.insert(anchor_of(line.substr(text + 1)));
  }
  return anchors;
}

}  // namespace

TEST_CASE("docs: every example output in README.md and docs/ is what cfw prints") {
  std::vector<Example> examples;
  for (const std::string& file : documentation_files()) {
    const std::vector<Example> found = examples_in(file);
    examples.insert(examples.end(), found.begin(), found.end());
  }
  REQUIRE(examples.size() >= 13);  // the default job's, and one per shipped plugin at least
  REQUIRE(examples.front().file == "README.md");
  REQUIRE(examples.front().command == "run --model sevenpoint --objective rms --solver ipopt");
  std::filesystem::current_path(CFW_SOURCE_DIR);  // the examples name files relative to it
  for (const Example& example : examples) {
    CAPTURE(example.file);
    CAPTURE(example.line);
    CAPTURE(example.command);
    REQUIRE(!example.shown.empty());
    const cfw::test::CommandResult result = cfw::test::run_cli(example.command);
    CHECK(result.exit_code == 0);
    const std::vector<std::string> missing =
        mismatches(example.shown, output_lines(result.output), example.file == "README.md");
    std::string listed;
    for (const std::string& line : missing) listed += "\n  " + line;
    CHECK_MESSAGE(missing.empty(), "not in the output (in this order):", listed, "\n", result.output);
  }
}

TEST_CASE("docs: the check of an example fails on another number, a missing or extra line, or a wrong order") {
  const std::vector<std::string> printed{"z 476.5806 394.5971", "wall time 0.0111 s", "file /a/b/cfw_x.so, sha256 ab12"};
  CHECK(mismatches({"z 476.5806 394.5971", "wall time … s", "file …/cfw_x.so, sha256 …"}, printed, true).empty());
  CHECK(mismatches({"...", "file …/cfw_x.so, sha256 …"}, printed, false).empty());
  CHECK_FALSE(mismatches({"z 476.5806 394.6971", "wall time … s", "file …/cfw_x.so, sha256 …"}, printed, true).empty());
  CHECK_FALSE(mismatches({"z 476.5806 394.5971", "wall time … s"}, printed, true).empty());
  CHECK_FALSE(mismatches({"z 476.5806 394.5971", "wall time … s", "file …/cfw_y.so, sha256 …"}, printed, true).empty());
  CHECK_FALSE(mismatches({"wall time … s", "z 476.5806 394.5971"}, printed, false).empty());
  CHECK_FALSE(mismatches({"...", "file …/cfw_x.so, sha256 …"}, printed, true).empty());
}

TEST_CASE("docs: the option tables of docs/plugins.md are what cfw describe prints") {
  const std::string script = "'" + cfw::test::source_path("scripts/plugin_tables.sh") + "'";
  const std::string cli = std::string("'") + CFW_CLI + "'";
  const cfw::test::CommandResult result =
      cfw::test::run_shell(script + " --check " + cli + " '" + cfw::test::source_path("docs/plugins.md") + "' 2>&1");
  CHECK_MESSAGE(result.exit_code == 0, result.output);

  // A table one cell off is found: a default changed by hand.
  const fs::path copy = cfw::test::fresh_directory("plugin_tables") / "plugins.md";
  std::string text;
  for (const std::string& line : lines_of("docs/plugins.md")) text += line + "\n";
  const std::string cell = "| `mass_max_factor` | real | `5` |";
  REQUIRE(text.find(cell) != std::string::npos);
  text.replace(text.find(cell), cell.size(), "| `mass_max_factor` | real | `6` |");
  cfw::test::write_file(copy, text);
  const cfw::test::CommandResult drifted = cfw::test::run_shell(script + " --check " + cli + " '" + copy.string() + "' 2>&1");
  CHECK(drifted.exit_code == 1);
  CHECK(drifted.output.find("differ from cfw describe") != std::string::npos);
  fs::remove_all(copy.parent_path());
}

TEST_CASE("docs: every relative link leads to a file that exists, and to a heading of it") {
  const std::regex link(R"(\]\(([^)\s]+)\))");
  for (const std::string& file : documentation_files()) {
    const fs::path directory = fs::path(file).parent_path();
    int number = 0;
    for (const std::string& line : lines_of(file)) {
      ++number;
      for (auto match = std::sregex_iterator(line.begin(), line.end(), link); match != std::sregex_iterator(); ++match) {
        const std::string target = (*match)[1];
        if (target.find("://") != std::string::npos) continue;
        const auto hash = target.find('#');
        const std::string path = target.substr(0, hash);
        const std::string linked = path.empty() ? file : (directory / path).lexically_normal().string();
        INFO(file << ":" << number << ": " << target);
        REQUIRE(fs::exists(cfw::test::source_path(linked)));
        if (hash != std::string::npos) CHECK(anchors_in(linked).count(target.substr(hash + 1)) == 1);
      }
    }
  }
}
