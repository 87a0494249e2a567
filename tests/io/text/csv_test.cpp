// CsvWriter / ReadCsv: errors name file, line and column; write-then-read reproduces every cell.

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "estimator/io/csv.h"
#include "tests/io/text/text_test_util.h"

namespace omnilivo {
namespace {

void ExpectContains(const std::string& msg, const std::vector<std::string>& pieces) {
  for (const std::string& p : pieces) {
    EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' missing from: " << msg;
  }
}

TEST(Csv, WritesHeaderAndRowsAndReadsNamedColumns) {
  const std::string path = test::MakeTempDir() + "velocity.csv";
  Result<CsvWriter> w = CsvWriter::Open(path, {"t_ns", "vx", "label"});
  ASSERT_TRUE(w.ok()) << w.error();
  ASSERT_TRUE(w->WriteRow({int64_t{1700000000123456789}, 0.1, "a,b"}).ok());
  ASSERT_TRUE(w->WriteRow({2, -1.5e-300, std::string("say \"hi\"")}).ok());
  EXPECT_EQ(w->rows_written(), 2);
  // Each row is flushed: the file is complete while the writer is still open.
  EXPECT_EQ(test::ReadFile(path),
            "t_ns,vx,label\n1700000000123456789,0.1,\"a,b\"\n2,-1.5e-300,\"say \"\"hi\"\"\"\n");
  ASSERT_TRUE(w->Close().ok());
  EXPECT_FALSE(w->WriteRow({3, 0.0, "x"}).ok());

  Result<CsvTable> t = ReadCsv(path);
  ASSERT_TRUE(t.ok()) << t.error();
  EXPECT_EQ(t->names(), (std::vector<std::string>{"t_ns", "vx", "label"}));
  ASSERT_EQ(t->rows(), 2u);
  EXPECT_EQ(t->LineOf(1), 3);
  Result<std::vector<int64_t>> ts = t->Int64s("t_ns");
  ASSERT_TRUE(ts.ok()) << ts.error();
  EXPECT_EQ((*ts)[0], 1700000000123456789);  // exact: not through a double
  Result<std::vector<double>> vx = t->Doubles("vx");
  ASSERT_TRUE(vx.ok()) << vx.error();
  EXPECT_EQ((*vx)[0], 0.1);
  EXPECT_EQ((*vx)[1], -1.5e-300);
  Result<std::vector<std::string>> labels = t->Strings("label");
  ASSERT_TRUE(labels.ok());
  EXPECT_EQ((*labels)[1], "say \"hi\"");
}

TEST(Csv, MalformedNumberNamesFileLineAndColumn) {
  const std::string dir = test::MakeTempDir();
  const std::string path = test::WriteFile(dir, "bias.csv", "t_ns,bgx\n1,0.5\n2,0.5x\n");
  Result<CsvTable> t = ReadCsv(path);
  ASSERT_TRUE(t.ok()) << t.error();
  Result<std::vector<double>> v = t->Doubles("bgx");
  ASSERT_FALSE(v.ok());
  ExpectContains(v.error(), {path + ":3:", "column 2 'bgx'", "'0.5x'"});

  const std::string path2 = test::WriteFile(dir, "ints.csv", "t_ns,x\n1.5,0\n");
  Result<CsvTable> t2 = ReadCsv(path2);
  ASSERT_TRUE(t2.ok());
  Result<std::vector<int64_t>> i = t2->Int64s("t_ns");
  ASSERT_FALSE(i.ok());
  ExpectContains(i.error(), {path2 + ":2:", "column 1 't_ns'", "integer", "'1.5'"});

  const std::string path3 = test::WriteFile(dir, "empty_cell.csv", "a,b\n1,\n");
  Result<std::vector<double>> e = ReadCsv(path3)->Doubles("b");
  ASSERT_FALSE(e.ok());
  ExpectContains(e.error(), {path3 + ":2:", "column 2 'b'", "malformed number"});
}

TEST(Csv, NonFiniteNumbersAreRejectedUnlessAllowed) {
  Result<CsvTable> t = ParseCsv("sigma\n1\nnan\n-inf\n", "log.csv");
  ASSERT_TRUE(t.ok()) << t.error();
  Result<std::vector<double>> strict = t->Doubles("sigma");
  ASSERT_FALSE(strict.ok());
  ExpectContains(strict.error(), {"log.csv:3:", "'sigma'", "'nan'"});
  Result<std::vector<double>> lax = t->Doubles("sigma", /*allow_non_finite=*/true);
  ASSERT_TRUE(lax.ok()) << lax.error();
  EXPECT_TRUE(std::isnan((*lax)[1]));
  EXPECT_EQ((*lax)[2], -std::numeric_limits<double>::infinity());
}

TEST(Csv, WrongColumnCountNamesFileAndLine) {
  const std::string path =
      test::WriteFile(test::MakeTempDir(), "exposure.csv", "t_ns,cam0,cam1\n1,2,3\n\n4,5\n");
  Result<CsvTable> t = ReadCsv(path);
  ASSERT_FALSE(t.ok());
  ExpectContains(t.error(), {path + ":4:", "expected 3 cells", "got 2"});
}

TEST(Csv, MissingColumnListsTheColumns) {
  Result<CsvTable> t = ParseCsv("a,b\n1,2\n", "m.csv");
  ASSERT_TRUE(t.ok());
  Result<std::vector<double>> c = t->Doubles("c");
  ASSERT_FALSE(c.ok());
  ExpectContains(c.error(), {"m.csv", "'c'", "a, b"});
}

TEST(Csv, QuotingErrorsNameTheLine) {
  Result<CsvTable> a = ParseCsv("a,b\n1,\"open\n2,3\n", "q.csv");
  ASSERT_FALSE(a.ok());
  ExpectContains(a.error(), {"q.csv:2:", "column 2", "unterminated"});
  Result<CsvTable> b = ParseCsv("a,b\n1,\"x\"y\n", "q2.csv");
  ASSERT_FALSE(b.ok());
  ExpectContains(b.error(), {"q2.csv:2:", "column 2", "'y'"});
}

TEST(Csv, HeaderAndLineEndingVariants) {
  // EuRoC-style '#' header, CRLF line ends, spaces around numbers, a quoted line break.
  Result<CsvTable> t =
      ParseCsv("#timestamp [ns],w_x\r\n10, 0.5 \r\n\"2\n0\",1\r\n30,2", "euroc.csv");
  ASSERT_TRUE(t.ok()) << t.error();
  EXPECT_EQ(t->names(), (std::vector<std::string>{"timestamp [ns]", "w_x"}));
  ASSERT_EQ(t->rows(), 3u);
  EXPECT_EQ(t->LineOf(2), 5);  // the quoted cell spans lines 3-4
  EXPECT_EQ(t->Cell(1, 0), "2\n0");
  Result<std::vector<double>> w = t->Doubles("w_x");
  ASSERT_TRUE(w.ok()) << w.error();
  EXPECT_EQ(*w, (std::vector<double>{0.5, 1.0, 2.0}));

  EXPECT_FALSE(ParseCsv("", "empty.csv").ok());
  Result<CsvTable> dup = ParseCsv("a,a\n", "dup.csv");
  ASSERT_FALSE(dup.ok());
  ExpectContains(dup.error(), {"dup.csv:1:", "'a'", "twice"});
}

TEST(Csv, WriterRejectsBadHeadersAndRows) {
  const std::string dir = test::MakeTempDir();
  EXPECT_FALSE(CsvWriter::Open(dir + "a.csv", {}).ok());
  Result<CsvWriter> dup = CsvWriter::Open(dir + "b.csv", {"x", "x"});
  ASSERT_FALSE(dup.ok());
  ExpectContains(dup.error(), {dir + "b.csv", "'x'", "twice"});
  EXPECT_FALSE(CsvWriter::Open(dir + "c.csv", {" x"}).ok());
  EXPECT_FALSE(CsvWriter::Open(dir + "no_such_dir/d.csv", {"x"}).ok());
  Result<CsvWriter> w = CsvWriter::Open(dir + "e.csv", {"x", "y"});
  ASSERT_TRUE(w.ok());
  Status s = w->WriteRow({1.0});
  ASSERT_FALSE(s.ok());
  ExpectContains(s.error(), {dir + "e.csv", "row 1", "1 cells", "header has 2"});
}

// ---- Round-trip property -------------------------------------------------------------------

enum class Kind { kInt, kDouble, kText };

struct Column {
  std::string name;
  Kind kind;
  std::vector<int64_t> ints;
  std::vector<double> doubles;
  std::vector<std::string> texts;
};

rc::Gen<std::string> Text(const std::string& alphabet) {
  return rc::gen::container<std::string>(rc::gen::elementOf(alphabet));
}

// Any double bit pattern: subnormals, huge exponents, NaN, +-inf, -0.
rc::Gen<double> AnyDouble() {
  return rc::gen::map(rc::gen::arbitrary<uint64_t>(), [](uint64_t u) {
    double d;
    std::memcpy(&d, &u, sizeof d);
    return d;
  });
}

bool SameDouble(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::memcmp(&a, &b, sizeof a) == 0;
}

RC_GTEST_PROP(CsvRoundTrip, WriteThenReadReproducesEveryCell, ()) {
  const int n_cols = *rc::gen::inRange(1, 7);
  const int n_rows = *rc::gen::inRange(0, 25);
  std::vector<Column> cols(n_cols);
  std::vector<std::string> header;
  for (int c = 0; c < n_cols; ++c) {
    Column& col = cols[c];
    col.name = "h" + std::to_string(c) + "_" + *Text("ab_,\"\n;[]#x") + "z";
    col.kind = *rc::gen::element(Kind::kInt, Kind::kDouble, Kind::kText);
    for (int r = 0; r < n_rows; ++r) {
      if (col.kind == Kind::kInt) col.ints.push_back(*rc::gen::arbitrary<int64_t>());
      if (col.kind == Kind::kDouble) col.doubles.push_back(*AnyDouble());
      if (col.kind == Kind::kText) col.texts.push_back(*Text("ab ,\"\r\n#-.01e"));
    }
    header.push_back(col.name);
  }
  static const std::string dir = test::MakeTempDir();
  const std::string path = dir + "roundtrip.csv";
  {
    Result<CsvWriter> w = CsvWriter::Open(path, header);
    if (!w.ok()) RC_FAIL(w.error());
    for (int r = 0; r < n_rows; ++r) {
      std::vector<CsvCell> row;
      for (const Column& col : cols) {
        if (col.kind == Kind::kInt) row.emplace_back(static_cast<long long>(col.ints[r]));
        if (col.kind == Kind::kDouble) row.emplace_back(col.doubles[r]);
        if (col.kind == Kind::kText) row.emplace_back(col.texts[r]);
      }
      RC_ASSERT(w->WriteRow(row).ok());
    }
  }
  Result<CsvTable> t = ReadCsv(path);
  if (!t.ok()) RC_FAIL(t.error() + "\n" + test::ReadFile(path));
  RC_ASSERT(t->names() == header);
  RC_ASSERT(t->rows() == static_cast<size_t>(n_rows));
  for (const Column& col : cols) {
    if (col.kind == Kind::kInt) {
      Result<std::vector<int64_t>> v = t->Int64s(col.name);
      if (!v.ok()) RC_FAIL(v.error());
      RC_ASSERT(*v == col.ints);
    } else if (col.kind == Kind::kDouble) {
      Result<std::vector<double>> v = t->Doubles(col.name, /*allow_non_finite=*/true);
      if (!v.ok()) RC_FAIL(v.error());
      for (int r = 0; r < n_rows; ++r) RC_ASSERT(SameDouble((*v)[r], col.doubles[r]));
    } else {
      Result<std::vector<std::string>> v = t->Strings(col.name);
      RC_ASSERT(v.ok());
      RC_ASSERT(*v == col.texts);
    }
  }
}

}  // namespace
}  // namespace omnilivo
