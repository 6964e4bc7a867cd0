#include "toolkit/common/csv_writer.h"

#include <charconv>
#include <cmath>
#include <set>
#include <system_error>

#include "toolkit/common/error.h"

namespace landkit::common {
namespace {

// Longest shortest-round-trip double: sign, 17 digits, point, "e-308".
constexpr std::size_t kDoubleBuffer = 32;

bool NeedsQuoting(const std::string& text) {
  return text.find_first_of(",\"\r\n") != std::string::npos;
}

}  // namespace

bool IsSnakeCaseName(const std::string& name) {
  if (name.empty() || name[0] < 'a' || name[0] > 'z') return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

std::string FormatDouble(double value) {
  // NaN sign is meaningless to readers; pandas and gnuplot both read "nan", "inf", "-inf".
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[kDoubleBuffer];
  const auto res = std::to_chars(buf, buf + kDoubleBuffer, value);
  return std::string(buf, res.ptr);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns,
                     CsvKind kind)
    : path_(path), columns_(std::move(columns)), kind_(kind) {
  const std::string file = path_.string();
  if (columns_.empty()) throw InternalError("CsvWriter " + file, "a CSV file needs at least one column");
  std::set<std::string> seen;
  for (const std::string& c : columns_) {
    if (!IsSnakeCaseName(c))
      throw InternalError("CsvWriter " + file, "column name '" + c + "' is not snake_case ([a-z][a-z0-9_]*)");
    if (!seen.insert(c).second)
      throw InternalError("CsvWriter " + file, "column name '" + c + "' appears twice");
  }
  if (kind_ == CsvKind::kTimeSeries && columns_.front() != "t")
    throw InternalError("CsvWriter " + file,
                        "a time series must have 't' as its first column, got '" + columns_.front() + "'");
  stream_.open(path_, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!stream_) throw ConfigError(file, "open", "cannot open the file for writing");
  line_.reserve(columns_.size() * 24);
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i) line_ += ',';
    line_ += columns_[i];
  }
  FinishLine();
}

CsvWriter::~CsvWriter() {
  if (!closed_) stream_.close();
}

void CsvWriter::CheckTime(double t) {
  if (kind_ != CsvKind::kTimeSeries) return;
  if (!std::isfinite(t))
    throw ConfigError(path_.string(), "t", "row " + std::to_string(rows_ + 1) + ": time is not finite");
  if (rows_ > 0 && !(t > last_t_))
    throw ConfigError(path_.string(), "t",
                      "row " + std::to_string(rows_ + 1) + ": time " + FormatDouble(t) +
                          " is not greater than the previous " + FormatDouble(last_t_));
  last_t_ = t;
}

void CsvWriter::WriteRow(std::span<const double> values) {
  if (closed_) throw InternalError("CsvWriter " + path_.string(), "the file is already closed");
  if (values.size() != columns_.size())
    throw InternalError("CsvWriter " + path_.string(), "row " + std::to_string(rows_ + 1) + " has " +
                                                           std::to_string(values.size()) + " values, the header has " +
                                                           std::to_string(columns_.size()));
  CheckTime(values[0]);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) line_ += ',';
    AppendDouble(values[i]);
  }
  FinishLine();
  ++rows_;
}

void CsvWriter::WriteRow(const std::vector<CsvCell>& cells) {
  if (closed_) throw InternalError("CsvWriter " + path_.string(), "the file is already closed");
  if (cells.size() != columns_.size())
    throw InternalError("CsvWriter " + path_.string(), "row " + std::to_string(rows_ + 1) + " has " +
                                                           std::to_string(cells.size()) + " cells, the header has " +
                                                           std::to_string(columns_.size()));
  if (kind_ == CsvKind::kTimeSeries) {
    const double* t = std::get_if<double>(&cells[0]);
    if (t == nullptr)
      throw ConfigError(path_.string(), "t", "row " + std::to_string(rows_ + 1) + ": time must be a number");
    CheckTime(*t);
  }
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) line_ += ',';
    AppendCell(cells[i]);
  }
  FinishLine();
  ++rows_;
}

void CsvWriter::AppendDouble(double value) {
  if (std::isnan(value)) {
    line_ += "nan";
  } else if (std::isinf(value)) {
    line_ += value > 0 ? "inf" : "-inf";
  } else {
    char buf[kDoubleBuffer];
    const auto res = std::to_chars(buf, buf + kDoubleBuffer, value);
    line_.append(buf, res.ptr);
  }
}

void CsvWriter::AppendCell(const CsvCell& cell) {
  if (const double* d = std::get_if<double>(&cell)) {
    AppendDouble(*d);
  } else if (const std::int64_t* i = std::get_if<std::int64_t>(&cell)) {
    line_ += std::to_string(*i);
  } else {
    const std::string& s = std::get<std::string>(cell);
    if (!NeedsQuoting(s)) {
      line_ += s;
      return;
    }
    line_ += '"';
    for (char c : s) {
      if (c == '"') line_ += '"';
      line_ += c;
    }
    line_ += '"';
  }
}

void CsvWriter::FinishLine() {
  line_ += '\n';
  stream_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  line_.clear();
  if (!stream_) throw ConfigError(path_.string(), "write", "writing the file failed");
}

void CsvWriter::Close() {
  if (closed_) return;
  closed_ = true;
  stream_.flush();
  const bool ok = static_cast<bool>(stream_);
  stream_.close();
  if (!ok || stream_.fail()) throw ConfigError(path_.string(), "close", "writing the file failed");
}

}  // namespace landkit::common
