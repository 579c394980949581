// Derives the polynomial coefficients of SPEC.md §6.6.8 (Sin, Cos, Acos, Atan2) and prints
// them as the binary64 values the text lists (hex-float and 17 significant digits).
//
// Method, for each kernel g on [0, zmax] (z = r·r of the reduced argument r): g's Taylor
// series is summed in long double at the m Chebyshev nodes of [0, zmax]; the degree m − 1
// polynomial through those values (near-minimax: Chebyshev interpolation) is found by
// Gaussian elimination in long double on the scaled variable u = z / zmax, and each
// monomial coefficient is rounded to the nearest binary64. The constants of π (the Cody–Waite
// parts of π/2, the hi + lo pairs) come from π's hexadecimal digits, atan 0.5 and atan 1.5
// from their series in __float128 (GCC/Clang's binary128; + − × ÷ only). No libm function
// but cosl (node positions) and ldexp; the output is reproducible on x86-64 Linux, and
// tests/trig_coefficients_test.cpp checks that it is what the SPEC and the codec contain.
//
//   sin r = r + r·z·S(z),          S(z) = Σ_{n≥1} (−1)^n z^(n−1) / (2n+1)!      zmax 0.62
//   cos r = 1 − z/2 + z·z·C(z),    C(z) = Σ_{n≥2} (−1)^n z^(n−2) / (2n)!        zmax 0.62
//   atan b = b + b·z·T(z),         T(z) = Σ_{n≥1} (−1)^n z^(n−1) / (2n+1)       zmax 0.036 (|b| ≤ 3/16)
//   asin s = s + s·z·A(z),         A(z) = Σ_{n≥1} (2n)!/(4^n (n!)^2 (2n+1)) z^(n−1)  zmax 1/4
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

namespace {

using LD = long double;

// Taylor coefficient n (n = 1, 2, ...) of each kernel, as a long double.
LD SinTerm(int n) {
  LD f = 1;
  for (int i = 2; i <= 2 * n + 1; ++i) f *= i;
  return (n % 2 ? -1 : 1) / f;
}
LD CosTerm(int n) {  // n = 1 is the z^0 term of C, i.e. the z^2 coefficient of cos
  LD f = 1;
  for (int i = 2; i <= 2 * (n + 1); ++i) f *= i;
  return ((n + 1) % 2 ? -1 : 1) / f;
}
LD AtanTerm(int n) { return static_cast<LD>(n % 2 ? -1 : 1) / (2 * n + 1); }
LD AsinTerm(int n) {
  LD c = 1;  // (2n)! / (4^n (n!)^2) = prod_{i=1..n} (2i - 1) / (2i)
  for (int i = 1; i <= n; ++i) c *= static_cast<LD>(2 * i - 1) / (2 * i);
  return c / (2 * n + 1);
}

LD Kernel(const std::function<LD(int)>& term, LD z) {
  LD sum = 0, p = 1;
  for (int n = 1; n < 200; ++n) {
    const LD t = term(n) * p;
    sum += t;
    if (std::fabs(t) < 1e-40L) break;
    p *= z;
  }
  return sum;
}

std::vector<double> Fit(const std::function<LD(int)>& term, LD zmax, int m) {
  const LD pi = 3.141592653589793238462643383279502884L;
  std::vector<std::vector<LD>> a(m, std::vector<LD>(m + 1));
  for (int j = 0; j < m; ++j) {
    const LD u = (1 + std::cos(pi * (2 * j + 1) / (2 * m))) / 2;  // node in [0, 1]
    LD p = 1;
    for (int k = 0; k < m; ++k, p *= u) a[j][k] = p;
    a[j][m] = Kernel(term, u * zmax);
  }
  for (int c = 0; c < m; ++c) {  // Gaussian elimination, partial pivoting
    int piv = c;
    for (int r = c + 1; r < m; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    std::swap(a[c], a[piv]);
    for (int r = 0; r < m; ++r) {
      if (r == c) continue;
      const LD f = a[r][c] / a[c][c];
      for (int k = c; k <= m; ++k) a[r][k] -= f * a[c][k];
    }
  }
  std::vector<double> out;
  LD scale = 1;
  for (int k = 0; k < m; ++k, scale *= zmax) out.push_back(static_cast<double>(a[k][m] / a[k][k] / scale));
  return out;
}

void Print(const char* name, const std::vector<double>& c) {
  for (size_t k = 0; k < c.size(); ++k) std::printf("%s%zu = %a  # %.17g\n", name, k + 1, c[k], c[k]);
}


// π in hexadecimal (the digits every reference lists; tests/trig_coefficients_test.cpp checks
// them against long double M_PI). 200 bits are more than the constants need.
constexpr const char* kPiHex = "3243f6a8885a308d313198a2e03707344a4093822299f31d008";

// Bit b (b = 0 the leading 1 of π/2 = 1.921fb5...) of π/2: π's bits shifted by one.
int PiOver2Bit(int b) {
  const int pos = b + 2;  // bit index in the hex string: "3" = 0011, its 1 bits are 2^1 and 2^0
  const int digit = pos / 4, shift = 3 - pos % 4;
  const char ch = kPiHex[digit];
  const int v = ch <= '9' ? ch - '0' : ch - 'a' + 10;
  return (v >> shift) & 1;
}
// Σ bits [from, to) of π/2 as a binary64 (exact when to − from ≤ 53), rounded to nearest
// when `round` (from the next bit, ties do not occur here).
double PiOver2Bits(int from, int to, bool round) {
  long double v = 0;
  for (int b = from; b < to; ++b)
    if (PiOver2Bit(b)) v += std::ldexp(1.0L, -b);
  double d = static_cast<double>(v);
  if (round && PiOver2Bit(to)) d += std::ldexp(1.0, -(to - 1));
  return d;
}

using F128 = __float128;
F128 PiOver2_128() {
  F128 v = 0;
  for (int b = 0; b < 113; ++b)
    if (PiOver2Bit(b)) v += static_cast<F128>(std::ldexp(1.0, -b));
  return v;
}
F128 Atan128(F128 x) {  // |x| < 1: Σ (−1)^n x^(2n+1) / (2n+1)
  F128 sum = 0, p = x;
  for (int n = 0; n < 400; ++n, p *= -x * x) sum += p / (2 * n + 1);
  return sum;
}
void PrintHiLo(const char* name, F128 v) {
  const double hi = static_cast<double>(v);
  const double lo = static_cast<double>(v - static_cast<F128>(hi));
  std::printf("%s_hi = %a  # %.17g\n%s_lo = %a  # %.17g\n", name, hi, hi, name, lo, lo);
}

}  // namespace

int main() {
  Print("S", Fit(SinTerm, 0.62L, 6));
  Print("C", Fit(CosTerm, 0.62L, 6));
  Print("T", Fit(AtanTerm, 0.036L, 8));
  Print("A", Fit(AsinTerm, 0.25L, 12));
  // Cody–Waite π/2 = P1 + P2 + P3 + P4: three times 33 bits (so k·P1, k·P2, k·P3 are exact
  // for |k| < 2^20), then the next 53 bits rounded.
  const double p1 = PiOver2Bits(0, 33, false), p2 = PiOver2Bits(33, 66, false), p3 = PiOver2Bits(66, 99, false),
               p4 = PiOver2Bits(99, 152, true);
  std::printf("P1 = %a  # %.17g\nP2 = %a  # %.17g\nP3 = %a  # %.17g\nP4 = %a  # %.17g\n", p1, p1, p2, p2, p3, p3, p4, p4);
  const F128 pio2 = PiOver2_128();
  PrintHiLo("PIO2", pio2);
  PrintHiLo("PI", 2 * pio2);
  PrintHiLo("PIO4", pio2 / 2);
  // Atan2's K table: for c = g/8 (g = 0, 2..8; g = 1 is c = 0 too, so that no small result
  // is a difference of two larger terms) atan c, π/2 − atan c, π − atan c, π/2 + atan c.
  for (int g = 0; g <= 8; ++g) {
    const F128 at = g == 8 ? pio2 / 2 : Atan128(static_cast<F128>(g == 1 ? 0 : g) / 8);
    const F128 k[4] = {at, pio2 - at, 2 * pio2 - at, pio2 + at};
    for (int j = 0; j < 4; ++j) {
      char name[16];
      std::snprintf(name, sizeof name, "K%d_%d", j, g);
      PrintHiLo(name, k[j]);
    }
  }
  const double two_over_pi = static_cast<double>(1 / pio2);
  std::printf("TWO_OVER_PI = %a  # %.17g\n", two_over_pi, two_over_pi);
  const double three_pio4 = static_cast<double>(3 * pio2 / 2);
  std::printf("THREE_PIO4 = %a  # %.17g\n", three_pio4, three_pio4);
  return 0;
}
