// CSV output in the one format every landkit analysis writes, so files open directly in
// PlotJuggler, pandas and gnuplot:
// - exactly one header row of unique snake_case names ([a-z][a-z0-9_]*);
// - time series: the first column is `t` (s) and time is finite and strictly increasing;
// - numbers in shortest round-trip form (std::to_chars): parsing a cell with strtod gives back
//   the identical double; non-finite values are written as nan, inf, -inf;
// - text cells are quoted (RFC 4180) only when they contain a comma, quote or line break.
// The header and the row widths are chosen by the calling code: breaking those rules is a bug
// and throws InternalError. Time values come from the data: a non-finite or non-increasing
// time throws ConfigError naming the file, and so do I/O errors (cannot open, write failed).
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace landkit::common {

enum class CsvKind {
  kTable,       // free columns (e.g. one row per body)
  kTimeSeries,  // first column `t`, strictly increasing
};

// One cell of a mixed row. Integers are written exactly; doubles as described above.
using CsvCell = std::variant<double, std::int64_t, std::string>;

// True if `name` is a valid column name: [a-z][a-z0-9_]*.
bool IsSnakeCaseName(const std::string& name);

// Formats a double in shortest round-trip form ("0.1", "1e-300", "nan", "-inf").
std::string FormatDouble(double value);

class CsvWriter {
 public:
  // Opens (truncates) `path` and writes the header. Throws InternalError if a column name is
  // not snake_case, repeated, or if a time series does not start with `t`; ConfigError if the
  // file cannot be opened. The parent directory must exist.
  CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns,
            CsvKind kind = CsvKind::kTable);
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  // Closes the file; errors at this point are not reported (call Close() to see them).
  ~CsvWriter();

  // Writes one row; values.size() must equal the column count (else InternalError). For a
  // time series values[0] is t and must be finite and greater than the previous row's t
  // (else ConfigError).
  // Does not allocate after the first rows have grown the internal line buffer.
  void WriteRow(std::span<const double> values);
  void WriteRow(std::initializer_list<double> values) {
    WriteRow(std::span<const double>(values.begin(), values.size()));
  }
  // Mixed row (text, integers, doubles). For a time series the first cell must be a double.
  void WriteRow(const std::vector<CsvCell>& cells);

  // Flushes and closes; throws ConfigError if any write failed. Idempotent.
  void Close();

  const std::filesystem::path& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows_written() const { return rows_; }

 private:
  void CheckTime(double t);
  void AppendCell(const CsvCell& cell);
  void AppendDouble(double value);
  void FinishLine();

  std::filesystem::path path_;
  std::vector<std::string> columns_;
  CsvKind kind_;
  std::ofstream stream_;
  std::string line_;
  std::size_t rows_ = 0;
  double last_t_ = 0.0;
  bool closed_ = false;
};

}  // namespace landkit::common
