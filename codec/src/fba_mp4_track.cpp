// FBA stream <-> MP4 samples (fba_mp4_track.hpp; SPEC-FBA.md §10).
#include "bonestream/codec/fba_mp4_track.hpp"

#include <algorithm>

#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/fba_stream_decoder.hpp"

namespace bonestream::codec {
namespace {

struct Plane {
  uint64_t body = 0, end = 0;  // bit range of the plane (after its start code, if any)
  BapFrame frame;
  FapFrame face;
  bool intra = false;
};

// next_start_code() (SPEC-FBA §1.2) to the byte boundary.
void Stuff(BitWriter& w) {
  const int k = w.bits_to_boundary();
  if (k == 8) {
    w.WriteBits(0x7F, 8);
  } else {
    w.WriteBits(0, 1);
    if (k > 1) w.WriteBits((1u << (k - 1)) - 1, k - 1);
  }
}

Status CopyBits(const uint8_t* data, size_t size, uint64_t from, uint64_t to, BitWriter& w) {
  BitReader r(data, size);
  BS_RETURN_IF_ERROR(r.Skip(from));
  for (uint64_t left = to - from; left > 0;) {
    const int n = static_cast<int>(std::min<uint64_t>(left, 32));
    BS_ASSIGN_OR_RETURN(uint32_t v, r.ReadBits(n));
    w.WriteBits(v, n);
    left -= static_cast<uint64_t>(n);
  }
  return Status::Ok();
}

Result<std::vector<Plane>> DecodePlanes(const uint8_t* data, size_t size, const FbaDecodeOptions& options, double* fps) {
  FbaStreamDecoder dec(options);
  BS_RETURN_IF_ERROR(dec.Send(data, size));
  dec.Flush();
  std::vector<Plane> planes;
  while (true) {
    const uint64_t region = std::max<uint64_t>(dec.bit_position(), 32);
    Plane p;
    FbaPlaneInfo info;
    BS_ASSIGN_OR_RETURN(FbaReceive r, dec.Receive(&p.frame, &p.face, &info));
    if (r != FbaReceive::kFrame) break;
    p.body = !info.start_code ? region : (region % 8 == 0 ? region + 8 : (region + 7) / 8 * 8) + 32;
    p.end = dec.bit_position();
    p.intra = info.intra;
    planes.push_back(std::move(p));
  }
  *fps = dec.fps();
  return planes;
}

}  // namespace

bool IsFbaDecoderSpecificInfo(const std::vector<uint8_t>& dsi) {
  return dsi.size() >= 4 && dsi[0] == 0 && dsi[1] == 0 && dsi[2] == 1 && (dsi[3] == 0xBA || dsi[3] == 0x01);
}

std::vector<uint8_t> JoinFbaSamples(const std::vector<uint8_t>& dsi, const std::vector<std::vector<uint8_t>>& samples) {
  std::vector<uint8_t> out = dsi;
  for (const auto& s : samples) out.insert(out.end(), s.begin(), s.end());
  out.insert(out.end(), std::begin(kFbaEndCodeBytes), std::end(kFbaEndCodeBytes));
  return out;
}

namespace {
// The rate an intra plane sample sets; 0 when it sets none (no is_frame_rate, or 0 + 0/16).
Result<double> SampleRate(const uint8_t* data, size_t size) {
  BitReader r(data, size);
  auto code = r.ReadBits(32);
  if (!code.ok() || (*code != kFbaPlaneStartCode && *code != kFbaPlaneStartCodeOld)) {
    return MakeError(ErrorCode::kCorrupt, "the FBA sample does not start with a plane start code (0x000001BB)");
  }
  auto head = r.ReadBits(4);  // is_intra, fba_object_mask, is_frame_rate
  if (!head.ok() || (*head & 0x8) == 0) return MakeError(ErrorCode::kCorrupt, "the first FBA sample is not an intra plane");
  if ((*head & 0x1) == 0) return 0.0;
  auto rate = r.ReadBits(13);  // frame_rate 8, seconds 4, frequency_offset 1
  if (!rate.ok()) return MakeError(ErrorCode::kTruncated, "the first FBA sample ends inside its frame rate");
  double fps = static_cast<double>(*rate >> 5) + static_cast<double>((*rate >> 1) & 15) / 16.0;
  if (*rate & 1) fps *= 1000.0 / 1001.0;
  return fps;
}
}  // namespace

Result<double> FbaSampleFrameRate(const uint8_t* data, size_t size) {
  BS_ASSIGN_OR_RETURN(const double fps, SampleRate(data, size));
  return fps > 0 ? fps : kFbaDefaultFrameRate;
}

Result<FbaMp4Track> SplitFbaForMp4(const uint8_t* data, size_t size, const FbaDecodeOptions& options) {
  double last_fps = 0;
  BS_ASSIGN_OR_RETURN(const std::vector<Plane> planes, DecodePlanes(data, size, options, &last_fps));
  if (planes.empty()) return MakeError(ErrorCode::kCorrupt, "the FBA stream has no planes");
  FbaMp4Track out;
  out.track.kind = Mp4StreamKind::kFba;
  out.track.first_frame = static_cast<uint32_t>(planes.front().frame.number);
  out.track.decoder_specific_info.assign(std::begin(kFbaDsiBytes), std::end(kFbaDsiBytes));
  std::vector<std::vector<uint8_t>> bytes;
  for (size_t i = 0; i < planes.size(); ++i) {
    const Plane& p = planes[i];
    BitWriter w;
    w.WriteBits(kFbaPlaneStartCode, 32);
    BS_RETURN_IF_ERROR(CopyBits(data, size, p.body, p.end, w));
    Stuff(w);
    Mp4Sample s;
    s.frame_number = static_cast<uint32_t>(p.frame.number);
    s.sync = p.intra;
    const int next = i + 1 < planes.size() ? planes[i + 1].frame.number : p.frame.number + 1;
    if (next <= p.frame.number) return MakeError(ErrorCode::kCorrupt, "FBA plane " + std::to_string(i) + ": frame numbers do not increase");
    s.duration_frames = static_cast<uint32_t>(next - p.frame.number);
    s.bytes = w.TakeBytes();
    bytes.push_back(s.bytes);
    out.samples.push_back(std::move(s));
  }
  if (!out.samples.front().sync) return MakeError(ErrorCode::kCorrupt, "the first FBA plane is not an intra plane");
  // One rate for the track (the first plane's; a reader takes it from there too).
  BS_ASSIGN_OR_RETURN(out.track.frame_rate, FbaSampleFrameRate(out.samples.front().bytes.data(), out.samples.front().bytes.size()));
  for (const Mp4Sample& s : out.samples) {
    if (!s.sync) continue;
    BS_ASSIGN_OR_RETURN(const double r, SampleRate(s.bytes.data(), s.bytes.size()));
    if (r > 0 && r != out.track.frame_rate) {
      return MakeError(ErrorCode::kUnsupported, "the FBA frame rate changes at frame " + std::to_string(s.frame_number) + " (" +
                                                    std::to_string(out.track.frame_rate) + " -> " + std::to_string(r) + " fps); an MP4 track has one");
    }
  }
  // The check: the joined stream decodes to the same frames.
  const std::vector<uint8_t> joined = JoinFbaSamples(out.track.decoder_specific_info, bytes);
  double fps2 = 0;
  auto again = DecodePlanes(joined.data(), joined.size(), options, &fps2);
  if (!again.ok()) return MakeError(ErrorCode::kUnsupported, "the FBA stream does not decode once cut into byte-aligned planes: " + again.error().message);
  if (again->size() != planes.size()) {
    return MakeError(ErrorCode::kUnsupported, "the FBA stream cut into byte-aligned planes decodes to " + std::to_string(again->size()) + " planes, not " +
                                                  std::to_string(planes.size()));
  }
  for (size_t i = 0; i < planes.size(); ++i) {
    const Plane& a = planes[i];
    const Plane& b = (*again)[i];
    if (!(a.frame == b.frame) || !(a.face == b.face) || a.intra != b.intra) {
      return MakeError(ErrorCode::kUnsupported, "FBA plane " + std::to_string(i) + " (frame " + std::to_string(a.frame.number) +
                                                    ") does not decode the same behind a plane start code");
    }
  }
  return out;
}

}  // namespace bonestream::codec
