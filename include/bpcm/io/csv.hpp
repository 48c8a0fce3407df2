#pragma once
/// \file
/// CSV histories (monitors): a header line, then one row per sample. Rows are flushed as they are
/// written, so a run that stops early keeps every sample taken so far.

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
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    out_.open(path, std::ios::trunc);
    require(static_cast<bool>(out_), "cannot open ", path.string(), " for writing");
    out_.precision(12);
    for (std::size_t i = 0; i < columns_.size(); ++i) out_ << (i ? "," : "") << columns_[i];
    out_ << '\n' << std::flush;
  }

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

 private:
  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::ofstream out_;
};

}  // namespace bpcm
