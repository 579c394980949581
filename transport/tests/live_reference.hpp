// What the transport tests compare a receiver against: the units a publisher sent, decoded
// from the start by a fresh BbaDecoder (the encoder's reconstruction: decoding gives exactly
// it, SPEC.md §6.7), and the check that a receiver's frames are that reconstruction from its
// join point on, except frames marked concealed, which end at an intra unit.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/transport/live_message.hpp"
#include "bonestream/transport/live_publisher.hpp"

namespace transport_test {

// Every message a publisher sent, in order.
class MemorySink : public bonestream::transport::LiveMessageSink {
 public:
  struct Sent {
    bonestream::transport::LiveMessageType type;
    std::vector<uint8_t> bytes;
  };
  bonestream::Status Send(bonestream::transport::LiveMessageType type, const std::vector<uint8_t>& m) override {
    sent.push_back({type, m});
    return bonestream::Status::Ok();
  }
  std::vector<Sent> sent;
};

// A decoded frame as the checks keep it: its number, its flag and a 64-bit FNV-1a hash of
// every value's bytes (so that 50 receivers x 7200 frames need not be held in memory).
struct FrameDigest {
  uint32_t frame_number = 0;
  bool concealed = false;
  uint64_t hash = 0;
};

inline FrameDigest DigestOf(const bonestream::codec::BbaDecodedFrame& f) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const double* v, size_t n) {
    const auto* b = reinterpret_cast<const unsigned char*>(v);
    for (size_t i = 0; i < n * sizeof(double); ++i) h = (h ^ b[i]) * 1099511628211ull;
    h = (h ^ 0xFF) * 1099511628211ull;  // separator: counts matter
  };
  for (const auto& bone : f.bones) mix(bone.data(), bone.size());
  for (const auto& m : f.muscles) {
    mix(m.control_points.data(), m.control_points.size());
    mix(m.weights.data(), m.weights.size());
    mix(m.knots.data(), m.knots.size());
  }
  return {f.frame_number, f.concealed, h};
}

struct Reference {
  std::map<uint32_t, uint64_t> frames;  // frame number -> hash of the reconstruction
  std::set<uint32_t> intra_frames;
};

inline Reference MakeReference(const bonestream::codec::BbaHeader& header, const std::vector<bonestream::codec::BbaAccessUnit>& units) {
  Reference ref;
  bonestream::codec::BbaFile file;
  file.header = header;
  file.units = units;
  auto frames = bonestream::codec::DecodeBbaUnits(file);
  EXPECT_TRUE(frames.ok()) << (frames.ok() ? "" : frames.error().message);
  if (frames.ok())
    for (auto& f : *frames) ref.frames[f.frame_number] = DigestOf(f).hash;
  for (const auto& u : units)
    if (u.intra) ref.intra_frames.insert(u.frame_number);
  return ref;
}

struct CheckReport {
  size_t exact = 0;
  size_t concealed = 0;
  uint32_t first = 0;
  uint32_t last = 0;
};

// `frames` (in the order received): the first is an intra frame; frame numbers are
// consecutive; each frame is either concealed or equal to the reference; a concealed run
// ends at an intra frame (or at the end). Failures name `who` and the frame.
inline CheckReport CheckFrames(const std::string& who, const std::vector<FrameDigest>& frames, const Reference& ref) {
  CheckReport r;
  if (frames.empty()) {
    ADD_FAILURE() << who << ": no frames";
    return r;
  }
  r.first = frames.front().frame_number;
  EXPECT_TRUE(ref.intra_frames.count(r.first)) << who << ": first frame " << r.first << " is not an intra frame";
  bool in_concealed = false;
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    if (i > 0 && f.frame_number != frames[i - 1].frame_number + 1) {
      ADD_FAILURE() << who << ": frame " << f.frame_number << " follows frame " << frames[i - 1].frame_number;
      return r;
    }
    if (f.concealed) {
      ++r.concealed;
      in_concealed = true;
      continue;
    }
    if (in_concealed) {
      EXPECT_TRUE(ref.intra_frames.count(f.frame_number)) << who << ": concealment ends at frame " << f.frame_number << ", not an intra frame";
    }
    in_concealed = false;
    auto it = ref.frames.find(f.frame_number);
    if (it == ref.frames.end() || it->second != f.hash) {
      ADD_FAILURE() << who << ": frame " << f.frame_number << " differs from the encoder's reconstruction";
      return r;
    }
    ++r.exact;
  }
  r.last = frames.back().frame_number;
  return r;
}

}  // namespace transport_test
