// The cross-check of the reference FBA encoder (conformance/reference_fba/) against the
// codec's decoder, shared by generate_streams and tests/fba_reference_encoder_test.cpp:
// frames converted between the two encoders' types, the codec's decode of a reference stream
// compared with the reference reconstruction (exactly), and the reference encoder's logged
// fields read back from the bytes. Header-only: conformance/*.cpp are programs.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "ref_fba_encoder.hpp"

namespace bonestream::conformance {

namespace ref = reference_fba;

inline ref::RefFrame ToRefFrame(const codec::BapFrame* body, const codec::FapFrame* face) {
  ref::RefFrame r;
  if (body) {
    r.number = body->number;
    for (size_t i = 0; i < ref::kBaps; ++i) {
      r.bap_mask[i] = body->mask[i];
      r.bap[i] = body->value[i];
    }
  }
  if (face) {
    r.number = face->number;
    for (size_t i = 0; i < ref::kFaps; ++i) {
      r.fap_mask[i] = face->mask[i];
      r.fap[i] = face->value[i];
    }
    r.viseme = face->viseme;
    r.expression = face->expression;
  }
  return r;
}

inline std::vector<ref::RefFrame> ToRefFrames(const codec::BapSequence& seq) {
  std::vector<ref::RefFrame> out;
  for (const auto& f : seq.frames) out.push_back(ToRefFrame(&f, nullptr));
  return out;
}

// The reference encoder's fields (mask types, range flags, time code, skip chunks) read back
// from the bytes at the offsets it logged; "" when every one holds the logged value.
inline std::string ReadBackFields(const ref::RefOutput& out) {
  for (const auto& p : out.planes) {
    for (const auto& f : p.fields) {
      uint32_t v = 0;
      for (int i = 0; i < f.bits; ++i) {
        const size_t bit = f.bit + static_cast<size_t>(i);
        if (bit / 8 >= out.bytes.size()) return "field " + f.what + " of frame " + std::to_string(p.number) + " is past the stream end";
        v = (v << 1) | ((out.bytes[bit / 8] >> (7 - bit % 8)) & 1u);
      }
      if (v != f.value) {
        return "field " + f.what + " of frame " + std::to_string(p.number) + " at bit " + std::to_string(f.bit) + " reads " +
               std::to_string(v) + ", the encoder wrote " + std::to_string(f.value);
      }
    }
  }
  return "";
}

// The codec's decode of a reference stream against the reference: same planes (number, intra,
// plane start code, skip, object mask), the same masks and exactly the reference's reconstruction, and the
// frame rate it sent. "" when they agree.
inline std::string CompareWithReference(const ref::RefOutput& out, const ref::RefOptions& o, const codec::FbaDecoded& d) {
  const bool face = (o.object_mask & 1) != 0;
  if (d.frames.size() != out.recon.size() || d.plane_info.size() != out.planes.size()) {
    return "the codec decodes " + std::to_string(d.frames.size()) + " planes, the reference wrote " + std::to_string(out.recon.size());
  }
  if (face && d.face_frames.size() != out.recon.size()) return "the codec decodes no FAP part";
  for (size_t k = 0; k < out.recon.size(); ++k) {
    const auto& r = out.recon[k];
    const auto& p = out.planes[k];
    const auto& info = d.plane_info[k];
    const std::string at = "plane " + std::to_string(k) + " (frame " + std::to_string(r.number) + "): ";
    if (d.frames[k].number != r.number) return at + "the codec numbers it " + std::to_string(d.frames[k].number);
    if (info.intra != p.intra || info.start_code != p.start_code || info.skip != p.skip || info.object_mask != p.object_mask) {
      return at + "plane header differs (intra " + std::to_string(info.intra) + "/" + std::to_string(p.intra) + ", start code " +
             std::to_string(info.start_code) + "/" + std::to_string(p.start_code) + ", skip " + std::to_string(info.skip) + "/" +
             std::to_string(p.skip) + ")";
    }
    for (size_t i = 0; i < ref::kBaps; ++i) {
      const bool m = r.bap_mask[i] != 0;
      if ((d.frames[k].mask[i] != 0) != m || d.frames[k].value[i] != (m ? r.bap[i] : 0)) {
        return at + "BAP " + std::to_string(i + 1) + ": the codec decodes " + std::to_string(d.frames[k].value[i]) + " (mask " +
               std::to_string(d.frames[k].mask[i]) + "), the reference reconstructs " + std::to_string(r.bap[i]) + " (mask " +
               std::to_string(r.bap_mask[i]) + ")";
      }
    }
    if (!face) continue;
    const auto& ff = d.face_frames[k];
    for (size_t i = 0; i < ref::kFaps; ++i) {
      const bool m = r.fap_mask[i] != 0;
      if ((ff.mask[i] != 0) != m || ff.value[i] != (m ? r.fap[i] : 0)) {
        return at + "FAP " + std::to_string(i + 1) + ": the codec decodes " + std::to_string(ff.value[i]) + ", the reference reconstructs " +
               std::to_string(r.fap[i]);
      }
    }
    if (ff.viseme != r.viseme || ff.expression != r.expression) {
      auto list = [](const auto& a) {
        std::string t;
        for (auto v : a) t += (t.empty() ? "" : ",") + std::to_string(v);
        return t;
      };
      return at + "FAP 1/2: the codec decodes " + list(ff.viseme) + " / " + list(ff.expression) + ", the reference reconstructs " +
             list(r.viseme) + " / " + list(r.expression);
    }
  }
  const double fps = o.frame_rate > 0 ? o.frame_rate + o.frame_rate_sixteenths / 16.0 : 30.0;
  if (std::fabs(d.fps - fps) > 1e-9) return "the codec reads a frame rate of " + std::to_string(d.fps) + ", sent " + std::to_string(fps);
  return ReadBackFields(out);
}

}  // namespace bonestream::conformance
