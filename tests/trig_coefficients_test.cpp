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
  // 6 + 6 + 12 + 12 polynomial coefficients, 4 parts of π/2, 5 hi/lo pairs, 2/π, 3π/4
  ASSERT_EQ(values.size(), 36u + 4u + 10u + 2u);
  const std::string spec = tool_test::FileText(std::string(BONESTREAM_SOURCE_DIR) + "/conformance/SPEC.md");
  const std::string code = tool_test::FileText(std::string(BONESTREAM_SOURCE_DIR) + "/codec/src/rotation_math.hpp");
  const size_t section = spec.find("#### 6.6.8");
  ASSERT_NE(section, std::string::npos);
  for (const auto& [name, hex] : values) {
    EXPECT_NE(spec.find(hex, section), std::string::npos) << name << " " << hex << " not in SPEC.md §6.6.8";
    EXPECT_NE(code.find(hex), std::string::npos) << name << " " << hex << " not in rotation_math.hpp";
    EXPECT_EQ(std::strtod(hex.c_str(), nullptr) == 0, false) << name;
  }
  EXPECT_EQ(std::strtod(values.at("P1").c_str(), nullptr), kP1);
  EXPECT_EQ(std::strtod(values.at("P4").c_str(), nullptr), kP4);
  EXPECT_EQ(std::strtod(values.at("ATAN_3HALVES_lo").c_str(), nullptr), kAtan3HalvesLo);
}

TEST(TrigCoefficients, PiConstantsAgreeWithLongDouble) {
  const long double half_pi = kPiL / 2;
  const long double sum = ((static_cast<long double>(kP1) + kP2) + kP3) + kP4;
  EXPECT_LT(fabsl(sum - half_pi), 1e-18L);  // long double's own precision (π to 64 bits)
  EXPECT_EQ(static_cast<double>(half_pi), kPiO2Hi);
  EXPECT_LT(fabsl((static_cast<long double>(kPiO2Hi) + kPiO2Lo) - half_pi), 1e-18L);
  EXPECT_LT(fabsl((static_cast<long double>(kPiHi) + kPiLo) - kPiL), 1e-18L);
  EXPECT_LT(fabsl((static_cast<long double>(kPiO4Hi) + kPiO4Lo) - kPiL / 4), 1e-18L);
  EXPECT_LT(fabsl((static_cast<long double>(kAtanHalfHi) + kAtanHalfLo) - atanl(0.5L)), 1e-18L);
  EXPECT_LT(fabsl((static_cast<long double>(kAtan3HalvesHi) + kAtan3HalvesLo) - atanl(1.5L)), 1e-18L);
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
