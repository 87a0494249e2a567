#include "estimator/io/csv.h"

#include <charconv>
#include <cmath>
#include <set>
#include <sstream>
#include <system_error>

namespace omnilivo {
namespace {

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::string quoteIfNeeded(const std::string& s) {
  if (!s.empty() && s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string joinLine(const std::vector<std::string>& cells) {
  std::string line;
  for (size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + cells[i];
  return line + "\n";
}

struct Record {
  std::vector<std::string> cells;
  int line = 0;
};

// Splits `text` into records (RFC 4180: quoted cells may hold ',', '""' and line breaks).
// Entirely empty lines are skipped.
Result<std::vector<Record>> splitRecords(const std::string& text, const std::string& source) {
  std::vector<Record> records;
  size_t i = 0;
  int line = 1;
  const size_t n = text.size();
  while (i < n) {
    Record rec;
    rec.line = line;
    if (text[i] == '\n' || (text[i] == '\r' && i + 1 < n && text[i + 1] == '\n')) {
      i += text[i] == '\r' ? 2 : 1;
      ++line;
      continue;  // empty line
    }
    while (true) {
      std::string cell;
      if (i < n && text[i] == '"') {
        const int start_line = line;
        ++i;
        bool closed = false;
        while (i < n) {
          if (text[i] == '"') {
            if (i + 1 < n && text[i + 1] == '"') {
              cell += '"';
              i += 2;
              continue;
            }
            ++i;
            closed = true;
            break;
          }
          if (text[i] == '\n') ++line;
          cell += text[i++];
        }
        if (!closed) {
          return Error{source + ":" + std::to_string(start_line) + ": column " +
                       std::to_string(rec.cells.size() + 1) + ": unterminated quoted cell"};
        }
        const bool at_end = i >= n || text[i] == ',' || text[i] == '\n' ||
                            (text[i] == '\r' && i + 1 < n && text[i + 1] == '\n');
        if (!at_end) {
          return Error{source + ":" + std::to_string(line) + ": column " +
                       std::to_string(rec.cells.size() + 1) +
                       ": unexpected character after a closing quote: '" + text.substr(i, 1) + "'"};
        }
      } else {
        while (i < n && text[i] != ',' && text[i] != '\n' &&
               !(text[i] == '\r' && i + 1 < n && text[i + 1] == '\n')) {
          cell += text[i++];
        }
      }
      rec.cells.push_back(std::move(cell));
      if (i < n && text[i] == ',') {
        ++i;
        continue;
      }
      if (i < n) {  // line end
        i += text[i] == '\r' ? 2 : 1;
        ++line;
      }
      break;
    }
    records.push_back(std::move(rec));
  }
  return records;
}

std::string ordinal(int column, const std::string& name) {
  return "column " + std::to_string(column + 1) + " '" + name + "'";
}

}  // namespace

std::string CsvCell::format() const {
  switch (kind_) {
    case Kind::kInt:
      return std::to_string(i_);
    case Kind::kDouble: {
      if (std::isnan(d_)) return "nan";
      if (std::isinf(d_)) return d_ > 0 ? "inf" : "-inf";
      char buf[64];
      auto res = std::to_chars(buf, buf + sizeof(buf), d_);
      return std::string(buf, res.ptr);
    }
    case Kind::kText:
    default:
      return quoteIfNeeded(s_);
  }
}

CsvWriter::CsvWriter(std::string path, std::vector<std::string> header, std::ofstream out)
    : path_(std::move(path)), header_(std::move(header)), out_(std::move(out)) {}

Result<CsvWriter> CsvWriter::open(const std::string& path, std::vector<std::string> header) {
  if (header.empty()) return Error{path + ": a CSV header needs at least one column"};
  std::set<std::string> seen;
  for (size_t i = 0; i < header.size(); ++i) {
    const std::string& name = header[i];
    if (name.empty() || trim(name) != name || name[0] == '#') {
      return Error{path + ": header column " + std::to_string(i + 1) + " '" + name +
                   "' must be non-empty, without surrounding spaces, not starting with '#'"};
    }
    if (!seen.insert(name).second) {
      return Error{path + ": header column " + std::to_string(i + 1) + " '" + name +
                   "' is given twice"};
    }
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{path + ": cannot open for writing"};
  std::vector<std::string> cells;
  for (const std::string& name : header) cells.push_back(quoteIfNeeded(name));
  out << joinLine(cells);
  out.flush();
  if (!out) return Error{path + ": write failed"};
  return CsvWriter(path, std::move(header), std::move(out));
}

Status CsvWriter::writeRow(const std::vector<CsvCell>& row) {
  if (!out_.is_open()) return Error{path_ + ": write after Close()"};
  if (row.size() != header_.size()) {
    return Error{path_ + ": row " + std::to_string(rows_ + 1) + " has " +
                 std::to_string(row.size()) + " cells, the header has " +
                 std::to_string(header_.size())};
  }
  std::vector<std::string> cells;
  cells.reserve(row.size());
  for (const CsvCell& c : row) cells.push_back(c.format());
  out_ << joinLine(cells);
  out_.flush();
  if (!out_) return Error{path_ + ": write failed at row " + std::to_string(rows_ + 1)};
  ++rows_;
  return Status::success();
}

Status CsvWriter::close() {
  if (!out_.is_open()) return Status::success();
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || !out_) return Error{path_ + ": write failed on close"};
  return Status::success();
}

int CsvTable::index(const std::string& column) const {
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == column) return static_cast<int>(i);
  }
  return -1;
}

Result<int> CsvTable::Column(const std::string& column) const {
  const int c = index(column);
  if (c >= 0) return c;
  std::string known;
  for (const std::string& n : names_) known += (known.empty() ? "" : ", ") + n;
  return Error{source_ + ": no column '" + column + "' (columns: " + known + ")"};
}

Result<std::vector<double>> CsvTable::doubles(const std::string& column,
                                              bool allow_non_finite) const {
  Result<int> c = Column(column);
  if (!c) return Error{c.error()};
  std::vector<double> out(cells_.size());
  for (size_t r = 0; r < cells_.size(); ++r) {
    std::string text = trim(cells_[r][*c]);
    if (!text.empty() && text[0] == '+') text.erase(0, 1);
    const char* end = text.data() + text.size();
    auto res = std::from_chars(text.data(), end, out[r]);
    const std::string where =
        source_ + ":" + std::to_string(lines_[r]) + ": " + ordinal(*c, column);
    if (text.empty() || text[0] == '+' || res.ptr != end ||
        (res.ec != std::errc() && res.ec != std::errc::result_out_of_range)) {
      return Error{where + ": malformed number '" + cells_[r][*c] + "'"};
    }
    if (res.ec == std::errc::result_out_of_range || !std::isfinite(out[r])) {
      if (!allow_non_finite || res.ec == std::errc::result_out_of_range) {
        return Error{where + ": non-finite or out-of-range number '" + cells_[r][*c] + "'"};
      }
    }
  }
  return out;
}

Result<std::vector<int64_t>> CsvTable::int64s(const std::string& column) const {
  Result<int> c = Column(column);
  if (!c) return Error{c.error()};
  std::vector<int64_t> out(cells_.size());
  for (size_t r = 0; r < cells_.size(); ++r) {
    std::string text = trim(cells_[r][*c]);
    if (!text.empty() && text[0] == '+') text.erase(0, 1);
    const char* end = text.data() + text.size();
    auto res = std::from_chars(text.data(), end, out[r]);
    if (text.empty() || text[0] == '+' || res.ec != std::errc() || res.ptr != end) {
      return Error{source_ + ":" + std::to_string(lines_[r]) + ": " + ordinal(*c, column) +
                   ": malformed integer '" + cells_[r][*c] + "'"};
    }
  }
  return out;
}

Result<std::vector<std::string>> CsvTable::strings(const std::string& column) const {
  Result<int> c = Column(column);
  if (!c) return Error{c.error()};
  std::vector<std::string> out;
  out.reserve(cells_.size());
  for (const auto& row : cells_) out.push_back(row[*c]);
  return out;
}

Result<CsvTable> parseCsv(const std::string& text, const std::string& source_name) {
  Result<std::vector<Record>> records = splitRecords(text, source_name);
  if (!records) return Error{records.error()};
  if (records->empty()) return Error{source_name + ": empty CSV (no header line)"};
  CsvTable table;
  table.source_ = source_name;
  const Record& header = records->front();
  std::set<std::string> seen;
  for (size_t i = 0; i < header.cells.size(); ++i) {
    std::string name = header.cells[i];
    if (i == 0 && !name.empty() && name[0] == '#') name.erase(0, 1);
    name = trim(name);
    if (name.empty() || !seen.insert(name).second) {
      return Error{source_name + ":" + std::to_string(header.line) + ": header column " +
                   std::to_string(i + 1) +
                   (name.empty() ? " is empty" : " '" + name + "' is given twice")};
    }
    table.names_.push_back(name);
  }
  for (size_t r = 1; r < records->size(); ++r) {
    Record& rec = (*records)[r];
    if (rec.cells.size() != table.names_.size()) {
      return Error{source_name + ":" + std::to_string(rec.line) + ": expected " +
                   std::to_string(table.names_.size()) + " cells (header at line " +
                   std::to_string(header.line) + "), got " + std::to_string(rec.cells.size())};
    }
    table.cells_.push_back(std::move(rec.cells));
    table.lines_.push_back(rec.line);
  }
  return table;
}

Result<CsvTable> readCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open the CSV file"};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Error{path + ": read error"};
  return parseCsv(text.str(), path);
}

}  // namespace omnilivo
