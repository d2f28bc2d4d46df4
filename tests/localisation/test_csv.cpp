// CSV tables: header names, comments and blank lines, and one-line errors naming the file, the
// line and the column.
#include <gtest/gtest.h>

#include <string>

#include "icv/base/error.hpp"
#include "icv/localisation/csv.hpp"

namespace loc = icv::localisation;

namespace {

std::string error_of(const std::string& text, const std::vector<std::string>& select = {}) {
  try {
    const auto t = loc::parse_csv(text, "rows.csv");
    if (!select.empty()) t.select(select);
  } catch (const icv::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Csv, ReadsHeaderRowsCommentsAndBlankLines) {
  const auto t = loc::parse_csv("# a comment\n\na, b ,c\n1,2,3\n\n# more\n4.5,-6e2,+7\n", "rows.csv");
  ASSERT_EQ(t.names, (std::vector<std::string>{"a", "b", "c"}));
  ASSERT_EQ(t.rows(), 2);
  EXPECT_EQ(t.lines, (std::vector<int>{4, 7}));
  EXPECT_DOUBLE_EQ(t.values(1, 1), -600.0);
  EXPECT_DOUBLE_EQ(t.values(1, 2), 7.0);
  const Eigen::MatrixXd s = t.select({"c", "a"});
  EXPECT_DOUBLE_EQ(s(0, 0), 3.0);
  EXPECT_DOUBLE_EQ(s(1, 1), 4.5);
  const auto sub = t.subset({1});
  EXPECT_EQ(sub.rows(), 1);
  EXPECT_EQ(sub.lines, (std::vector<int>{7}));
}

TEST(Csv, WritesWhatItReads) {
  Eigen::MatrixXd m(2, 2);
  m << 0.1, 1e-17, 12345.678901234567, -3;
  const auto t = loc::parse_csv(loc::to_csv({"x", "y"}, m), "out.csv");
  EXPECT_EQ(t.values, m);
}

TEST(Csv, Errors) {
  EXPECT_EQ(error_of("a,b\n1,2\n3\n"), "rows.csv: line 3 has 1 fields, the header has 2");
  EXPECT_EQ(error_of("a,b\n1,x\n"), "rows.csv: line 2, column 'b': 'x' is not a number");
  EXPECT_EQ(error_of("a,b\n1,2\nnan,4\n", {"a"}), "rows.csv: line 3, column 'a': not a finite number");
  EXPECT_EQ(error_of("a,b\n1,2\nnan,4\n", {"b"}), "");  // a NaN in a column not used is fine
  EXPECT_EQ(error_of("a,b\n1,2\n", {"c"}), "rows.csv: no column 'c' (columns: a, b)");
  EXPECT_EQ(error_of("a,b\n"), "rows.csv: no data rows");
  EXPECT_EQ(error_of("# only\n"), "rows.csv: no header line (column names)");
  EXPECT_EQ(error_of("a,,b\n1,2,3\n"), "rows.csv: line 1: empty column name");
  EXPECT_THROW(loc::read_csv("/nonexistent/rows.csv"), icv::InputError);
  EXPECT_THROW(loc::split_names("a,,b", "--inputs"), icv::InputError);
  EXPECT_EQ(loc::split_names("a, b", "--inputs"), (std::vector<std::string>{"a", "b"}));
}
