#include "bonestream/codec/mp4_track.hpp"

#include <cmath>

namespace bonestream::codec {

Result<Mp4Timing> Mp4TimingFor(double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps) || fps > 100000.0) {
    return MakeError(ErrorCode::kInvalidArgument, "MP4: frame rate " + std::to_string(fps) + " is not in (0, 100000]");
  }
  auto exact = [&](uint32_t d) -> bool {
    const double t = fps * d;
    return t <= 4e9 && std::fabs(t - std::round(t)) <= 1e-9 * t && std::round(t) >= 1.0;
  };
  if (exact(1)) return Mp4Timing{static_cast<uint32_t>(std::round(fps)), 1};
  if (exact(1001)) return Mp4Timing{static_cast<uint32_t>(std::round(fps * 1001)), 1001};
  for (uint32_t d = 2; d <= 1000; ++d) {
    if (exact(d)) return Mp4Timing{static_cast<uint32_t>(std::round(fps * d)), d};
  }
  return Mp4Timing{static_cast<uint32_t>(std::max(1.0, std::round(fps * 1000))), 1000};
}

const char* Mp4ModelContentType(BbaModelType type) {
  switch (type) {
    case BbaModelType::kSkeleton: return "application/x-bonestream-skeleton";
    case BbaModelType::kSbm: return "application/x-bonestream-sbm";
    case BbaModelType::kNone: break;
  }
  return "application/octet-stream";
}

Result<Mp4TrackInfo> BbaTrackInfo(const BbaFile& file) {
  BS_RETURN_IF_ERROR(file.header.Validate());
  Mp4TrackInfo t;
  t.kind = Mp4StreamKind::kBba;
  t.frame_rate = file.header.frame_rate;
  t.first_frame = file.units.empty() ? 0 : file.units.front().frame_number;
  t.decoder_specific_info.push_back(kAfxObjectCodeBba);
  const std::vector<uint8_t> header = SerializeBbaHeader(file.header);
  t.decoder_specific_info.insert(t.decoder_specific_info.end(), header.begin(), header.end());
  t.model_type = file.model.type;
  t.model = file.model.bytes;
  return t;
}

std::vector<Mp4Sample> BbaSamples(const BbaFile& file, uint32_t end_frame) {
  std::vector<Mp4Sample> samples;
  samples.reserve(file.units.size());
  for (size_t i = 0; i < file.units.size(); ++i) {
    const BbaAccessUnit& u = file.units[i];
    Mp4Sample s;
    s.frame_number = u.frame_number;
    s.sync = u.intra;
    s.bytes = u.bytes;
    const uint32_t next = i + 1 < file.units.size() ? file.units[i + 1].frame_number : std::max(end_frame, u.frame_number + 1);
    s.duration_frames = next > u.frame_number ? next - u.frame_number : 0;
    samples.push_back(std::move(s));
  }
  return samples;
}

}  // namespace bonestream::codec
