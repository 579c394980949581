// BVH channel names, rotation-channel orders and the number syntax, shared by the BVH
// reader (bvh_reader.cpp) and writer (bvh_writer.cpp). Internal to scene/.
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/rotation.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene::bvh {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;
inline constexpr int kDefaultOrder = 1;  // ZYXr: the order of a joint without rotation channels

inline bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

// A finite decimal number; also reports the number of digits after the decimal point.
// Channel values beyond this are no motion capture but a broken file (and would overflow the
// coders' level ranges); rejected with their line (issue 10).
inline constexpr double kMaxBvhValue = 1e9;

inline std::optional<double> ParseNumber(std::string_view s, int* decimals = nullptr) {
  std::string_view body = s;
  if (!body.empty() && body[0] == '+') body.remove_prefix(1);
  if (body.empty() || body[0] == '+') return std::nullopt;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(body.data(), body.data() + body.size(), v, std::chars_format::general);
  if (ec != std::errc() || ptr != body.data() + body.size() || !std::isfinite(v)) return std::nullopt;
  if (decimals != nullptr) {
    int d = 0;
    const size_t dot = body.find('.');
    if (dot != std::string_view::npos) {
      size_t k = dot + 1;
      while (k < body.size() && body[k] >= '0' && body[k] <= '9') ++k;
      d = static_cast<int>(k - dot - 1);
    }
    *decimals = d;
  }
  return v;
}

inline std::optional<BvhChannel> ParseChannel(std::string_view s) {
  static constexpr std::array<std::string_view, 6> kNames = {"Xposition", "Yposition", "Zposition",
                                                             "Xrotation", "Yrotation", "Zrotation"};
  for (size_t i = 0; i < kNames.size(); ++i) {
    if (EqualsNoCase(s, kNames[i])) return static_cast<BvhChannel>(i);
  }
  return std::nullopt;
}

inline const char* ChannelName(BvhChannel c) {
  switch (c) {
    case BvhChannel::kXposition: return "Xposition";
    case BvhChannel::kYposition: return "Yposition";
    case BvhChannel::kZposition: return "Zposition";
    case BvhChannel::kXrotation: return "Xrotation";
    case BvhChannel::kYrotation: return "Yrotation";
    case BvhChannel::kZrotation: return "Zrotation";
  }
  return "?";
}

inline bool IsRotation(BvhChannel c) { return c >= BvhChannel::kXrotation; }
inline int AxisOf(BvhChannel c) { return static_cast<int>(c) % 3; }

// The rotating order of a joint's rotation channels (0..3 of them, file order), padded to
// three axes: one axis A -> A, next(A), next(next(A)); two distinct axes A B -> A B + the
// third. Error text (without location) when the axes name no order.
inline Result<int> OrderOfRotationAxes(const std::vector<int>& axes) {
  if (axes.empty()) return kDefaultOrder;
  if (axes.size() > 3) {
    return MakeError(ErrorCode::kParse, std::to_string(axes.size()) + " rotation channels, expected at most 3");
  }
  std::array<int, 3> a{};
  if (axes.size() == 1) {
    a = {axes[0], (axes[0] + 1) % 3, (axes[0] + 2) % 3};
  } else if (axes.size() == 2) {
    if (axes[0] == axes[1]) {
      return MakeError(ErrorCode::kParse, "two rotation channels about the same axis");
    }
    a = {axes[0], axes[1], 3 - axes[0] - axes[1]};
  } else {
    a = {axes[0], axes[1], axes[2]};
  }
  Result<int> order = RotationOrderFromAxes(static_cast<char>('X' + a[0]), static_cast<char>('X' + a[1]),
                                            static_cast<char>('X' + a[2]), true);
  if (!order.ok()) {
    std::string spelled;
    for (int x : axes) spelled.push_back(static_cast<char>('X' + x));
    return MakeError(ErrorCode::kParse, "rotation channels " + spelled + " name no Euler order (an axis repeats next to itself)");
  }
  return order;
}

}  // namespace bonestream::scene::bvh
