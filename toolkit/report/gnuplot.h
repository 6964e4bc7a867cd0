// PNG plots through gnuplot (pngcairo), the plot format of every landkit analysis.
//
// Each plot is a gnuplot script written beside its PNG (`<name>.gp` next to `<name>.png`) and
// run with the PNG's directory as working directory, so data files are named relative to that
// directory and a user re-renders (or edits and re-renders) with `cd <dir> && gnuplot <name>.gp`.
// gnuplot is an optional run-time dependency: when it is not installed the script is still
// written, the result says kSkipped and one warning per renderer says plots were skipped; the
// analysis' CSV files are unaffected. Failures are statuses, never exceptions.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "toolkit/common/enum_names.h"

namespace landkit::report {

enum class PlotStatus {
  kRendered,  // gnuplot exited 0 and the PNG exists
  kSkipped,   // gnuplot is not available; the script was written
  kFailed,    // the script could not be written, or gnuplot failed (message has its stderr)
};

struct PlotResult {
  PlotStatus status = PlotStatus::kFailed;
  std::filesystem::path png;
  std::filesystem::path script;
  std::string message;  // empty on success, else why (first lines of gnuplot's stderr)
  bool ok() const { return status == PlotStatus::kRendered; }
};

inline constexpr common::EnumSpelling<PlotStatus> kPlotStatusNames[] = {
    {PlotStatus::kRendered, "rendered"},
    {PlotStatus::kSkipped, "skipped"},
    {PlotStatus::kFailed, "failed"},
};
const char* ToString(PlotStatus status);  // "rendered", "skipped", "failed"

struct GnuplotOptions {
  // Program name looked up on PATH, or a path containing '/'.
  std::string executable = "gnuplot";
  int width = 1000, height = 600;  // PNG size, pixels
  // The one "plots skipped" warning per renderer goes to *warnings (nullptr: std::cerr) unless
  // warn is false.
  bool warn = true;
  std::ostream* warnings = nullptr;
};

// A horizontal dashed line, e.g. a torque limit. With `symmetric`, also drawn at -value.
struct LimitLine {
  double value = 0.0;
  std::string label;
  bool symmetric = false;
};

// "y columns vs t" line plot of a time-series CSV (first column t).
struct TimePlotSpec {
  std::string title;
  std::string x_label = "t [s]";
  std::string y_label;
  std::vector<std::string> y_columns;  // names from the CSV header, drawn in this order
  std::vector<LimitLine> limits;
};

// Absolute path of `name` on PATH (or `name` itself if it contains '/' and is executable);
// empty if not found.
std::filesystem::path FindExecutable(const std::string& name);

// The column names of a CSV file's header row (split on ','; quoted names are not supported
// because landkit headers are snake_case). Empty if the file cannot be read.
std::vector<std::string> ReadCsvHeader(const std::filesystem::path& csv);

// Quotes `text` as a gnuplot single-quoted string ('it''s').
std::string GnuplotQuote(const std::string& text);

// The script body (without terminal/output lines) for a TimePlotSpec over a CSV whose header
// is `header`, reading the file `data_name` (as seen from the script's directory). Returns an
// empty string and sets *error when a requested column is missing or the first column is not t.
std::string TimeSeriesScript(const std::string& data_name, const std::vector<std::string>& header,
                             const TimePlotSpec& spec, std::string* error);

class GnuplotRenderer {
 public:
  explicit GnuplotRenderer(GnuplotOptions options = {});

  // True if the gnuplot executable was found when the renderer was made.
  bool available() const { return !gnuplot_path_.empty(); }
  const std::filesystem::path& gnuplot_path() const { return gnuplot_path_; }

  // Writes `<png without extension>.gp` = terminal/output lines + script_body, then runs gnuplot
  // on it from png's directory (which must exist). Blocks until gnuplot exits.
  PlotResult RenderPng(const std::filesystem::path& png, const std::string& script_body);

  // Line plot of spec.y_columns against t from `csv`, written to `png`. The CSV is referenced
  // by file name when it sits in png's directory, else by absolute path.
  PlotResult PlotTimeSeries(const std::filesystem::path& csv, const std::filesystem::path& png,
                            const TimePlotSpec& spec);

 private:
  PlotResult Skipped(PlotResult result);

  GnuplotOptions options_;
  std::filesystem::path gnuplot_path_;
  bool warned_ = false;
};

}  // namespace landkit::report
