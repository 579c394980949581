// SPEC.md §6.6.8's constants are reproducible: conformance/derive_trig_coefficients prints
// every one of them, and each printed value (hex-float) is the one the SPEC lists and the
// codec's codec/src/rotation_math.hpp compiles; the Cody–Waite parts of π/2 sum to π/2 (long
// double) and the hi + lo pairs to their constants.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include "../codec/src/rotation_math.hpp"
#include "tool_test_support.hpp"

namespace bonestream::codec::rotation_math {
namespace {

constexpr long double kPiL = 3.141592653589793238462643383279502884L;

std::map<std::string, std::string> Printed() {
  const auto run = tool_test::RunToolCaptured("derive_trig_coefficients");
  EXPECT_EQ(run.code, 0) << run.out;
  std::map<std::string, std::string> values;  // name -> hex-float
  std::istringstream in(run.out);
  std::string name, eq, hex;
  std::string rest;
  while (in >> name >> eq >> hex) {
    std::getline(in, rest);
    EXPECT_EQ(eq, "=");
    values[name] = hex;
  }
  return values;
}

TEST(TrigCoefficients, TheGeneratorPrintsWhatTheSpecAndTheCodecContain) {
  const auto values = Printed();
  // 6 + 6 + 8 + 12 polynomial coefficients, 4 parts of π/2, 3 hi/lo pairs of π, Atan2's
  // 4 × 9 hi/lo pairs, 2/π, 3π/4
  ASSERT_EQ(values.size(), 32u + 4u + 6u + 72u + 2u);
  const std::string spec = tool_test::FileText(std::string(BONESTREAM_SOURCE_DIR) + "/conformance/SPEC.md");
  const std::string code = tool_test::FileText(std::string(BONESTREAM_SOURCE_DIR) + "/codec/src/rotation_math.hpp");
  const size_t section = spec.find("#### 6.6.8");
  ASSERT_NE(section, std::string::npos);
  for (const auto& [name, hex] : values) {
    EXPECT_NE(spec.find(hex, section), std::string::npos) << name << " " << hex << " not in SPEC.md §6.6.8";
    EXPECT_NE(code.find(hex), std::string::npos) << name << " " << hex << " not in rotation_math.hpp";
    const bool zero_entry = name.starts_with("K0_0") || name.starts_with("K0_1");  // atan 0 = 0
    EXPECT_EQ(std::strtod(hex.c_str(), nullptr) == 0, zero_entry) << name;
  }
  EXPECT_EQ(std::strtod(values.at("P1").c_str(), nullptr), kP1);
  EXPECT_EQ(std::strtod(values.at("P4").c_str(), nullptr), kP4);
  EXPECT_EQ(std::strtod(values.at("K2_5_lo").c_str(), nullptr), kAtanKLo[2][5]);
}

TEST(TrigCoefficients, PiConstantsAgreeWithLongDouble) {
  const long double half_pi = kPiL / 2;
  const long double sum = ((static_cast<long double>(kP1) + kP2) + kP3) + kP4;
  EXPECT_LT(fabsl(sum - half_pi), 1e-18L);  // long double's own precision (π to 64 bits)
  EXPECT_EQ(static_cast<double>(half_pi), kPiO2Hi);
  EXPECT_LT(fabsl((static_cast<long double>(kPiO2Hi) + kPiO2Lo) - half_pi), 1e-18L);
  EXPECT_LT(fabsl((static_cast<long double>(kPiHi) + kPiLo) - kPiL), 1e-18L);
  EXPECT_LT(fabsl((static_cast<long double>(kPiO4Hi) + kPiO4Lo) - kPiL / 4), 1e-18L);
  for (int g = 0; g <= 8; ++g) {  // Atan2's table: atan c, π/2 − atan c, π − atan c, π/2 + atan c
    const long double at = atanl(static_cast<long double>(kAtanC[g]));
    const long double want[4] = {at, kPiL / 2 - at, kPiL - at, kPiL / 2 + at};
    for (int j = 0; j < 4; ++j) {
      EXPECT_LT(fabsl((static_cast<long double>(kAtanKHi[j][g]) + kAtanKLo[j][g]) - want[j]), 4e-19L) << j << " " << g;
      EXPECT_EQ(kAtanKHi[j][g], static_cast<double>(want[j])) << j << " " << g;
    }
  }
  EXPECT_EQ(kTwoOverPi, static_cast<double>(2 / kPiL));
  // k·P1, k·P2, k·P3 exact for |k| < 2^20: at most 33 significant bits each
  for (double p : {kP1, kP2, kP3}) {
    int e;
    const double m = std::frexp(p, &e);
    EXPECT_EQ(std::ldexp(m, 33), std::trunc(std::ldexp(m, 33))) << p;
  }
}

}  // namespace
}  // namespace bonestream::codec::rotation_math
