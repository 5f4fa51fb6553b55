#include "sable/io/series_writer.hpp"

#include <cstdio>

#include "sable/core/error.hpp"

namespace sable {

SeriesWriter::SeriesWriter(const std::string& path, std::vector<Column> columns)
    : out_(path), path_(path), columns_(std::move(columns)) {
  if (!out_) throw RunError(path + ": cannot write the series file");
  for (std::size_t k = 0; k < columns_.size(); ++k)
    out_ << (k ? "," : "") << columns_[k].name << " [" << columns_[k].unit << "]";
  out_ << "\n";
  out_.flush();
}

void SeriesWriter::row(const std::vector<double>& values) {
  char buf[32];
  for (std::size_t k = 0; k < values.size(); ++k) {
    // 17 significant digits: the double round-trips exactly.
    std::snprintf(buf, sizeof buf, "%.17g", values[k]);
    out_ << (k ? "," : "") << buf;
  }
  out_ << "\n";
  out_.flush();
  if (!out_) throw RunError(path_ + ": write failed (disk full?)");
}

}  // namespace sable
