#pragma once
// Small CSV helpers (RFC 4180 quoting, ',' separator, '\n' line ends) for ground-truth velocity /
// bias / exposure files and per-frame logs. CsvWriter streams rows under a header and flushes each
// row, so a run that stops early leaves a valid file. readCsv returns named columns; typed
// accessors report malformed numbers with file, line and column. Doubles are written in shortest
// round-trip form and integers exactly, so write-then-read reproduces every cell.

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "estimator/core/status.h"

namespace omnilivo {

/// One cell: an integer (e.g. t_ns, exact), a double (NaN/inf written as nan/inf/-inf) or text.
class CsvCell {
 public:
  enum class Kind { kInt, kDouble, kText };
  CsvCell(int v) : kind_(Kind::kInt), i_(v) {}                                       // NOLINT
  CsvCell(long v) : kind_(Kind::kInt), i_(v) {}                                      // NOLINT
  CsvCell(long long v) : kind_(Kind::kInt), i_(v) {}                                 // NOLINT
  CsvCell(unsigned v) : kind_(Kind::kInt), i_(v) {}                                  // NOLINT
  CsvCell(unsigned long v) : kind_(Kind::kInt), i_(static_cast<int64_t>(v)) {}       // NOLINT
  CsvCell(unsigned long long v) : kind_(Kind::kInt), i_(static_cast<int64_t>(v)) {}  // NOLINT
  CsvCell(double v) : kind_(Kind::kDouble), d_(v) {}                                 // NOLINT
  CsvCell(float v) : kind_(Kind::kDouble), d_(v) {}                                  // NOLINT
  CsvCell(const char* v) : kind_(Kind::kText), s_(v) {}                              // NOLINT
  CsvCell(std::string v) : kind_(Kind::kText), s_(std::move(v)) {}                   // NOLINT

  /// The cell as CSV text (quoted when it holds ',', '"', '\r', '\n', or is empty text).
  std::string format() const;

 private:
  Kind kind_;
  int64_t i_ = 0;
  double d_ = 0.0;
  std::string s_;
};

class CsvWriter {
 public:
  /// Creates (truncates) `path` and writes the header. Names must be non-empty and unique.
  static Result<CsvWriter> open(const std::string& path, std::vector<std::string> header);

  /// Appends one row (as many cells as header names) and flushes it.
  Status writeRow(const std::vector<CsvCell>& row);
  /// Flushes and closes; later writes fail. Also done by the destructor.
  Status close();

  const std::string& path() const { return path_; }
  int64_t rows_written() const { return rows_; }

 private:
  CsvWriter(std::string path, std::vector<std::string> header, std::ofstream out);
  std::string path_;
  std::vector<std::string> header_;
  std::ofstream out_;
  int64_t rows_ = 0;
};

/// A CSV file read as text cells under a header, with typed column accessors.
class CsvTable {
 public:
  const std::string& source() const { return source_; }
  const std::vector<std::string>& names() const { return names_; }
  size_t rows() const { return cells_.size(); }
  bool has(const std::string& column) const { return index(column) >= 0; }
  /// Index of a column, -1 when absent.
  int index(const std::string& column) const;
  /// Line (1-based) in the file where data row `row` starts.
  int lineOf(size_t row) const { return lines_[row]; }
  const std::string& cell(size_t row, int column) const { return cells_[row][column]; }

  /// A whole column as numbers; errors name file, line, column and text. Surrounding spaces are
  /// ignored. NaN/inf ("nan", "inf", "-inf") are errors unless `allow_non_finite`.
  Result<std::vector<double>> doubles(const std::string& column,
                                      bool allow_non_finite = false) const;
  Result<std::vector<int64_t>> int64s(const std::string& column) const;
  Result<std::vector<std::string>> strings(const std::string& column) const;

 private:
  friend Result<CsvTable> parseCsv(const std::string& text, const std::string& source_name);
  Result<int> Column(const std::string& column) const;

  std::string source_;
  std::vector<std::string> names_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<int> lines_;
};

/// Reads a CSV file: the first line is the header (a leading '#' is dropped, as in EuRoC files),
/// every later non-empty line a row with as many cells as the header. Errors name file, line and
/// (for a count mismatch) the number of cells found.
Result<CsvTable> readCsv(const std::string& path);
Result<CsvTable> parseCsv(const std::string& text, const std::string& source_name);

}  // namespace omnilivo
