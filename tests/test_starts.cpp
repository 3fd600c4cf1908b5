#include <gtest/gtest.h>

#include <cmath>

#include "core/sim/error.h"
#include "core/sim/evaluator.h"
#include "core/sim/starts.h"

using namespace rodcarry;

namespace {
uint64_t fnv1a(uint64_t h, const void* data, size_t n) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}
uint64_t trial_starts_hash(StartDistribution d) {
  TaskConfig t;
  uint64_t h = 0xcbf29ce484222325ULL;
  for (int i = 0; i < 1000; ++i) {
    const InitialCondition ic = trial_start(t, 7, i, d);
    const double v[5] = {ic.x, ic.y, ic.phi, ic.theta1, ic.theta2};
    h = fnv1a(h, v, sizeof v);
  }
  return h;
}
}  // namespace

TEST(Starts, PaperStartsAreTheOnesEveryReportedNumberUsed) {
  // Pinned with the build before named distributions existed (the 1000
  // evaluation starts of seed 7): `paper` must stay bit for bit the same.
  EXPECT_EQ(trial_starts_hash(StartDistribution::Paper), 2859671589336004158ULL);
  EXPECT_NE(trial_starts_hash(StartDistribution::Any), trial_starts_hash(StartDistribution::Paper));
}

TEST(Starts, AnyCoversEveryHeadingIndependentlyAndOnlyValidStarts) {
  TaskConfig t;
  Rng rng(21);
  const int n = 10000;
  int bins1[8] = {}, bins2[8] = {}, same_side = 0;
  for (int i = 0; i < n; ++i) {
    const InitialCondition ic = draw_start(t, StartDistribution::Any, rng);
    ASSERT_FALSE(check_start(t, ic)) << i;
    ASSERT_GT(ic.theta1, -kPi);
    ASSERT_LE(ic.theta1, kPi);
    auto bin = [](double a) { return std::min(7, int((a + kPi) / (kPi / 4))); };
    ++bins1[bin(ic.theta1)];
    ++bins2[bin(wrap_angle(ic.theta2 - ic.phi))];  // relative to the rod, too
    same_side += std::abs(wrap_angle(ic.theta1 - ic.theta2)) < kPi / 2;
  }
  for (int b = 0; b < 8; ++b) {
    EXPECT_GE(bins1[b], n / 20) << "robot 1 heading bin " << b;
    EXPECT_GE(bins2[b], n / 20) << "robot 2 heading-to-rod bin " << b;
  }
  // Independent headings: about half the pairs face within 90° of each other.
  EXPECT_GT(same_side, int(0.45 * n));
  EXPECT_LT(same_side, int(0.55 * n));
}

TEST(Starts, TightStartsAreWithinTheirBandOfAWall) {
  TaskConfig t;
  Rng rng(5);
  double lo = 9, hi = -9;
  for (int i = 0; i < 3000; ++i) {
    const InitialCondition ic = draw_start(t, StartDistribution::Tight, rng);
    ASSERT_FALSE(check_start(t, ic));
    const double g = start_gap(t, ic);
    ASSERT_GE(g, t.start_clearance - 1e-12);
    ASSERT_LE(g, kTightBand);
    lo = std::min(lo, g), hi = std::max(hi, g);
  }
  EXPECT_LT(lo, t.start_clearance + 0.02);  // the band is filled
  EXPECT_GT(hi, kTightBand - 0.02);
}

TEST(Starts, TrialIDependsOnlyOnSeedAndIndex) {
  TaskConfig t;
  for (auto d : {StartDistribution::Paper, StartDistribution::Any, StartDistribution::Tight}) {
    const InitialCondition a = trial_start(t, 3, 17, d), b = trial_start(t, 3, 17, d),
                           c = trial_start(t, 4, 17, d);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.theta2, b.theta2);
    EXPECT_NE(a.x, c.x);
  }
}

TEST(Starts, NamesParseAndUnknownOnesAreRefusedWithTheAcceptedValues) {
  EXPECT_EQ(parse_or_throw<StartDistribution>("any", "--starts"), StartDistribution::Any);
  EXPECT_EQ(parse_or_throw<StartDistribution>("tight", "--starts"), StartDistribution::Tight);
  EXPECT_STREQ(name_of(StartDistribution::Paper), "paper");
  try {
    parse_or_throw<StartDistribution>("anywhere", "--starts");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--starts anywhere: expected paper, any or tight");
  }
}

TEST(Starts, ADistributionWithNoStartIsNamedUpFront) {
  TaskConfig t;
  t.start_clearance = 2;
  const auto why = start_distribution_problem(t, StartDistribution::Tight);
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("task.start_clearance = 2"), std::string::npos) << *why;
  EXPECT_FALSE(start_distribution_problem(t, StartDistribution::Any));
  // Evaluation refuses it before any trial (it used to loop forever).
  EvalOptions opt;
  opt.trials = 5;
  opt.distribution = StartDistribution::Tight;
  try {
    evaluate(t, RandomPolicy{}, opt);
    FAIL() << "tight starts with a 2 m clearance were evaluated";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("task.start_clearance"), std::string::npos) << e.what();
  }
}

TEST(Starts, SamplingIsBoundedWhenAlmostNoStartFits) {
  // A band of 10 nm between the clearance and the tight band: possible on
  // paper, never drawn in practice. The sampler gives up with the keys named.
  TaskConfig t;
  t.start_clearance = kTightBand - 1e-8;
  EXPECT_FALSE(start_distribution_problem(t, StartDistribution::Tight));
  Rng rng(3);
  try {
    draw_start(t, StartDistribution::Tight, rng);
    FAIL() << "a start was drawn from a 10 nm band";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no tight start found in 2000000 draws"), std::string::npos) << m;
    EXPECT_NE(m.find("task.start_clearance"), std::string::npos) << m;
  }
}
