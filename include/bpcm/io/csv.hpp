#pragma once
/// \file
/// CSV histories (monitors): a header line, then one row per sample. Rows are flushed as they are
/// written, so a run that stops early keeps every sample taken so far, and a restarted run can
/// continue a history from the length it had at the checkpoint (or start one in a new folder).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include "bpcm/core/error.hpp"

namespace bpcm {

class csv_writer {
 public:
  csv_writer(const std::filesystem::path& path, std::vector<std::string> columns)
      : path_(path), columns_(std::move(columns)) {
    start();
  }

  /// Continues the history of a file (a restarted run): keeps its first `keep` bytes, the
  /// header and the rows written up to the checkpoint (rows that the stopped run wrote after it
  /// are dropped), and appends. The file's header must be this one. Where the file does not
  /// exist (a restart into another folder) the history starts there, at the restart, with the
  /// header; continued() tells which.
  csv_writer(const std::filesystem::path& path, std::vector<std::string> columns,
             std::uintmax_t keep)
      : path_(path), columns_(std::move(columns)) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      start();
      return;
    }
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    require(!ec, path.string(), ": cannot continue the history: ", ec.message());
    require(size >= keep, path.string(), ": cannot continue the history: it has ", size,
            " bytes, fewer than the ", keep, " written up to the checkpoint");
    std::string first;
    {
      std::ifstream in(path);
      std::getline(in, first);
    }
    const std::string expected = header();
    require(first + '\n' == expected && keep >= expected.size(), path.string(),
            ": cannot continue the history: its header is '", first, "', expected '",
            expected.substr(0, expected.size() - 1), "'");
    std::filesystem::resize_file(path, keep);
    out_.open(path, std::ios::app);
    require(static_cast<bool>(out_), "cannot open ", path.string(), " for appending");
    out_.precision(12);
    continued_ = true;
  }

  /// Whether this writer continues an earlier history (false: a new file).
  bool continued() const { return continued_; }

  /// Appends one row; it must have one value per column.
  void row(std::initializer_list<double> values) { row(std::vector<double>(values)); }
  void row(const std::vector<double>& values) {
    require(values.size() == columns_.size(), path_.string(), ": a row of ", values.size(),
            " values for ", columns_.size(), " columns");
    for (std::size_t i = 0; i < values.size(); ++i) out_ << (i ? "," : "") << values[i];
    out_ << '\n' << std::flush;
    require(static_cast<bool>(out_), "writing ", path_.string(), " failed (disk full?)");
  }

  const std::filesystem::path& path() const { return path_; }
  /// Bytes in the file so far (every row is flushed): what a checkpoint keeps.
  std::uintmax_t bytes() const { return std::filesystem::file_size(path_); }

 private:
  /// A new file with the header line.
  void start() {
    if (path_.has_parent_path()) std::filesystem::create_directories(path_.parent_path());
    out_.open(path_, std::ios::trunc);
    require(static_cast<bool>(out_), "cannot open ", path_.string(), " for writing");
    out_.precision(12);
    out_ << header() << std::flush;
  }
  std::string header() const {
    std::string h;
    for (std::size_t i = 0; i < columns_.size(); ++i) h += (i ? "," : "") + columns_[i];
    return h + '\n';
  }
  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::ofstream out_;
  bool continued_ = false;
};

}  // namespace bpcm
