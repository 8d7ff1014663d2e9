// The table-driven normal samples of the renderer's image noise: the quantile function
// against Phi (erfc) and known values, the table's moments, and a stream's reproducibility,
// moments, tail mass and serial independence.
#include "sim/normal_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace stentsew::sim {
namespace {

double phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

TEST(NormalTable, QuantileInvertsTheNormalCdf) {
  for (double p : {1e-12, 1e-6, 0.001, 0.02, 0.02425, 0.1, 0.3, 0.5, 0.7, 0.97575, 0.999, 1 - 1e-9}) {
    const double x = normalQuantile(p);
    EXPECT_NEAR(phi(x), p, 1e-14 + 1e-9 * p) << p;
    if (p >= 1e-6 && p <= 1 - 1e-6) {  // (1 - p is exact enough to compare the tails)
      EXPECT_NEAR(normalQuantile(1 - p), -x, 1e-7 * (1 + std::abs(x))) << p;
    }
  }
  EXPECT_NEAR(normalQuantile(0.975), 1.959963984540054, 1e-12);
  EXPECT_NEAR(normalQuantile(0.5), 0.0, 1e-15);
  for (double p : {0.0, 1.0, -0.1, 1.5, std::nan("")}) EXPECT_THROW(normalQuantile(p), std::invalid_argument) << p;
}

TEST(NormalTable, TableIsTheSymmetricQuantisedNormal) {
  const NormalTable& t = NormalTable::instance();
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i < NormalTable::kSize; ++i) {
    if (i > 0) {
      EXPECT_LT(t[static_cast<std::uint16_t>(i - 1)], t[static_cast<std::uint16_t>(i)]);
    }
    EXPECT_FLOAT_EQ(t[static_cast<std::uint16_t>(i)], -t[static_cast<std::uint16_t>(NormalTable::kSize - 1 - i)]);
    sum += t[static_cast<std::uint16_t>(i)];
    sum2 += t[static_cast<std::uint16_t>(i)] * t[static_cast<std::uint16_t>(i)];
  }
  EXPECT_NEAR(sum / NormalTable::kSize, 0.0, 1e-7);
  EXPECT_NEAR(sum2 / NormalTable::kSize, 1.0 - 2.03e-5, 1e-6);
  EXPECT_NEAR(t[0], normalQuantile(0.5 / NormalTable::kSize), 1e-6);
}

TEST(NormalTable, StreamIsSeededNormalAndSeriallyIndependent) {
  NormalStream a(42), b(42), c(43);
  int same = 0;
  for (int i = 0; i < 1000; ++i) {
    const float x = a.next();
    EXPECT_EQ(x, b.next());
    same += x == c.next();
  }
  EXPECT_LT(same, 10);
  NormalStream s(7);
  const int n = 1 << 20;
  std::vector<float> v(n);
  for (float& x : v) x = s.next();
  double sum = 0, sum2 = 0, lag = 0, lag4 = 0;
  int beyond2 = 0;
  for (int i = 0; i < n; ++i) {
    sum += v[i];
    sum2 += v[i] * v[i];
    if (i > 0) lag += v[i] * v[i - 1];
    if (i > 3) lag4 += v[i] * v[i - 4];  // the next 64-bit draw's word in the same place
    beyond2 += std::abs(v[i]) > 2;
  }
  const double se = 1 / std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(sum / n, 0.0, 5 * se);
  EXPECT_NEAR(sum2 / n, 1.0, 5 * std::sqrt(2.0) * se);
  EXPECT_NEAR(lag / n, 0.0, 5 * se);
  EXPECT_NEAR(lag4 / n, 0.0, 5 * se);
  const double tail = 2 * (1 - phi(2));  // 4.55 %
  EXPECT_NEAR(static_cast<double>(beyond2) / n, tail, 5 * std::sqrt(tail * (1 - tail) / n));
}

// next4 gives the samples four next() calls give, whether the stream stands on a draw's
// first word or within one.
TEST(NormalTable, Next4IsFourNexts) {
  for (int offset : {0, 1, 2, 3, 5}) {
    NormalStream a(99), b(99);
    for (int i = 0; i < offset; ++i) EXPECT_EQ(a.next(), b.next());
    for (int i = 0; i < 64; ++i) {
      float z[4];
      a.next4(z);
      for (float x : z) EXPECT_EQ(x, b.next()) << "offset " << offset << " block " << i;
    }
  }
}

}  // namespace
}  // namespace stentsew::sim
