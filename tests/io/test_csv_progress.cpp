#include <doctest/doctest.h>

#include <bpcm/io/csv.hpp>
#include <bpcm/observe/progress.hpp>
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

TEST_CASE("csv writer continues a history from the length it had at a checkpoint") {
  const auto path = std::filesystem::path(BPCM_TEST_BINARY_DIR) / "resumed.csv";
  std::uintmax_t at_checkpoint = 0;
  {
    bpcm::csv_writer csv(path, {"t", "x"});
    csv.row({0.0, 1.5});
    at_checkpoint = csv.bytes();
    csv.row({0.5, 2.5});  // written after the checkpoint by the run that stopped
  }
  CHECK(at_checkpoint == std::string("t,x\n0,1.5\n").size());
  {
    bpcm::csv_writer csv(path, {"t", "x"}, at_checkpoint);
    csv.row({0.5, 2.75});
    CHECK(csv.bytes() == std::filesystem::file_size(path));
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  CHECK(text.str() == "t,x\n0,1.5\n0.5,2.75\n");

  CHECK_THROWS_WITH(bpcm::csv_writer(path, {"t", "y"}, at_checkpoint),
                    doctest::Contains("resumed.csv: cannot continue the history: its header is "
                                      "'t,x', expected 't,y'"));
  CHECK_THROWS_WITH(bpcm::csv_writer(path, {"t", "x"}, 1000),
                    doctest::Contains("it has 19 bytes, fewer than the 1000 written up to the "
                                      "checkpoint"));
  // A restart into a folder without the history starts it there, header first.
  const auto fresh = path.parent_path() / "fresh_folder" / "resumed.csv";
  std::filesystem::remove_all(fresh.parent_path());
  {
    bpcm::csv_writer csv(fresh, {"t", "x"}, at_checkpoint);
    CHECK_FALSE(csv.continued());
    csv.row({0.5, 2.75});
  }
  std::ifstream again(fresh);
  std::stringstream started;
  started << again.rdbuf();
  CHECK(started.str() == "t,x\n0.5,2.75\n");
  CHECK(bpcm::csv_writer(path, {"t", "x"}, at_checkpoint).continued());
}
