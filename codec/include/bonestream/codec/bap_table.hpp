// The one table of the 296 MPEG-4 Body Animation Parameters (BAPs): number, name, H-Anim
// joint, rotation/translation axis, coding group and position, and the two BQP step tables.
// Facts: ../shared/reference/fba-bitstream-facts.md §7, §13, §15, §16.
#pragma once

#include <array>
#include <span>
#include <string_view>

namespace bonestream::codec {

inline constexpr int kNumBaps = 296;          // 186 standard + 110 extension BAPs
inline constexpr int kNumStandardBaps = 186;  // BAPs 1..186 have a joint
inline constexpr int kNumBapGroups = 24;

// Axis codes (Visage BAPRotationAxis): ±1, ±2, ±3 = rotation about ±X, ±Y, ±Z;
// 4, 5, 6 = translation along X, Y, Z (BAPs 181..183 only); 0 = none (extension BAPs).
enum BapAxis : int {
  kBapAxisNone = 0,
  kBapRotX = 1, kBapRotY = 2, kBapRotZ = 3,
  kBapRotNegX = -1, kBapRotNegY = -2, kBapRotNegZ = -3,
  kBapTransX = 4, kBapTransY = 5, kBapTransZ = 6,
};

struct BapInfo {
  int number;             // 1..296
  std::string_view name;  // "l_shoulder_flexion"; extension BAPs "extension_bap_K"
  std::string_view joint; // H-Anim joint name without "hanim_"; "" for extension BAPs
  int axis;               // BapAxis
  int group;              // 1..24
  int position;           // 0-based position inside the group (coding order)
  int bqp_active;         // BQP of the Visage "experiment -edp" table (the one in use)
  int bqp_standard;       // BQP of the "#if 0 standard" table

  bool is_translation() const { return axis >= kBapTransX; }
  bool is_rotation() const { return axis != kBapAxisNone && axis < kBapTransX; }
};

// The entry of BAP `number` (1..296). Precondition: 1 <= number <= 296.
const BapInfo& Bap(int number);
// The BAP numbers of group `group` (1..24) in coding order (mask bits, min/max fields,
// arithmetic-coded symbols).
std::span<const int> BapGroup(int group);
// The BAP with this name ("l_elbow_flexion"), or 0.
int BapNumberOfName(std::string_view name);

// Which BQP table quantizes: the active Visage one (default, the only one that decodes
// Visage files) or the "standard" one. Nothing in the stream says which; SPEC-FBA.md §2.
enum class BqpTable { kActive, kStandard };
inline int BapStep(int number, BqpTable table) {
  return table == BqpTable::kActive ? Bap(number).bqp_active : Bap(number).bqp_standard;
}

// 1e-5 rad per unit for rotation BAPs; translations are in 1/1000 model unit (mm when the
// model is in metres). Fact sheet §13.
inline constexpr double kBapAngleUnit = 1e-5;
inline constexpr double kBapTranslationUnit = 1e-3;

}  // namespace bonestream::codec
