#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "test_paths.hpp"

using namespace talkhead;

TEST(Csv, WritesAndReadsBackAndRowsAtATimeAreTheSameBytes) {
  auto dir = test::temp_dir("csv");
  Eigen::MatrixXd m(3, 2);
  m << 1, 0.1, -2.5, 1e-7, 3, 1.0 / 3;
  write_csv(dir / "whole.csv", {"a", "b"}, m, true);
  const CsvTable t = read_csv(dir / "whole.csv");
  EXPECT_EQ(t.header, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(t.values, m);  // exact: 17 digits survive the round trip
  EXPECT_EQ(t.column("b"), 1);
  CsvWriter rows(dir / "rows.csv", {"a", "b"}, true);
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.row({m(r, 0), m(r, 1)});
  EXPECT_FALSE(std::filesystem::exists(dir / "rows.csv"));  // nothing at the path before commit()
  rows.commit();
  EXPECT_EQ(read_file(dir / "rows.csv"), read_file(dir / "whole.csv"));
  write_csv(dir / "short.csv", {"a", "b"}, m);
  EXPECT_EQ(read_file(dir / "short.csv").substr(0, 27), "a,b\n1,0.1\n-2.5,1e-07\n3,0.33");
}

TEST(Csv, AWriterNotCommittedLeavesNothingAndRowsMustFitTheHeader) {
  auto dir = test::temp_dir("csv-bad");
  {
    CsvWriter w(dir / "t.csv", {"x", "y", "z"});
    EXPECT_THROW(w.row({1.0, 2.0}), std::invalid_argument);
    w.row({1.0, 2.0, 3.0});
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  EXPECT_THROW(write_csv(dir / "t.csv", {"x"}, Eigen::MatrixXd::Zero(2, 2)), std::invalid_argument);
  EXPECT_THROW(CsvWriter(dir / "no" / "such" / "t.csv", {"x"}), InputError);
  write_file_atomic(dir / "ragged.csv", "a,b\n1,2\n3\n");
  try {
    read_csv(dir / "ragged.csv");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "ragged.csv").string());
  }
}
