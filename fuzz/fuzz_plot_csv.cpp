// The CSV directories that cfw plot reads (apps/cfw/plot.cpp, read_csv_directory): the input is
// reactions.csv (cfw analyze --csv), or, when it holds a form feed, original.csv before it and
// optimized.csv after it (cfw run --csv).
#include "fuzz_support.hpp"

#include "plot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = cfw::fuzz::text(data, size);
  const std::filesystem::path directory = cfw::fuzz::scratch() / "csv";
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  const auto split = input.find('\f');
  if (split == std::string::npos) {
    cfw::fuzz::write("csv/reactions.csv", input);
  } else {
    cfw::fuzz::write("csv/original.csv", input.substr(0, split));
    cfw::fuzz::write("csv/optimized.csv", input.substr(split + 1));
  }
  cfw::fuzz::expect_clean_errors([&] {
    const cfw::plot::Data plotted = cfw::plot::read_csv_directory(directory.string(), cfw::MomentMode::full);
    cfw::fuzz::require(plotted.time.size() >= 2 && plotted.time.allFinite(), "at least 2 finite times");
    for (const cfw::plot::Series& series : plotted.series)
      cfw::fuzz::require(series.force.rows() == plotted.time.size() && series.force.allFinite() &&
                             series.moment.allFinite(),
                         "one finite row per time in every series");
  });
  return 0;
}
