// Figures end to end (cfw run/analyze --plot, cfw plot): which files, that they decode at the
// requested size, what they show, and every documented failure with its exit code.
#include "support.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kRun = "run --model sevenpoint --objective rms --solver ipopt";
const std::set<std::string> kPng{"force.png", "moment.png", "rms.png"};
const std::set<std::string> kSvg{"force.svg", "moment.svg", "rms.svg"};
const std::set<std::string> kBoth{"force.png", "moment.png", "rms.png", "force.svg", "moment.svg", "rms.svg"};

std::string quoted(const fs::path& path) { return fmt::format("'{}'", path.string()); }

using Result = cfw::test::CommandResult;

// Runs cfw with `arguments` (shell-quoted), with PATH replaced by `path` when it is given.
Result run_cfw(const std::string& arguments, const fs::path& path = {}) {
  return cfw::test::run_cli(arguments, path.empty() ? "" : "PATH=" + quoted(path));
}

fs::path fresh_directory(const std::string& name) { return cfw::test::fresh_directory("plot_" + name); }

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

using cfw::test::write_file;

// Every entry of a directory, hidden ones (a left-over temporary directory) included.
std::set<std::string> entries(const fs::path& directory) {
  std::set<std::string> names;
  if (fs::is_directory(directory))
    for (const auto& entry : fs::directory_iterator(directory)) names.insert(entry.path().filename().string());
  return names;
}

std::uint32_t big_endian(const std::string& bytes, std::size_t at) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < 4; ++i) value = value << 8 | static_cast<unsigned char>(bytes[at + i]);
  return value;
}

struct Size {
  long width = -1, height = -1;
};

// A PNG: its signature, the IHDR chunk first (13 bytes, width and height), IEND last.
Size png_size(const fs::path& path) {
  const std::string bytes = read_file(path);
  const std::string signature = "\x89PNG\r\n\x1a\n";
  REQUIRE_MESSAGE(bytes.size() > 45, path);
  REQUIRE_MESSAGE(bytes.compare(0, 8, signature) == 0, path);
  REQUIRE_MESSAGE(big_endian(bytes, 8) == 13, path);
  REQUIRE_MESSAGE(bytes.compare(12, 4, "IHDR") == 0, path);
  REQUIRE_MESSAGE(bytes.compare(bytes.size() - 8, 4, "IEND") == 0, path);
  return {static_cast<long>(big_endian(bytes, 16)), static_cast<long>(big_endian(bytes, 20))};
}

// An SVG: past the XML declaration, comments and doctype, the root element must be <svg ...>
// with numeric width and height attributes, and the document must end with </svg>.
Size svg_size(const fs::path& path) {
  const std::string text = read_file(path);
  std::size_t at = 0;
  for (;;) {
    at = text.find('<', at);
    REQUIRE_MESSAGE(at != std::string::npos, path);
    if (text.compare(at, 2, "<?") == 0)
      at = text.find("?>", at);
    else if (text.compare(at, 4, "<!--") == 0)
      at = text.find("-->", at);
    else if (text.compare(at, 2, "<!") == 0)
      at = text.find('>', at);
    else
      break;
    REQUIRE_MESSAGE(at != std::string::npos, path);
  }
  REQUIRE_MESSAGE(text.compare(at, 4, "<svg") == 0, path);
  REQUIRE_MESSAGE(std::isspace(static_cast<unsigned char>(text[at + 4])), path);
  const std::string tag = text.substr(at, text.find('>', at) - at);
  const auto attribute = [&](const std::string& name) -> long {
    for (auto p = tag.find(name + "=\""); p != std::string::npos; p = tag.find(name + "=\"", p + 1))
      if (std::isspace(static_cast<unsigned char>(tag[p - 1]))) return std::stol(tag.substr(p + name.size() + 2));
    return -1;
  };
  const auto end = text.find_last_not_of(" \t\r\n");
  REQUIRE_MESSAGE(text.compare(end - 5, 6, "</svg>") == 0, path);
  return {attribute("width"), attribute("height")};
}

// The text of every <text> element (gnuplot's titles, labels, legend entries, tick labels).
std::vector<std::string> svg_texts(const fs::path& path) {
  const std::string text = read_file(path);
  std::vector<std::string> texts;
  for (auto at = text.find("<text"); at != std::string::npos; at = text.find("<text", at + 1)) {
    const auto end = text.find("</text>", at);
    std::string inner, element = text.substr(at, end - at);
    bool in_tag = false;
    for (const char c : element) {
      if (c == '<')
        in_tag = true;
      else if (c == '>')
        in_tag = false;
      else if (!in_tag)
        inner += c;
    }
    const auto first = inner.find_first_not_of(' ');
    texts.push_back(first == std::string::npos ? "" : inner.substr(first));
  }
  return texts;
}

long count(const std::vector<std::string>& texts, const std::string& text) {
  return std::count(texts.begin(), texts.end(), text);
}

bool contains(const std::vector<std::string>& texts, const std::string& part) {
  return std::any_of(texts.begin(), texts.end(),
                     [&](const std::string& t) { return t.find(part) != std::string::npos; });
}

// The bar labels of rms.svg must be these values, as documented ({:#.4g}).
void check_bar_labels(const fs::path& rms_svg, const nlohmann::json& values) {
  const auto texts = svg_texts(rms_svg);
  REQUIRE(values.size() == 6);
  for (const auto& value : values) {
    INFO(rms_svg << " " << value);
    CHECK(count(texts, fmt::format("{:#.4g}", value.get<double>())) >= 1);
  }
}

void check_sizes(const fs::path& directory, const std::set<std::string>& names, long width, long height) {
  for (const auto& name : names) {
    INFO((directory / name).string());
    const Size size = fs::path(name).extension() == ".png" ? png_size(directory / name) : svg_size(directory / name);
    CHECK(size.width == width);
    CHECK(size.height == height);
  }
}

}  // namespace

TEST_CASE(
    "plot: run --plot draws force, moment and RMS figures, PNG and SVG, at the requested size, and "
    "cfw plot re-draws them identically from the CSV") {
  const fs::path dir = fresh_directory("run");
  const Result r = run_cfw(kRun + " --plot " + quoted(dir / "fig") + " --plot-size 900x600 --output " +
                       quoted(dir / "result.json") + " --csv " + quoted(dir / "csv"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("figures     force.png, moment.png, rms.png, force.svg, moment.svg, rms.svg in") !=
        std::string::npos);
  CHECK(entries(dir / "fig") == kBoth);  // one figure per quantity per format, no temporary left
  check_sizes(dir / "fig", kBoth, 900, 600);

  // Fig. 3: one panel per joint, each with its title, axis labels with units and a legend.
  const auto force = svg_texts(dir / "fig" / "force.svg");
  CHECK(contains(force, "Reaction force magnitude |f| at each joint"));
  for (int j = 1; j <= 6; ++j) CHECK(count(force, fmt::format("joint {}", j)) == 1);
  CHECK(count(force, "original") == 6);
  CHECK(count(force, "optimized") == 6);
  CHECK(count(force, "time (s)") == 6);
  CHECK(count(force, "|f| (N)") == 6);
  // Fig. 4, in the objective's moment mode (full by default).
  const auto moment = svg_texts(dir / "fig" / "moment.svg");
  CHECK(contains(moment, "Reaction moment magnitude |n| at each joint (full"));
  CHECK(count(moment, "|n| (N m)") == 6);
  CHECK(count(moment, "optimized") == 6);
  // The bars are Table 2: the JSON's RMS values, original and optimized.
  const auto json = cfw::test::read_json(dir / "result.json");
  const auto rms = svg_texts(dir / "fig" / "rms.svg");
  CHECK(contains(rms, "RMS |f| (N)"));
  CHECK(contains(rms, "RMS |n| (N m)"));
  for (const char* which : {"original", "optimized"})
    for (const char* quantity : {"force", "moment"})
      check_bar_labels(dir / "fig" / "rms.svg", json[which]["rms"][quantity]);

  SUBCASE("cfw plot re-draws the same files, byte for byte, from original.csv and optimized.csv") {
    const Result again =
        run_cfw("plot --csv " + quoted(dir / "csv") + " --output " + quoted(dir / "again") + " --size 900x600");
    INFO(again.output);
    REQUIRE(again.exit_code == 0);
    CHECK(entries(dir / "again") == kBoth);
    for (const auto& name : kBoth) {
      INFO(name);
      CHECK(read_file(dir / "again" / name) == read_file(dir / "fig" / name));
    }
  }
  SUBCASE("without --output the figures go beside the CSV, in the default size, and --format png draws PNG only") {
    const Result again = run_cfw("plot --csv " + quoted(dir / "csv") + " --format png");
    INFO(again.output);
    REQUIRE(again.exit_code == 0);
    CHECK(entries(dir / "csv") ==
          std::set<std::string>{"original.csv", "optimized.csv", "force.png", "moment.png", "rms.png"});
    check_sizes(dir / "csv", kPng, 1200, 800);
  }
  fs::remove_all(dir);
}

TEST_CASE("plot: analyze --plot draws the original curves only, with the full moment") {
  const fs::path dir = fresh_directory("analyze");
  const Result r = run_cfw("analyze --plot " + quoted(dir / "fig") + " --plot-format svg --plot-size 640x480 --output " +
                       quoted(dir / "analysis.json") + " --csv " + quoted(dir / "csv"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(entries(dir / "fig") == kSvg);
  check_sizes(dir / "fig", kSvg, 640, 480);
  for (const char* name : {"force.svg", "moment.svg", "rms.svg"}) {
    const auto texts = svg_texts(dir / "fig" / name);
    INFO(name);
    CHECK(count(texts, "original") == (std::string(name) == "rms.svg" ? 2 : 6));
    CHECK(count(texts, "optimized") == 0);
  }
  const auto json = cfw::test::read_json(dir / "analysis.json");
  check_bar_labels(dir / "fig" / "rms.svg", json["rms"]["force"]);
  check_bar_labels(dir / "fig" / "rms.svg", json["rms"]["moment"]);

  SUBCASE("cfw plot --moment constraint re-draws reactions.csv with the constraint moment") {
    const Result again = run_cfw("plot --csv " + quoted(dir / "csv") + " --output " + quoted(dir / "c") +
                             " --moment constraint --format png --size 800x500");
    INFO(again.output);
    REQUIRE(again.exit_code == 0);
    CHECK(entries(dir / "c") == kPng);
    check_sizes(dir / "c", kPng, 800, 500);
    const Result svg = run_cfw("plot --csv " + quoted(dir / "csv") + " --output " + quoted(dir / "c") +
                           " --moment constraint --format svg");
    REQUIRE(svg.exit_code == 0);
    CHECK(entries(dir / "c") == kBoth);
    check_bar_labels(dir / "c" / "rms.svg", json["rms"]["moment_constraint"]);
    CHECK(contains(svg_texts(dir / "c" / "moment.svg"), "(constraint part"));
  }
  fs::remove_all(dir);
}

TEST_CASE("plot: the moment follows the run's moment mode") {
  const fs::path dir = fresh_directory("mode");
  const Result r = run_cfw(kRun + " --objective-opt moment=constraint --plot " + quoted(dir / "fig") +
                       " --plot-format svg --output " + quoted(dir / "result.json"));
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto json = cfw::test::read_json(dir / "result.json");
  REQUIRE(json["objective"]["moment"] == "constraint");
  CHECK(entries(dir / "fig") == kSvg);
  CHECK(
      contains(svg_texts(dir / "fig" / "moment.svg"), "Reaction moment magnitude |n| at each joint (constraint part"));
  CHECK(contains(svg_texts(dir / "fig" / "rms.svg"), "(moment: constraint part)"));
  // Joint 2's constraint moment is about half its full moment: the bars show the constraint one.
  check_bar_labels(dir / "fig" / "rms.svg", json["original"]["rms"]["moment"]);
  check_bar_labels(dir / "fig" / "rms.svg", json["optimized"]["rms"]["moment"]);
  fs::remove_all(dir);
}

TEST_CASE("plot: each failure is a clear error with its documented exit code, and leaves no figure") {
  const fs::path dir = fresh_directory("errors");
  // A real reactions.csv to break.
  REQUIRE(run_cfw("analyze --csv " + quoted(dir / "good")).exit_code == 0);
  std::vector<std::string> lines;
  {
    std::ifstream in(dir / "good" / "reactions.csv");
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  REQUIRE(lines.size() == 1002);
  const auto replace_field = [](std::string line, int column, const std::string& value) {  // column from 1
    std::size_t start = 0;
    for (int c = 1; c < column; ++c) start = line.find(',', start) + 1;
    const auto end = line.find(',', start);
    return line.replace(start, end - start, value);
  };
  const auto refused = [&](const std::string& arguments, int exit_code, const std::string& message,
                           const fs::path& path = {}) {
    const Result r = run_cfw(arguments + " --output " + quoted(dir / "out"), path);
    INFO(arguments << "\n" << r.output);
    CHECK(r.exit_code == exit_code);
    CHECK(r.output.rfind("error: ", 0) == 0);
    CHECK(r.output.find(message) != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "out"));
    return r;
  };
  const auto broken_csv = [&](const std::string& name, std::vector<std::string> rows) {
    fs::create_directories(dir / name);
    std::string text;
    for (const auto& row : rows) text += row + "\n";
    write_file(dir / name / "reactions.csv", text);
    return "plot --csv " + quoted(dir / name);
  };
  const auto at = [&](const std::string& name) { return (dir / name / "reactions.csv").string(); };

  SUBCASE("missing CSV files: exit 2") {
    refused("plot --csv " + quoted(dir / "nowhere"), 2, (dir / "nowhere").string() + ": no such directory");
    fs::create_directories(dir / "empty");
    refused("plot --csv " + quoted(dir / "empty"), 2,
            (dir / "empty").string() +
                ": no CSV to plot: expected original.csv and optimized.csv (cfw run --csv) "
                "or reactions.csv (cfw analyze --csv)");
    fs::create_directories(dir / "half");
    fs::copy_file(dir / "good" / "reactions.csv", dir / "half" / "original.csv");
    refused("plot --csv " + quoted(dir / "half"), 2, (dir / "half" / "optimized.csv").string() + ": missing");
  }
  SUBCASE("malformed CSV: exit 2, naming file, line and column") {
    auto rows = lines;
    rows[2] = replace_field(rows[2], 5, "abc");
    refused(broken_csv("word", rows), 2, at("word") + ":3: column 5 (n1_x): not a number: 'abc'");
    rows = lines;
    rows[5] = replace_field(rows[5], 18, "inf");
    refused(broken_csv("inf", rows), 2, at("inf") + ":6: column 18 (f2): value must be finite, got 'inf'");
    rows = lines;
    rows[3] = rows[3].substr(0, rows[3].rfind(','));
    refused(broken_csv("short", rows), 2, at("short") + ":4: expected 61 columns, like the header, got 60");
    rows = lines;
    rows[0] = replace_field(rows[0], 3, "fy");
    refused(broken_csv("header", rows), 2, at("header") + ":1: column 3 (f1_y): expected 'f1_y', got 'fy'");
    rows = lines;
    rows[10] = replace_field(rows[10], 1, "0");
    refused(broken_csv("time", rows), 2,
            at("time") + ":11: column 1 (time): time must increase strictly (0 after 0.08)");
    rows = lines;
    rows[7] = replace_field(rows[7], 9, "-1");
    refused(broken_csv("negative", rows), 2,
            at("negative") + ":8: column 9 (n1): a magnitude must not be negative, got -1");
    refused(broken_csv("trajectory", {"0,0,0,0,0,0,0", "1,0,0,0,0,0,0"}), 2,
            at("trajectory") + ":1: expected a header of 1 + 10 columns per joint");
    refused(broken_csv("one", {lines[0], lines[1]}), 2, at("one") + ": expected at least 2 samples to plot, got 1");
    // A run's pair must be the same trajectory.
    fs::create_directories(dir / "pair");
    write_file(dir / "pair" / "original.csv", read_file(dir / "good" / "reactions.csv"));
    rows = lines;
    rows.pop_back();
    std::string text;
    for (const auto& row : rows) text += row + "\n";
    write_file(dir / "pair" / "optimized.csv", text);
    refused("plot --csv " + quoted(dir / "pair"), 2, "optimized.csv: 1000 samples, but");
  }
  SUBCASE("bad options: exit 2") {
    refused("plot --csv " + quoted(dir / "good") + " --size 10x10", 2, "--size: '10x10' is not WIDTHxHEIGHT");
    refused("plot --csv " + quoted(dir / "good") + " --size 1200", 2, "--size: '1200' is not WIDTHxHEIGHT");
    refused("plot --csv " + quoted(dir / "good") + " --format jpg", 2, "--format: 'jpg' is not png, svg or both");
    refused("analyze --plot " + quoted(dir / "out") + " --plot-size 1x2", 2, "--plot-size: '1x2' is not WIDTHxHEIGHT");
    const Result moment = run_cfw("plot --csv " + quoted(dir / "good") + " --moment bearing");
    CHECK(moment.exit_code == 2);
    CHECK(moment.output.find("--moment: bearing not in {full,constraint}") != std::string::npos);
    const Result needs = run_cfw(kRun + " --plot-format png");
    CHECK(needs.exit_code == 2);
    CHECK(needs.output.find("--plot-format requires --plot") != std::string::npos);
  }
  SUBCASE("gnuplot not on PATH: exit 5, and run/analyze write no output at all") {
    fs::create_directories(dir / "nobin");
    const std::string message = "gnuplot not found: no executable 'gnuplot' in PATH (" + (dir / "nobin").string() + ")";
    refused("plot --csv " + quoted(dir / "good"), 5, message, dir / "nobin");
    refused(kRun + " --plot " + quoted(dir / "out" / "fig") + " --csv " + quoted(dir / "out" / "csv"), 5, message,
            dir / "nobin");
    refused("analyze --plot " + quoted(dir / "out" / "fig") + " --csv " + quoted(dir / "out" / "csv"), 5, message,
            dir / "nobin");
  }
  SUBCASE("gnuplot failing: exit 5 with its status and stderr; existing figures untouched, nothing left behind") {
    fs::create_directories(dir / "fake");
    const auto fake_gnuplot = [&](const std::string& body) {
      write_file(dir / "fake" / "gnuplot", "#!/bin/sh\n" + body);
      fs::permissions(dir / "fake" / "gnuplot", fs::perms::owner_all);
    };
    fake_gnuplot("echo 'figures.gp, line 7: unknown terminal' >&2\nexit 3\n");
    fs::create_directories(dir / "old");
    write_file(dir / "old" / "force.png", "old figure");
    const Result r = run_cfw("plot --csv " + quoted(dir / "good") + " --output " + quoted(dir / "old"), dir / "fake");
    INFO(r.output);
    CHECK(r.exit_code == 5);
    CHECK(r.output.find("error: gnuplot (" + (dir / "fake" / "gnuplot").string() +
                        ") failed with exit status 3:\n  figures.gp, line 7: unknown terminal") != std::string::npos);
    CHECK(entries(dir / "old") == std::set<std::string>{"force.png"});
    CHECK(read_file(dir / "old" / "force.png") == "old figure");
    // The directory the figures would go to is not created either.
    refused("plot --csv " + quoted(dir / "good"), 5, "gnuplot (", dir / "fake");
    refused(kRun + " --plot " + quoted(dir / "out") + " --csv " + quoted(dir / "out"), 5, "failed with exit status 3",
            dir / "fake");

    fake_gnuplot("exit 0\n");
    refused("plot --csv " + quoted(dir / "good"), 5, "gnuplot exited with status 0 but did not write force.png",
            dir / "fake");
    fake_gnuplot("kill -9 $$\n");
    refused("plot --csv " + quoted(dir / "good"), 5, "was killed by signal 9", dir / "fake");
    CHECK(entries(dir / "good") == std::set<std::string>{"reactions.csv"});
  }
  fs::remove_all(dir);
}

TEST_CASE("plot: what gnuplot says while succeeding is passed on as a warning, and the figures are drawn") {
  std::string real_gnuplot;
  for (const char* dir : {"/usr/bin", "/usr/local/bin", "/bin"})
    if (::access((std::string(dir) + "/gnuplot").c_str(), X_OK) == 0) {
      real_gnuplot = std::string(dir) + "/gnuplot";
      break;
    }
  REQUIRE_MESSAGE(!real_gnuplot.empty(), "gnuplot is needed (scripts/setup.sh installs gnuplot-nox)");
  const fs::path dir = fresh_directory("warning");
  REQUIRE(run_cfw("analyze --csv " + quoted(dir / "csv")).exit_code == 0);
  fs::create_directories(dir / "wrapper");
  write_file(dir / "wrapper" / "gnuplot",
             "#!/bin/sh\necho 'a gnuplot warning' >&2\nexec " + real_gnuplot + " \"$@\"\n");
  fs::permissions(dir / "wrapper" / "gnuplot", fs::perms::owner_all);
  const Result r =
      run_cfw("plot --csv " + quoted(dir / "csv") + " --output " + quoted(dir / "fig") + " --format png", dir / "wrapper");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("warning: gnuplot said:\n  a gnuplot warning") != std::string::npos);
  CHECK(entries(dir / "fig") == kPng);
  check_sizes(dir / "fig", kPng, 1200, 800);
  fs::remove_all(dir);
}
