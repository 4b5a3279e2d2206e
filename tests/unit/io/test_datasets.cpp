// SPDX-License-Identifier: LGPL-2.1-or-later
// Procedural datasets: formulas at sample points, structure, determinism.
#include <cmath>

#include "io_test_util.h"
#include "render/io/datasets.h"

using balance::make_dataset;
using balance::Volume;
using balance::VolumeError;

namespace {

double coord(int i, int n) { return -1.0 + 2.0 * i / (n - 1); }

double sum(const Volume &v) {
  double s = 0;
  for (float x : v.data) s += x;
  return s;
}

// Mean value of the voxels whose distance from the centre is in [r0, r1).
double shell_mean(const Volume &v, double r0, double r1) {
  double s = 0;
  size_t n = 0;
  for (int z = 0; z < v.nz; ++z)
    for (int y = 0; y < v.ny; ++y)
      for (int x = 0; x < v.nx; ++x) {
        const double px = coord(x, v.nx), py = coord(y, v.ny), pz = coord(z, v.nz);
        const double r = std::sqrt(px * px + py * py + pz * pz);
        if (r >= r0 && r < r1) {
          s += v.at(x, y, z);
          ++n;
        }
      }
  return n ? s / double(n) : 0.0;
}

}  // namespace

TEST(Datasets, NamesAndCommonProperties) {
  const std::vector<std::string> names = balance::dataset_names();
  for (const char *want : {"marschner-lobb", "supernova", "rayleigh-taylor", "sphere"})
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  for (const std::string &name : names) {
    const Volume v = make_dataset(name, 24);
    EXPECT_EQ(v.nx, 24) << name;
    EXPECT_EQ(v.ny, 24) << name;
    EXPECT_EQ(v.nz, name == "rayleigh-taylor" ? 48 : 24) << name;
    EXPECT_EQ(v.spacing, glm::vec3(1, 1, 1));
    EXPECT_EQ(v.source, "dataset:" + name);
    EXPECT_EQ(v.non_finite, 0u);
    EXPECT_GE(v.min_value, 0.0f) << name;
    EXPECT_LE(v.max_value, 1.0f) << name;
    EXPECT_LT(v.min_value, v.max_value) << name;
    EXPECT_EQ(v.window_low, v.min_value);
    EXPECT_EQ(v.window_high, v.max_value);
    // Deterministic: a second build is bit-identical.
    EXPECT_EQ(make_dataset(name, 24).data, v.data) << name;
  }
}

TEST(Datasets, MarschnerLobbMatchesTheFormula) {
  const int n = 41;  // the classic 41^3 sampling
  const Volume v = make_dataset("marschner-lobb", n);
  const double pi = std::acos(-1.0), fM = 6.0, a = 0.25;
  auto rho = [&](double x, double y, double z) {
    const double rr = std::cos(2 * pi * fM * std::cos(pi * std::sqrt(x * x + y * y) / 2));
    return (1 - std::sin(pi * z / 2) + a * (1 + rr)) / (2 * (1 + a));
  };
  for (int z = 0; z < n; z += 7)
    for (int y = 0; y < n; y += 5)
      for (int x = 0; x < n; x += 3)
        ASSERT_NEAR(v.at(x, y, z), rho(coord(x, n), coord(y, n), coord(z, n)), 1e-6) << x << "," << y << "," << z;
  // (0, 0, -1) is the maximum 1; (0, 0, 1) with rho_r = 1 gives alpha*2/2.5 = 0.2.
  EXPECT_NEAR(v.at(20, 20, 0), 1.0, 1e-6);
  EXPECT_NEAR(v.at(20, 20, 40), 0.2, 1e-6);
  EXPECT_NEAR(v.max_value, 1.0, 1e-6);
  EXPECT_NEAR(v.min_value, 0.0, 1e-3);
}

TEST(Datasets, SphereIsOneMinusRSquared) {
  const int n = 33;
  const Volume v = make_dataset("sphere", n);
  EXPECT_FLOAT_EQ(v.at(16, 16, 16), 1.0f);
  EXPECT_FLOAT_EQ(v.at(0, 0, 0), 0.0f);
  EXPECT_FLOAT_EQ(v.at(0, 16, 16), 0.0f);   // on the unit sphere
  EXPECT_FLOAT_EQ(v.at(8, 16, 16), 0.75f);  // r = 0.5
  for (int i = 0; i < n; i += 4) {
    const double x = coord(i, n), y = coord((i * 7) % n, n), z = coord((i * 3) % n, n);
    EXPECT_NEAR(v.at(i, (i * 7) % n, (i * 3) % n), std::max(0.0, 1 - (x * x + y * y + z * z)), 1e-6);
  }
}

TEST(Datasets, SupernovaIsAShellAroundACore) {
  const Volume v = make_dataset("supernova", 48);
  const double core = shell_mean(v, 0.0, 0.1);
  const double gap = shell_mean(v, 0.25, 0.35);
  const double shell = shell_mean(v, 0.5, 0.7);
  const double outside = shell_mean(v, 0.95, 2.0);
  EXPECT_GT(core, 0.3);
  EXPECT_GT(shell, 5 * gap);
  EXPECT_GT(shell, 10 * outside);
  EXPECT_GT(shell, 0.1);
  // Turbulent, not a smooth spherical shell: voxels at one radius differ a lot.
  double lo = 1, hi = 0;
  for (int z = 0; z < v.nz; ++z)
    for (int y = 0; y < v.ny; ++y)
      for (int x = 0; x < v.nx; ++x) {
        const double px = coord(x, 48), py = coord(y, 48), pz = coord(z, 48);
        const double r = std::sqrt(px * px + py * py + pz * pz);
        if (std::fabs(r - 0.6) < 0.02) {
          lo = std::min(lo, double(v.at(x, y, z)));
          hi = std::max(hi, double(v.at(x, y, z)));
        }
      }
  EXPECT_LT(lo, 0.1);
  EXPECT_GT(hi, 0.6);
}

TEST(Datasets, RayleighTaylorHeavyOverLightWithFingers) {
  const int n = 32;
  const Volume v = make_dataset("rayleigh-taylor", n);
  ASSERT_EQ(v.nz, 2 * n);
  // Light fluid (0) at the bottom, heavy (1) at the top.
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      ASSERT_EQ(v.at(x, y, 0), 0.0f);
      ASSERT_EQ(v.at(x, y, 2 * n - 1), 1.0f);
    }
  // Interface height per column: first z where the value passes 0.5.
  std::vector<int> cross;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      int z = 0;
      while (z < v.nz && v.at(x, y, z) < 0.5f) ++z;
      cross.push_back(z);
    }
  const auto [mn, mx] = std::minmax_element(cross.begin(), cross.end());
  EXPECT_GT(*mx - *mn, n / 2) << "fingers: the interface height varies strongly";
  // Narrow spikes, broad bubbles: few columns have the interface in the lower half of the range.
  const double mid = 0.5 * (*mn + *mx);
  const double low_fraction =
      double(std::count_if(cross.begin(), cross.end(), [&](int z) { return z < mid; })) / double(cross.size());
  EXPECT_LT(low_fraction, 0.35);
  EXPECT_GT(low_fraction, 0.01);
}

TEST(Datasets, ChecksumsAreStable) {
  // Golden sums at size 32, recorded from this implementation: any change of
  // formula, seed or sampling moves them by far more than the tolerance, which
  // only absorbs float rounding differences between compilers (~1e-3).
  EXPECT_NEAR(sum(make_dataset("marschner-lobb", 32)), 16394.1460, 0.05);
  EXPECT_NEAR(sum(make_dataset("sphere", 32)), 6239.4008, 0.05);
  EXPECT_NEAR(sum(make_dataset("supernova", 32)), 1403.3196, 0.05);
  EXPECT_NEAR(sum(make_dataset("rayleigh-taylor", 32)), 20457.2556, 0.05);
}

TEST(Datasets, Errors) {
  iotest::expect_error<VolumeError>([] { make_dataset("teapot", 32); },
                                    {"unknown dataset 'teapot'", "marschner-lobb", "supernova"});
  iotest::expect_error<VolumeError>([] { make_dataset("sphere", 1); }, {"size 1", "2..1024"});
  iotest::expect_error<VolumeError>([] { make_dataset("sphere", 5000); }, {"size 5000"});
}
