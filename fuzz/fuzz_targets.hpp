// The fuzzing entry points, one per input format. The libFuzzer targets (fuzz/*_fuzzer.cpp)
// call them, and tests/fuzz_regression_test.cpp replays every kept input through the same
// functions in the normal (and the ASan) test build. Each function must return normally for
// every input: errors are fine, crashes, hangs, leaks and huge allocations are not.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_demuxer.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/crc32.hpp"
#include "bonestream/codec/fba_mp4_track.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/fba_stream_decoder.hpp"
#include "bonestream/codec/mp4_demuxer.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sb_xmt.hpp"
#include "bonestream/scene/sbm_io.hpp"
#include "bonestream/scene/skeleton_chunk.hpp"

namespace bonestream::fuzz {

// Rewrites every chunk's CRC-32 of a .bba image so that mutated payloads get past the check
// and reach the header, unit and frame parsers. Leaves the image alone where the chunk
// structure itself is broken.
inline std::vector<uint8_t> FixBbaCrcs(const uint8_t* data, size_t size) {
  std::vector<uint8_t> b(data, data + size);
  size_t pos = 12;
  if (b.size() > 8 && b[8] == 1) {  // version 1: chunks with CRC-32
    while (b.size() >= 12 && pos <= b.size() - 12) {
      const uint32_t length = (uint32_t{b[pos + 4]} << 24) | (uint32_t{b[pos + 5]} << 16) | (uint32_t{b[pos + 6]} << 8) | b[pos + 7];
      if (length > b.size() - pos - 12) break;
      uint32_t crc = codec::Crc32(b.data() + pos, 4);
      crc = codec::Crc32(b.data() + pos + 8, length, crc);
      for (int i = 0; i < 4; ++i) b[pos + 8 + length + static_cast<size_t>(i)] = static_cast<uint8_t>(crc >> (24 - 8 * i));
      pos += 12 + static_cast<size_t>(length);
    }
    return b;
  }
  // version 3: records (SPEC.md §2.2) with CRC-8 or CRC-16
  auto varint = [&](size_t* at, uint64_t* v) {
    *v = 0;
    for (int i = 0; i < 5 && *at < b.size(); ++i) {
      const uint8_t c = b[(*at)++];
      *v |= static_cast<uint64_t>(c & 0x7f) << (7 * i);
      if (!(c & 0x80)) return true;
    }
    return false;
  };
  while (pos + 2 <= b.size() && (b[pos] & 0xF0) == codec::kBbaLeadNibble) {
    const uint8_t form = b[pos + 1];
    size_t at = pos + 2;
    uint64_t v = 0;
    uint64_t length = form;
    if (form >= codec::kBbaFormPredicted) {
      const bool frame_field = form == codec::kBbaFormIntra || (form < codec::kBbaFormIntra && (form & 63) == 63);
      if (frame_field && !varint(&at, &v)) break;
      if (!varint(&at, &length)) break;
    }
    const size_t crc_size = at + length - pos <= codec::kBbaCrc8MaxCovered ? 1 : 2;
    if (length > b.size() || at + length + crc_size > b.size()) break;
    if (crc_size == 1) {
      b[at + length] = codec::Crc8(b.data() + pos, at + length - pos);
    } else {
      const uint16_t crc = codec::Crc16(b.data() + pos, at + length - pos);
      b[at + length] = static_cast<uint8_t>(crc >> 8);
      b[at + length + 1] = static_cast<uint8_t>(crc);
    }
    pos = at + length + crc_size;
  }
  return b;
}

// The streaming path: the demuxer fed in small chunks, the decoder recovering from damage.
inline void DemuxBbaImage(const uint8_t* data, size_t size) {
  codec::BbaDemuxer demux;
  codec::BbaDecoder decoder;
  bool ready = false;
  codec::BbaDecodedFrame frame;
  size_t frames = 0;
  auto drain = [&] {
    codec::BbaDemuxEvent ev;
    while (demux.Next(&ev) == codec::BbaDemuxStatus::kEvent) {
      if (ev.type == codec::BbaDemuxEventType::kHeader) ready = decoder.Init(demux.header()).ok();
      if (!ready) continue;
      if (ev.type == codec::BbaDemuxEventType::kUnit) (void)decoder.SendUnit(ev.unit);
      if (ev.type == codec::BbaDemuxEventType::kUnitsLost) decoder.SendLost();
      while (decoder.ReceiveFrame(&frame) == codec::BbaReceiveStatus::kFrame && ++frames < (1u << 16)) {
      }
    }
  };
  for (size_t pos = 0; pos < size; pos += 13) {
    demux.Push(data + pos, std::min<size_t>(13, size - pos));
    drain();
  }
  demux.PushEnd();
  drain();
}

inline void DecodeBbaImage(const uint8_t* data, size_t size) {
  auto file = codec::ParseBbaFile(data, size, "fuzz.bba");
  if (!file.ok()) return;
  for (const auto& u : file->units) (void)codec::InspectBbaUnit(file->header, u);
  // a streaming decoder that keeps going after errors (it resets and waits for an intra unit)
  codec::BbaDecoder decoder;
  if (decoder.Init(file->header).ok()) {
    std::vector<codec::BbaDecodedFrame> frames;
    for (const auto& u : file->units) {
      (void)DecodeUnitInto(decoder, u, &frames);
      if (frames.size() > 4096) frames.clear();
    }
  }
  // seeking: decode from the middle intra unit
  const uint32_t seek = file->SeekUnit(file->units.empty() ? 0 : file->units.back().frame_number / 2);
  (void)codec::DecodeBbaUnits(*file, seek);
  if (file->model.type == codec::BbaModelType::kSkeleton) (void)scene::ParseSkeleton(file->model.bytes.data(), file->model.bytes.size());
  if (file->model.type == codec::BbaModelType::kSbm) (void)scene::DecodeSbm(file->model.bytes);
}

// .bba container + stream header + BBA decoder (both coding modes).
inline void FuzzBbaFile(const uint8_t* data, size_t size) {
  DecodeBbaImage(data, size);
  const std::vector<uint8_t> fixed = FixBbaCrcs(data, size);
  DecodeBbaImage(fixed.data(), fixed.size());
  DemuxBbaImage(data, size);
  DemuxBbaImage(fixed.data(), fixed.size());
}

// .fba (MPEG-4 FBA object, BAP planes).
inline void FuzzFba(const uint8_t* data, size_t size) {
  codec::FbaDecoder decoder;
  (void)decoder.Decode(data, size);
}

// MP4 (progressive, fragmented, DASH segments): the incremental demuxer fed in chunks of
// `chunk` bytes, and whatever track it yields decoded as it comes: a BBA track's samples
// through BbaDecoder (header from the DSI), an FBA track's DSI + samples + end code through
// FbaStreamDecoder.
inline void DemuxMp4Image(const uint8_t* data, size_t size, size_t chunk) {
  codec::Mp4Demuxer demux;
  codec::BbaDecoder bba;
  bool bba_ready = false;
  codec::FbaStreamDecoder fba;
  codec::BbaDecodedFrame frame;
  codec::BapFrame plane;
  size_t frames = 0;
  auto drain_fba = [&] {
    while (frames < (1u << 16)) {
      auto r = fba.Receive(&plane);
      if (!r.ok() || *r != codec::FbaReceive::kFrame) break;
      ++frames;
    }
  };
  auto drain_bba = [&] {
    while (frames < (1u << 16) && bba.ReceiveFrame(&frame) == codec::BbaReceiveStatus::kFrame) ++frames;
  };
  auto pull = [&]() -> bool {  // true at the end of the input
    codec::Mp4DemuxEvent ev;
    while (true) {
      auto r = demux.Next(&ev);
      if (!r.ok() || *r != codec::Mp4DemuxStatus::kEvent) return r.ok() && *r == codec::Mp4DemuxStatus::kEnd;
      const codec::Mp4TrackInfo& t = demux.track();
      const std::vector<uint8_t>& dsi = t.decoder_specific_info;
      if (ev.type == codec::Mp4DemuxEventType::kTrack) {
        if (t.kind == codec::Mp4StreamKind::kBba && dsi.size() > 1) {
          auto h = codec::ParseBbaHeader(dsi.data() + 1, dsi.size() - 1);
          bba_ready = h.ok() && bba.Init(*h).ok();
        } else if (t.kind == codec::Mp4StreamKind::kFba) {
          (void)fba.Send(dsi);
        }
      } else if (t.kind == codec::Mp4StreamKind::kBba) {
        if (!bba_ready) continue;
        (void)bba.SendUnit(codec::BbaUnitView{ev.sample.frame_number, ev.sample.sync, ev.sample.data, ev.sample.size});
        drain_bba();
      } else {
        (void)fba.Send(ev.sample.data, ev.sample.size);
        drain_fba();
      }
    }
  };
  for (size_t pos = 0; pos < size; pos += chunk) {
    demux.Push(data + pos, std::min(chunk, size - pos));
    if (pull()) break;
  }
  demux.PushEnd();
  const bool end = pull();
  if (end && demux.have_track() && demux.track().kind == codec::Mp4StreamKind::kFba) {
    (void)fba.Send(codec::kFbaEndCodeBytes, sizeof codec::kFbaEndCodeBytes);
    fba.Flush();
    drain_fba();
  }
  if (bba_ready) {
    bba.Flush();
    drain_bba();
  }
}

inline void FuzzMp4(const uint8_t* data, size_t size) {
  DemuxMp4Image(data, size, size > 0 ? size : 1);  // one push
  DemuxMp4Image(data, size, 7);                     // small chunks: every partial-box path
  auto t = codec::ReadMp4Track(data, size, "fuzz.mp4");
  if (t.ok() && t->track.kind == codec::Mp4StreamKind::kFba) {
    std::vector<std::vector<uint8_t>> samples;
    for (auto& s : t->samples) samples.push_back(std::move(s.bytes));
    const std::vector<uint8_t> fba = codec::JoinFbaSamples(t->track.decoder_specific_info, samples);
    // the writer's side: cutting the joined stream into samples again must not crash either
    (void)codec::SplitFbaForMp4(fba.data(), fba.size());
  }
}

// rANS-profile units (SPEC.md §10): a .bba image (CRCs rewritten) whose predictive header is
// switched to the rANS entropy coder, so that every unit it carries, damaged or not, goes
// through the rANS value decoder; seeded from the conformance rANS streams. A header already
// naming a rANS coder keeps it (entropy_coder 2: chained states, §10.2); an FBA-coded one
// becomes entropy_coder 1 or 2 by the input's length.
inline void FuzzRansUnits(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> fixed = FixBbaCrcs(data, size);
  auto file = codec::ParseBbaFile(fixed.data(), fixed.size(), "fuzz.bba");
  if (!file.ok() || file->header.mode != codec::BbaCodingMode::kPredictive) return;
  if (!codec::IsRans(file->header.entropy_coder)) {
    file->header.entropy_coder = size % 2 ? codec::BbaEntropyCoder::kRansChained : codec::BbaEntropyCoder::kRans;
  }
  file->header.version = file->header.WrittenVersion();
  if (!file->header.Validate().ok()) return;
  for (const auto& u : file->units) (void)codec::InspectBbaUnit(file->header, u);
  codec::BbaDecoder decoder;
  if (!decoder.Init(file->header).ok()) return;
  std::vector<codec::BbaDecodedFrame> frames;
  for (const auto& u : file->units) {
    (void)DecodeUnitInto(decoder, u, &frames);
    if (frames.size() > 4096) frames.clear();
  }
  (void)codec::DecodeBbaUnits(*file, file->SeekUnit(file->units.empty() ? 0 : file->units.back().frame_number / 2));
}

inline std::string_view Text(const uint8_t* data, size_t size) { return {reinterpret_cast<const char*>(data), size}; }

inline void FuzzBvh(const uint8_t* data, size_t size) { (void)scene::ParseBvh(Text(data, size), "fuzz.bvh"); }

// .bap and .fap text, lenient and strict.
inline void FuzzBapText(const uint8_t* data, size_t size) {
  std::vector<std::string> warnings;
  for (bool strict : {false, true}) {
    codec::TextReadOptions o;
    o.strict = strict;
    (void)codec::ParseBapText(Text(data, size), "fuzz.bap", o, &warnings);
    (void)codec::ParseFapText(Text(data, size), "fuzz.fap", o, &warnings);
    warnings.clear();
  }
}

// glTF / GLB import (no external files).
inline void FuzzGltf(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  (void)scene::ParseGltf(bytes, "fuzz.gltf", "");
}

// Scene text (MPEG-4 BT / VRML97 Skin&Bones nodes).
inline void FuzzSbText(const uint8_t* data, size_t size) {
  (void)scene::ParseSBText(Text(data, size), "fuzz.bt");
  (void)scene::ParseSBXmt(Text(data, size), "fuzz.xmt");  // XMT-A, through the same reader
}

// .sbm compact model and the skeleton model chunk.
inline void FuzzSbm(const uint8_t* data, size_t size) {
  (void)scene::DecodeSbm(data, size);
  (void)scene::ParseSkeleton(data, size);
}

struct Target {
  const char* name;  // fuzz/<name>_fuzzer.cpp, fuzz/regression/<name>/
  void (*run)(const uint8_t*, size_t);
};

inline constexpr Target kTargets[] = {
    {"bba", FuzzBbaFile}, {"fba", FuzzFba}, {"bvh", FuzzBvh}, {"bap_text", FuzzBapText},
    {"gltf", FuzzGltf},   {"sb_text", FuzzSbText}, {"sbm", FuzzSbm},    {"mp4", FuzzMp4},
    {"rans", FuzzRansUnits},
};

}  // namespace bonestream::fuzz
