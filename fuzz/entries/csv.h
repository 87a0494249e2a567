#pragma once
// Fuzz entry: CSV text through parseCsv and every typed column accessor. Accepted tables have
// as many cells in each row as header names; accessors return a value or an error message.

#include <cstdint>
#include <string>

#include "estimator/io/csv.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

inline int fuzzCsv(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto table = parseCsv(text, "fuzz.csv");
  if (!table.ok()) return 0;
  const auto& names = table->names();
  for (const std::string& name : names) {
    if (table->index(name) < 0) contractViolation("CSV header name has no index");
    auto d = table->doubles(name);
    auto dn = table->doubles(name, /*allow_non_finite=*/true);
    auto i = table->int64s(name);
    auto s = table->strings(name);
    if (!s.ok() || s->size() != table->rows()) contractViolation("CSV strings column incomplete");
    if (d.ok() && !dn.ok()) contractViolation("CSV finite column rejected when non-finite allowed");
    if (!d.ok() && d.error().empty()) contractViolation("CSV error without a message");
    if (!i.ok() && i.error().empty()) contractViolation("CSV error without a message");
  }
  for (size_t r = 0; r < table->rows(); ++r) {
    for (int c = 0; c < static_cast<int>(names.size()); ++c) (void)table->cell(r, c).size();
    (void)table->lineOf(r);
  }
  (void)table->doubles("no such column");
  return 0;
}

}  // namespace omnilivo::fuzz
