// The time series of a run: one CSV row per output step, a header naming each column with its
// unit, e.g. "time [s]". Columns are fixed when the writer is made.
#pragma once

#include <fstream>
#include <string>
#include <vector>

namespace sable {

struct Column {
  std::string name;
  std::string unit;
};

class SeriesWriter {
 public:
  SeriesWriter(const std::string& path, std::vector<Column> columns);
  void row(const std::vector<double>& values);
  const std::vector<Column>& columns() const { return columns_; }

 private:
  std::ofstream out_;
  std::string path_;
  std::vector<Column> columns_;
};

}  // namespace sable
