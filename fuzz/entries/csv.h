#pragma once
// Fuzz entry: CSV text through ParseCsv and every typed column accessor. Accepted tables have
// as many cells in each row as header names; accessors return a value or an error message.

#include <cstdint>
#include <string>

#include "estimator/io/csv.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

inline int FuzzCsv(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto table = ParseCsv(text, "fuzz.csv");
  if (!table.ok()) return 0;
  const auto& names = table->names();
  for (const std::string& name : names) {
    if (table->Index(name) < 0) ContractViolation("CSV header name has no index");
    auto d = table->Doubles(name);
    auto dn = table->Doubles(name, /*allow_non_finite=*/true);
    auto i = table->Int64s(name);
    auto s = table->Strings(name);
    if (!s.ok() || s->size() != table->rows()) ContractViolation("CSV strings column incomplete");
    if (d.ok() && !dn.ok()) ContractViolation("CSV finite column rejected when non-finite allowed");
    if (!d.ok() && d.error().empty()) ContractViolation("CSV error without a message");
    if (!i.ok() && i.error().empty()) ContractViolation("CSV error without a message");
  }
  for (size_t r = 0; r < table->rows(); ++r) {
    for (int c = 0; c < static_cast<int>(names.size()); ++c) (void)table->Cell(r, c).size();
    (void)table->LineOf(r);
  }
  (void)table->Doubles("no such column");
  return 0;
}

}  // namespace omnilivo::fuzz
