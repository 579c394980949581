// The BBA stream at the scene level: what the encoder needs from a skeleton and its motion
// (the header: ID set, steps, Q, period; key-frame selection; source frames), and what a
// decoded stream gives back (the model record's skeleton, the stream-bone -> skeleton-bone
// mapping, the motion) and how far it is from the source (DESIGN.md §4 error measures).
// Tools and embedders make the same choices through these (a live encoder too:
// BbaSourceFrameOf per frame into codec::BbaEncoder::PushFrame).
#pragma once

#include <cstddef>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

// How the encoder spreads precision over the bones (SPEC.md §7.2).
enum class BbaAllocation {
  kUniform,  // one step per class for every bone (every stream before header version 2)
  kLever,    // rotation/scale steps coarsened per bone by its lever (header extension 2)
};

// How SelectKeyFrames chooses among the key-frame sets that meet the tolerance (SPEC.md §7.2).
enum class KeyFrameSelection {
  kGreedy,  // from each key, the farthest next key that fits (the §7 rule)
  kFewest,  // the fewest keys over the same gaps (dynamic programming; never more than kGreedy)
};

struct BbaEncodeSettings {
  int quant = 1;                    // Q 0..31 (0 = lossless at the source precision)
  int intra_period = -1;            // frames; -1 = one second
  double keyframe_tolerance = 0.0;  // model units; 0 = keep every frame
  int prediction_order = 1;         // 1 or 2
  codec::BbaCodingMode mode = codec::BbaCodingMode::kPredictive;
  codec::BbaEntropyCoder entropy_coder = codec::BbaEntropyCoder::kFba;  // predictive mode: FBA or rANS
  // How the decoder interpolates (header extension 6, SPEC.md §6.5): the key frames are
  // chosen, and every error measured, with this interpolation.
  codec::BbaInterpolation interpolation = codec::BbaInterpolation::kSlerp;
  double rotation_step = 0.0;       // base step in rad; 0 = default (SPEC.md §7)
  double translation_step = 0.0;    // base step in model units; 0 = default
  double step_scale = 1.0;          // multiplies both base steps (Q >= 1): the rate search's knob
  BbaAllocation allocation = BbaAllocation::kUniform;
  // Per skeleton bone (empty: none): added to the allocation's step shift of the bone's
  // lever classes (clamped to 0..kMaxBoneStepShift); the rate search's per-bone refinement.
  std::vector<int> bone_step_shift_delta;
  // With keyframe_tolerance > 0: choose the key frames on the decoded motion of an encode of
  // every frame (keys_from of SelectKeyFrames), so that the tolerance bounds the final error
  // of the interpolated frames (quantization included); false: on the source motion.
  bool keyframes_on_decoded = false;
  // With keyframe_tolerance > 0: how the key frames are chosen (the rate search: kFewest).
  KeyFrameSelection keyframe_selection = KeyFrameSelection::kGreedy;
  bool embed_model = false;         // model record = the clip's .sbm model (else the skeleton)
  // Encode as a live stream (BbaEncoder::Start / PushFrame, header fixed before the first
  // frame) with this latency; false: the whole-clip encoder (ranges from every frame).
  bool live = false;
  codec::BbaLatency latency = codec::BbaLatency::kNormal;
};

// Joint-position error of a decoded motion against the source (DESIGN.md §4).
struct MotionError {
  double max_err = 0.0;        // max over frames and joints of |p - p'| (model units)
  double mean_err = 0.0;       // mean over frames and joints
  double err_pct_height = 0.0; // max_err as a percentage of the skeleton height
  double mse = 0.0;            // the paper's eq. 5: mean squared error over the animated
                               // parameter vectors (rad for rotations, model units for the rest)
  double height = 0.0;
};

// The ID set, steps, Q and period of a skeleton's stream (SPEC.md §7). `decimals`: the
// source precision (BVH text), for the lossless Q = 0.
Result<codec::BbaHeader> MakeBbaHeader(const Skeleton& skeleton, double frame_time, int decimals, const BbaEncodeSettings& settings);

// The lever of every bone: the largest rest-pose distance from its joint to a joint below it
// (End Sites included), in model units; 0 for a bone with nothing below it.
std::vector<double> BoneLevers(const Skeleton& skeleton);
// Per-bone step shifts for BbaAllocation::kLever (SPEC.md §7.2): shift = round(log2(L_max /
// max(L, height / 64))), 0..kMaxBoneStepShift, for bones whose rotation or scale is animated
// (0 for the others), so that every bone's step moves the joints below it about as far as
// the longest-levered bone's step does (within a factor sqrt 2).
std::vector<uint8_t> LeverStepShifts(const Skeleton& skeleton);

// The mask of a skeleton's animated components, and one frame as the encoder takes it.
codec::BbaFrameMask AnimatedMask(const Skeleton& skeleton);
codec::BbaSourceFrame BbaSourceFrameOf(const codec::BbaFrameMask& mask, const Pose& pose, uint32_t frame_number);

// The frames to keep so that interpolating the others (as the decoder does, with the
// stream's `interpolation`) stays within `tolerance` of every world joint position. Always
// keeps the first and last frame; no gap is longer than `max_gap` frames.
std::vector<size_t> SelectKeyFrames(const Skeleton& skeleton, const Motion& motion, double tolerance, size_t max_gap,
                                    KeyFrameSelection selection = KeyFrameSelection::kGreedy,
                                    codec::BbaInterpolation interpolation = codec::BbaInterpolation::kSlerp);
// The same with the kept frames' poses taken from `keys_from` (the decoded, quantized
// motion, frame for frame), interpolated as the decoder does and compared with `motion` (the
// source): the interpolated frames' error is then the decoded stream's own (SPEC.md §7.2,
// key frames on the decoded motion).
std::vector<size_t> SelectKeyFrames(const Skeleton& skeleton, const Motion& motion, const Motion& keys_from, double tolerance, size_t max_gap,
                                    KeyFrameSelection selection = KeyFrameSelection::kGreedy,
                                    codec::BbaInterpolation interpolation = codec::BbaInterpolation::kSlerp);

MotionError CompareMotions(const Skeleton& skeleton, const Motion& reference, const Motion& decoded);

// The same measure accumulated frame by frame (a streaming encode compares each frame as the
// decoder gives it back): Add the frames in order, then Result(); equal, bit for bit, to
// CompareMotions over the same frames.
class MotionErrorMeter {
 public:
  explicit MotionErrorMeter(const Skeleton& skeleton) : skeleton_(&skeleton) {}
  void Add(const Pose& reference, const Pose& decoded);
  MotionError Result() const;

 private:
  const Skeleton* skeleton_;
  double max_err_ = 0.0, sum_ = 0.0, sq_ = 0.0;
  size_t count_ = 0, params_ = 0;
};

// The skeleton a model record carries (a skeleton record, or an .sbm model's skeleton).
Result<Skeleton> SkeletonOfBbaModel(codec::BbaModelType type, const uint8_t* data, size_t size);
// Stream bone index -> skeleton bone index; error when the skeleton lacks a boneID.
Result<std::vector<int>> MapBbaBones(const codec::BbaHeader& header, const Skeleton& skeleton);

// The skeleton of a .bba file's model, and the decoded motion (every frame, interpolated and
// concealed ones included) in skeleton bone order.
struct DecodedClip {
  Skeleton skeleton;
  Motion motion;
};
Result<DecodedClip> DecodeBbaToClip(const codec::BbaFile& file, size_t first_unit = 0);

}  // namespace bonestream::scene
