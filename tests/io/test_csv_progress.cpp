#include <doctest/doctest.h>

#include <bpcm/io/csv.hpp>
#include <bpcm/io/progress.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

TEST_CASE("csv writer keeps every row written and checks the row width") {
  const auto path = std::filesystem::path(BPCM_TEST_BINARY_DIR) / "monitor.csv";
  {
    bpcm::csv_writer csv(path, {"t", "x"});
    csv.row({0.0, 1.5});
    csv.row({0.5, 2.5});
    CHECK_THROWS_WITH(csv.row({1.0}), doctest::Contains("a row of 1 values for 2 columns"));
    // Rows are flushed at once: readable while the writer is still open.
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    CHECK(text.str() == "t,x\n0,1.5\n0.5,2.5\n");
  }
}

TEST_CASE("progress line reports fraction, rate and ETA") {
  bpcm::progress p("run", false);
  const auto start = bpcm::progress::clock::now();
  const std::string text = p.line(2.0, 8.0, 1000, 42, start + std::chrono::seconds(10));
  CHECK(text.find("t = 2 / 8 s") != std::string::npos);
  CHECK(text.find("25.0 %") != std::string::npos);
  CHECK(text.find("42 particles") != std::string::npos);
  CHECK(text.find("ETA 30 s") != std::string::npos);
}
