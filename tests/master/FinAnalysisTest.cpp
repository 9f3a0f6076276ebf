// The section 4.3 summary of `sinew fins` on champions made up here, each
// figure checked against the statistics computed directly (the runs
// themselves: FinsTest in tests/integration).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "sinew/common/Error.hpp"
#include "sinew/master/analysis/FinAnalysis.hpp"
#include "sinew/master/stats/Stats.hpp"

namespace sinew::master {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

FinRow champion(const std::string& medium, double fin_height_cm, double fin_width_cm,
                double land_hz, double water_hz, int run) {
  FinRow r;
  r.run = medium + "/seed_" + std::to_string(run);
  r.medium = medium;
  r.champion = true;
  r.genes.fin_height = fin_height_cm / 100;
  r.genes.fin_width = fin_width_cm / 100;
  r.genes.land.frequency = land_hz;
  r.genes.water.frequency = water_hz;
  return r;
}

TEST(FinAnalysis, SummaryReportsSection43sFindingsWithTheirTests) {
  std::vector<FinRow> rows;
  const std::vector<double> land_h{4.0, 5.0, 4.6, 4.8}, water_h{1.2, 1.5, 1.0, 1.3};
  for (int i = 0; i < 4; ++i) {
    rows.push_back(champion("land", land_h[i], 1.5, 1.0, 0.5, i));
    rows.push_back(champion("water", water_h[i], 2.0, 0.5, 0.8 + 0.04 * i, i));
  }
  // Treatment 3: the water controller slower than the land one in each pair.
  const std::vector<double> both_land{1.0, 0.95, 0.9, 1.0, 0.85},
      both_water{0.6, 0.7, 0.5, 0.65, 0.6};
  // Share of each reference (terr, aqua): runs 0, 2 and 4 reach half of both.
  const double terr[5] = {0.9, 0.2, 0.7, 0.6, 1.0}, aqua[5] = {0.8, 1.0, 0.6, 0.4, 1.0};
  for (int i = 0; i < 5; ++i) {
    rows.push_back(champion("both", 2.0 + 0.5 * i, 1.0 + 0.2 * i, both_land[i], both_water[i], i));
    rows.back().terr = terr[i];
    rows.back().aqua = aqua[i];
  }
  FinRow ordinary = champion("both", 9.0, 9.0, 0.1, 0.1, 0);
  ordinary.champion = false;  // not a champion: counted only by the all-individuals regression
  rows.push_back(ordinary);

  const std::string s = fin_summary(rows);
  EXPECT_THAT(s, HasSubstr("| runs | 4 | 4 | 5 |"));
  EXPECT_THAT(s, HasSubstr("| fin height (cm) | 4.60 (0.43) | 1.25 (0.21) | 3.00 (0.79) |"));
  // 1.25 / 4.6 = 27%; every water fin below every land fin: exact p = 2 / C(8, 4).
  EXPECT_THAT(s, HasSubstr("| 27% (1.25 against 4.60 cm) | rank-sum p = 0.0286 |"));
  // R: t.test(water, land, paired = TRUE): t = -9.7312, df = 4, p = 0.0006245;
  // wilcox.test(water, land, paired = TRUE): the |differences| tie (0.4, 0.25
  // twice), so the normal approximation: p = 0.05676.
  EXPECT_THAT(s, HasSubstr("0.61 against 0.94 Hz | paired t(4) = -9.73, p = 0.000624; "
                           "signed-rank p = 0.0568 |"));
  // R: t.test(c(0.6, 0.5, 0.6), c(1.0, 0.9, 0.85), paired = TRUE): t = -7, df = 2,
  // p = 0.0198; the signed-rank test ties (0.4 twice): p = 0.1736.
  EXPECT_THAT(s, HasSubstr("| treatment 3's amphibious runs (terr and aqua at least 0.50), water "
                           "against land frequency | 0.6 against about 1 Hz, paired t-test p < "
                           "0.001 | 3 of 5 runs: 0.57 against 0.92 Hz | paired t(2) = -7.00, p = "
                           "0.0198; signed-rank p = 0.174 |"));
  EXPECT_THAT(fin_summary(rows, 0.95), HasSubstr("1 of 5 runs: needs at least 2 such runs"));
  EXPECT_THROW(fin_summary(rows, 1.5), ConfigError);
  // The land row has no water controller and the water row no land one.
  EXPECT_THAT(s, HasSubstr("| land frequency (Hz) | 1.00 (0.00) |  | 0.94 (0.07) |"));
  EXPECT_THAT(s, HasSubstr("| water frequency (Hz) |  | 0.86 (0.05) | 0.61 (0.07) |"));

  std::vector<double> area, hz;
  for (const FinRow& r : rows) {
    if (r.champion && r.medium != "land") {
      area.push_back(1e4 * r.genes.fin_height * r.genes.fin_width);
      hz.push_back(r.genes.water.frequency);
    }
  }
  const stats::QuadraticFit fit = stats::quadratic_fit(area, hz);
  ASSERT_TRUE(fit.fitted);
  std::ostringstream r2;
  r2.setf(std::ios::fixed);
  r2.precision(2);
  r2 << fit.r2;
  EXPECT_THAT(s, HasSubstr("R^2 = " + r2.str() + " (9 points) | F(2, 6)"));
  EXPECT_THAT(s, HasSubstr("(10 points) | F(2, 7)")) << "every individual, the ordinary one too";
}

TEST(FinAnalysis, FindingsWithoutTheirTreatmentsSaySoInsteadOfANumber) {
  std::vector<FinRow> rows{champion("land", 4.0, 1.5, 1.0, 0.5, 1)};
  const std::string s = fin_summary(rows);
  EXPECT_THAT(s, HasSubstr("| runs | 1 | 0 | 0 |"));
  EXPECT_THAT(s, HasSubstr("needs at least 1 water runs"));
  EXPECT_THAT(s, HasSubstr("needs at least 2 both runs"));
  EXPECT_THAT(s, HasSubstr("needs at least 1 water and both runs"));
  EXPECT_THAT(s, HasSubstr("cannot be fitted (0 points"));
  EXPECT_THAT(s, Not(HasSubstr("nan")));
}

// A p-value too small to print as a number reads "p < 1e-16", never "p = 0".
TEST(FinAnalysis, APValueBelowTheSmallestShownSaysSo) {
  std::vector<FinRow> rows;
  for (int i = 0; i < 12; ++i) {
    const double area = 1.0 + i;  // cm^2: a 1 cm wide fin i + 1 cm tall
    rows.push_back(champion("water", area, 1.0, 1.0, 1.0 - 0.03 * area + 0.001 * area * area, i));
  }
  const std::string s = fin_summary(rows);
  EXPECT_THAT(s, HasSubstr("R^2 = 1.00 (12 points) | F(2, 9) = "));
  EXPECT_THAT(s, HasSubstr(", p < 1e-16 |"));
  EXPECT_THAT(s, Not(HasSubstr("p = 0 ")));
}

}  // namespace
}  // namespace sinew::master
