// CsvWriter / readCsv: errors name file, line and column; write-then-read reproduces every cell.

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

void expectContains(const std::string& msg, const std::vector<std::string>& pieces) {
  for (const std::string& p : pieces) {
    EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' missing from: " << msg;
  }
}

TEST(Csv, WritesHeaderAndRowsAndReadsNamedColumns) {
  const std::string path = test::makeTempDir() + "velocity.csv";
  Result<CsvWriter> w = CsvWriter::open(path, {"t_ns", "vx", "label"});
  ASSERT_TRUE(w.ok()) << w.error();
  ASSERT_TRUE(w->writeRow({int64_t{1700000000123456789}, 0.1, "a,b"}).ok());
  ASSERT_TRUE(w->writeRow({2, -1.5e-300, std::string("say \"hi\"")}).ok());
  EXPECT_EQ(w->rows_written(), 2);
  // Each row is flushed: the file is complete while the writer is still open.
  EXPECT_EQ(test::readFile(path),
            "t_ns,vx,label\n1700000000123456789,0.1,\"a,b\"\n2,-1.5e-300,\"say \"\"hi\"\"\"\n");
  ASSERT_TRUE(w->close().ok());
  EXPECT_FALSE(w->writeRow({3, 0.0, "x"}).ok());

  Result<CsvTable> t = readCsv(path);
  ASSERT_TRUE(t.ok()) << t.error();
  EXPECT_EQ(t->names(), (std::vector<std::string>{"t_ns", "vx", "label"}));
  ASSERT_EQ(t->rows(), 2u);
  EXPECT_EQ(t->lineOf(1), 3);
  Result<std::vector<int64_t>> ts = t->int64s("t_ns");
  ASSERT_TRUE(ts.ok()) << ts.error();
  EXPECT_EQ((*ts)[0], 1700000000123456789);  // exact: not through a double
  Result<std::vector<double>> vx = t->doubles("vx");
  ASSERT_TRUE(vx.ok()) << vx.error();
  EXPECT_EQ((*vx)[0], 0.1);
  EXPECT_EQ((*vx)[1], -1.5e-300);
  Result<std::vector<std::string>> labels = t->strings("label");
  ASSERT_TRUE(labels.ok());
  EXPECT_EQ((*labels)[1], "say \"hi\"");
}

TEST(Csv, MalformedNumberNamesFileLineAndColumn) {
  const std::string dir = test::makeTempDir();
  const std::string path = test::writeFile(dir, "bias.csv", "t_ns,bgx\n1,0.5\n2,0.5x\n");
  Result<CsvTable> t = readCsv(path);
  ASSERT_TRUE(t.ok()) << t.error();
  Result<std::vector<double>> v = t->doubles("bgx");
  ASSERT_FALSE(v.ok());
  expectContains(v.error(), {path + ":3:", "column 2 'bgx'", "'0.5x'"});

  const std::string path2 = test::writeFile(dir, "ints.csv", "t_ns,x\n1.5,0\n");
  Result<CsvTable> t2 = readCsv(path2);
  ASSERT_TRUE(t2.ok());
  Result<std::vector<int64_t>> i = t2->int64s("t_ns");
  ASSERT_FALSE(i.ok());
  expectContains(i.error(), {path2 + ":2:", "column 1 't_ns'", "integer", "'1.5'"});

  const std::string path3 = test::writeFile(dir, "empty_cell.csv", "a,b\n1,\n");
  Result<std::vector<double>> e = readCsv(path3)->doubles("b");
  ASSERT_FALSE(e.ok());
  expectContains(e.error(), {path3 + ":2:", "column 2 'b'", "malformed number"});
}

TEST(Csv, NonFiniteNumbersAreRejectedUnlessAllowed) {
  Result<CsvTable> t = parseCsv("sigma\n1\nnan\n-inf\n", "log.csv");
  ASSERT_TRUE(t.ok()) << t.error();
  Result<std::vector<double>> strict = t->doubles("sigma");
  ASSERT_FALSE(strict.ok());
  expectContains(strict.error(), {"log.csv:3:", "'sigma'", "'nan'"});
  Result<std::vector<double>> lax = t->doubles("sigma", /*allow_non_finite=*/true);
  ASSERT_TRUE(lax.ok()) << lax.error();
  EXPECT_TRUE(std::isnan((*lax)[1]));
  EXPECT_EQ((*lax)[2], -std::numeric_limits<double>::infinity());
}

TEST(Csv, WrongColumnCountNamesFileAndLine) {
  const std::string path =
      test::writeFile(test::makeTempDir(), "exposure.csv", "t_ns,cam0,cam1\n1,2,3\n\n4,5\n");
  Result<CsvTable> t = readCsv(path);
  ASSERT_FALSE(t.ok());
  expectContains(t.error(), {path + ":4:", "expected 3 cells", "got 2"});
}

TEST(Csv, MissingColumnListsTheColumns) {
  Result<CsvTable> t = parseCsv("a,b\n1,2\n", "m.csv");
  ASSERT_TRUE(t.ok());
  Result<std::vector<double>> c = t->doubles("c");
  ASSERT_FALSE(c.ok());
  expectContains(c.error(), {"m.csv", "'c'", "a, b"});
}

TEST(Csv, QuotingErrorsNameTheLine) {
  Result<CsvTable> a = parseCsv("a,b\n1,\"open\n2,3\n", "q.csv");
  ASSERT_FALSE(a.ok());
  expectContains(a.error(), {"q.csv:2:", "column 2", "unterminated"});
  Result<CsvTable> b = parseCsv("a,b\n1,\"x\"y\n", "q2.csv");
  ASSERT_FALSE(b.ok());
  expectContains(b.error(), {"q2.csv:2:", "column 2", "'y'"});
}

TEST(Csv, HeaderAndLineEndingVariants) {
  // EuRoC-style '#' header, CRLF line ends, spaces around numbers, a quoted line break.
  Result<CsvTable> t =
      parseCsv("#timestamp [ns],w_x\r\n10, 0.5 \r\n\"2\n0\",1\r\n30,2", "euroc.csv");
  ASSERT_TRUE(t.ok()) << t.error();
  EXPECT_EQ(t->names(), (std::vector<std::string>{"timestamp [ns]", "w_x"}));
  ASSERT_EQ(t->rows(), 3u);
  EXPECT_EQ(t->lineOf(2), 5);  // the quoted cell spans lines 3-4
  EXPECT_EQ(t->cell(1, 0), "2\n0");
  Result<std::vector<double>> w = t->doubles("w_x");
  ASSERT_TRUE(w.ok()) << w.error();
  EXPECT_EQ(*w, (std::vector<double>{0.5, 1.0, 2.0}));

  EXPECT_FALSE(parseCsv("", "empty.csv").ok());
  Result<CsvTable> dup = parseCsv("a,a\n", "dup.csv");
  ASSERT_FALSE(dup.ok());
  expectContains(dup.error(), {"dup.csv:1:", "'a'", "twice"});
}

TEST(Csv, WriterRejectsBadHeadersAndRows) {
  const std::string dir = test::makeTempDir();
  EXPECT_FALSE(CsvWriter::open(dir + "a.csv", {}).ok());
  Result<CsvWriter> dup = CsvWriter::open(dir + "b.csv", {"x", "x"});
  ASSERT_FALSE(dup.ok());
  expectContains(dup.error(), {dir + "b.csv", "'x'", "twice"});
  EXPECT_FALSE(CsvWriter::open(dir + "c.csv", {" x"}).ok());
  EXPECT_FALSE(CsvWriter::open(dir + "no_such_dir/d.csv", {"x"}).ok());
  Result<CsvWriter> w = CsvWriter::open(dir + "e.csv", {"x", "y"});
  ASSERT_TRUE(w.ok());
  Status s = w->writeRow({1.0});
  ASSERT_FALSE(s.ok());
  expectContains(s.error(), {dir + "e.csv", "row 1", "1 cells", "header has 2"});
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

rc::Gen<std::string> text(const std::string& alphabet) {
  return rc::gen::container<std::string>(rc::gen::elementOf(alphabet));
}

// Any double bit pattern: subnormals, huge exponents, NaN, +-inf, -0.
rc::Gen<double> anyDouble() {
  return rc::gen::map(rc::gen::arbitrary<uint64_t>(), [](uint64_t u) {
    double d;
    std::memcpy(&d, &u, sizeof d);
    return d;
  });
}

bool sameDouble(double a, double b) {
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
    col.name = "h" + std::to_string(c) + "_" + *text("ab_,\"\n;[]#x") + "z";
    col.kind = *rc::gen::element(Kind::kInt, Kind::kDouble, Kind::kText);
    for (int r = 0; r < n_rows; ++r) {
      if (col.kind == Kind::kInt) col.ints.push_back(*rc::gen::arbitrary<int64_t>());
      if (col.kind == Kind::kDouble) col.doubles.push_back(*anyDouble());
      if (col.kind == Kind::kText) col.texts.push_back(*text("ab ,\"\r\n#-.01e"));
    }
    header.push_back(col.name);
  }
  static const std::string dir = test::makeTempDir();
  const std::string path = dir + "roundtrip.csv";
  {
    Result<CsvWriter> w = CsvWriter::open(path, header);
    if (!w.ok()) RC_FAIL(w.error());
    for (int r = 0; r < n_rows; ++r) {
      std::vector<CsvCell> row;
      for (const Column& col : cols) {
        if (col.kind == Kind::kInt) row.emplace_back(static_cast<long long>(col.ints[r]));
        if (col.kind == Kind::kDouble) row.emplace_back(col.doubles[r]);
        if (col.kind == Kind::kText) row.emplace_back(col.texts[r]);
      }
      RC_ASSERT(w->writeRow(row).ok());
    }
  }
  Result<CsvTable> t = readCsv(path);
  if (!t.ok()) RC_FAIL(t.error() + "\n" + test::readFile(path));
  RC_ASSERT(t->names() == header);
  RC_ASSERT(t->rows() == static_cast<size_t>(n_rows));
  for (const Column& col : cols) {
    if (col.kind == Kind::kInt) {
      Result<std::vector<int64_t>> v = t->int64s(col.name);
      if (!v.ok()) RC_FAIL(v.error());
      RC_ASSERT(*v == col.ints);
    } else if (col.kind == Kind::kDouble) {
      Result<std::vector<double>> v = t->doubles(col.name, /*allow_non_finite=*/true);
      if (!v.ok()) RC_FAIL(v.error());
      for (int r = 0; r < n_rows; ++r) RC_ASSERT(sameDouble((*v)[r], col.doubles[r]));
    } else {
      Result<std::vector<std::string>> v = t->strings(col.name);
      RC_ASSERT(v.ok());
      RC_ASSERT(*v == col.texts);
    }
  }
}

}  // namespace
}  // namespace omnilivo
