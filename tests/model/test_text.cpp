#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "accelbench/model/text.hpp"
#include "accelbench/model/types.hpp"

using namespace accelbench;
using accelbench::model::num;
using accelbench::model::vec;

TEST(Text, NumIsPrintfG) {
  EXPECT_EQ(num(0.5), "0.5");
  EXPECT_EQ(num(100), "100");
  EXPECT_EQ(num(1e6), "1e+06");
  EXPECT_EQ(num(1e6, 12), "1000000");
  EXPECT_EQ(num(1.0 / 3), "0.333333");  // default: an ostream's 6 digits
  EXPECT_EQ(num(1.0 / 3, 4), "0.3333");
  EXPECT_EQ(num(1.0 / 3, 12), "0.333333333333");
  EXPECT_EQ(num(-2.5e-7), "-2.5e-07");
  EXPECT_EQ(num(std::numeric_limits<double>::infinity()), "inf");
  char buf[64];
  for (double x : {0.1, -1.0 / 7, 123456789.125, 6.02214076e23, 1e-300, 0.0})
    for (int digits : {4, 6, 10, 12}) {
      std::snprintf(buf, sizeof buf, "%.*g", digits, x);
      EXPECT_EQ(num(x, digits), buf) << x << " at " << digits;
    }
}

TEST(Text, VecJoinsTheCoefficients) {
  EXPECT_EQ(vec(Vec3(1, 0.5, -2)), "(1, 0.5, -2)");
  EXPECT_EQ(vec(Vec3(1.0 / 3, 0, 2), 4), "(0.3333, 0, 2)");
  EXPECT_EQ(vec(Eigen::Vector4d(1, 2, 3, 4)), "(1, 2, 3, 4)");
  EXPECT_EQ(vec(Eigen::VectorXd()), "()");
}
