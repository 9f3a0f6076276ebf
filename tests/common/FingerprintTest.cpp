// The build fingerprint a worker's hello carries (docs/reliability.md,
// "Determinism across machines").
#include <gtest/gtest.h>

#include "sinew/common/Cli.hpp"
#include "sinew/common/Fingerprint.hpp"

namespace sinew {
namespace {

TEST(Fingerprint, DescribesThisBuild) {
  const v1::BuildFingerprint f = build_fingerprint();
  EXPECT_EQ(f.sinew_version(), cli::kVersion) << "the project and CLI versions differ";
  EXPECT_FALSE(f.compiler().empty());
  EXPECT_EQ(f.libc().rfind("glibc 2.", 0), 0u) << f.libc();
  EXPECT_FALSE(f.cpu_features().empty());
  EXPECT_NE(f.target().find("flt-eval-method=0"), std::string::npos) << f.target();
  EXPECT_EQ(f.target().find("fast-math"), std::string::npos) << "built with -ffast-math";
  EXPECT_TRUE(f.ode_version().empty()) << "ODE's fields are the worker's to fill";
  EXPECT_TRUE(fingerprint_differences(f, build_fingerprint()).empty());
}

TEST(Fingerprint, NamesTheFieldsThatDifferAndTakesUnknownForNoDifference) {
  v1::BuildFingerprint a = build_fingerprint();
  v1::BuildFingerprint b = a;
  ASSERT_TRUE(set_fingerprint_field(b, "compiler", "clang 99.0.0"));
  ASSERT_TRUE(set_fingerprint_field(b, "ode_precision", "single"));
  ASSERT_FALSE(set_fingerprint_field(b, "no_such_field", "x"));
  // a has no ODE fields (a master's): unknown is not a difference.
  const auto d = fingerprint_differences(b, a);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0], "compiler (clang 99.0.0 vs " + a.compiler() + ")");
  a.set_ode_precision("double");
  EXPECT_EQ(fingerprint_differences(b, a).size(), 2u);
  EXPECT_NE(describe_fingerprint(b).find("clang 99.0.0"), std::string::npos);
}

}  // namespace
}  // namespace sinew
