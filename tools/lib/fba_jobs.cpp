#include "fba_jobs.hpp"

#include "bba_stream_io.hpp"
#include "mp4_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/codec/fba_stream_encoder.hpp"
#include "bvh_stream_encode.hpp"
#include "bonestream/codec/mp4_demuxer.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bonestream/scene/hanim_body.hpp"
#include "tool_common.hpp"

namespace bonestream::tools {
namespace {

double Duration(const std::vector<codec::BapFrame>& frames, double fps) {
  if (frames.empty() || fps <= 0) return 0;
  return static_cast<double>(frames.back().number + 1) / fps;
}

// The name a .bap / .fap header carries: the output file's stem ("stdout" for -).
std::string Stem(const std::string& path) { return IsStdio(path) ? "stdout" : std::filesystem::path(path).stem().string(); }

codec::BapText ToText(const std::vector<codec::BapFrame>& frames, double fps, const std::string& name) {
  codec::BapText t;
  t.header.version = "3.1";
  t.header.name = name;
  t.header.fps = fps;
  t.frames = frames;
  return t;
}

Result<codec::BapText> ReadSource(const std::string& path, bool strict, std::vector<std::string>* warnings) {
  codec::BapText t;
  if (IsStdio(path)) {
    const std::string text{std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>()};
    BS_ASSIGN_OR_RETURN(t, codec::ParseBapText(text, "standard input", {.strict = strict}, warnings));
  } else {
    BS_ASSIGN_OR_RETURN(t, codec::ReadBapFile(path, {.strict = strict}, warnings));
  }
  if (t.frames.empty()) return MakeError(ErrorCode::kParse, path + ": no frame left to encode");
  return t;
}

}  // namespace

nlohmann::json FbaStatsJson(const FbaEncodeOptions& o, size_t frames, double fps, double duration_s, size_t bytes, double kbps,
                            const BapError& error, size_t dropped, const codec::FbaEncodeStats& s) {
  return {{"frames", frames},
          {"fps", fps},
          {"duration_s", duration_s},
          {"bytes", bytes},
          {"kbps", kbps},
          {"max_err", error.max_err},
          {"mean_err", error.mean_err},
          {"mse", error.mse},
          {"error_unit", "BAP units (1e-5 rad; 1e-3 model unit for BAPs 181-183)"},
          {"q", o.quant},
          {"bqp_table", o.standard_bqp ? "standard" : "active"},
          {"union_mask", o.union_mask},
          {"mode", o.dct ? "dct" : "predictive"},
          {"dct_segments", s.dct_segments},
          {"dropped_frames", static_cast<int>(dropped)},
          {"planes", s.planes},
          {"intra_frames", s.intra_frames},
          {"intra_mask_change", s.intra_mask_change},
          {"intra_forced_range", s.intra_forced_range},
          {"intra_rewind_guard", s.intra_rewind_guard},
          {"placeholder_frames", s.placeholder_frames},
          {"plane_start_codes", s.plane_start_codes},
          {"explicit_last_skip", s.explicit_last_skip},
          {"rewind_hazards_left", s.rewind_hazards_left},
          {"bits", s.bits}};
}

BapError CompareBaps(const std::vector<codec::BapFrame>& source, const std::vector<codec::BapFrame>& recon) {
  BapError e;
  size_t j = 0;
  double sum = 0, sum2 = 0;
  for (const codec::BapFrame& f : source) {
    while (j < recon.size() && recon[j].number < f.number) ++j;
    if (j >= recon.size() || recon[j].number != f.number) continue;
    for (int b = 1; b <= codec::kNumBaps; ++b) {
      if (!f.has(b)) continue;
      const double d = std::fabs(static_cast<double>(recon[j].at(b)) - f.at(b));
      e.max_err = std::max(e.max_err, d);
      sum += d;
      sum2 += d * d;
      ++e.values;
    }
  }
  if (e.values > 0) {
    e.mean_err = sum / static_cast<double>(e.values);
    e.mse = sum2 / static_cast<double>(e.values);
  }
  return e;
}

namespace {
// The codec's options of a tool's FBA encode (the whole-clip and the frame-by-frame path alike).
codec::FbaEncodeOptions CodecOptions(const FbaEncodeOptions& o) {
  codec::FbaEncodeOptions eo;
  eo.quant = o.quant;
  eo.intra_period = o.intra_period;
  eo.bqp = o.standard_bqp ? codec::BqpTable::kStandard : codec::BqpTable::kActive;
  eo.union_mask = o.union_mask;
  eo.dct = o.dct;
  return eo;
}
// An encoder error, named by its input; a range error says the way out (issue 10): coarser
// steps, or the BBA stream's escapes.
Error EncoderFailure(const std::string& name, const Error& e) {
  std::string msg = name + ": " + e.message;
  if (e.code == ErrorCode::kOutOfRange)
    msg += "; a larger --q (coarser steps) brings the value into range, or encode to .bba, whose escapes carry any value";
  return MakeError(e.code, msg);
}
}  // namespace

Result<FbaEncodeResult> EncodeBapToFba(const FbaEncodeOptions& o) {
  FbaEncodeResult r;
  BS_ASSIGN_OR_RETURN(r.source, ReadSource(o.input, o.strict, &r.warnings));
  const codec::FbaEncodeOptions eo = CodecOptions(o);
  // the frames move into the sequence and back (no copy of the clip)
  codec::BapSequence sequence{r.source.header.fps, std::move(r.source.frames)};
  auto enc = codec::FbaEncoder(eo).Encode(sequence);
  r.source.frames = std::move(sequence.frames);
  if (!enc.ok()) return EncoderFailure(o.input, enc.error());
  r.encoded = std::move(enc).value();
  r.error = CompareBaps(r.source.frames, r.encoded.recon);
  r.duration_s = Duration(r.source.frames, r.source.header.fps);
  const size_t bytes = r.encoded.bytes.size();
  r.kbps = r.duration_s > 0 ? static_cast<double>(bytes) * 8.0 / r.duration_s / 1000.0 : 0.0;
  r.stats = FbaStatsJson(o, r.source.frames.size(), r.source.header.fps, r.duration_s, bytes, r.kbps, r.error, r.warnings.size(),
                         r.encoded.stats);
  return r;
}

// The encoded stream as .fba, or as an MP4 FBA track (o.mp4).
Status WriteFbaOutput(const FbaEncodeOptions& o, const std::vector<uint8_t>& fba) {
  if (!o.mp4) return WriteOutput(o.outputs, o.output, fba);
  auto mp4 = FbaToMp4(fba, o.mp4_options);
  if (!mp4.ok()) return MakeError(mp4.error().code, o.output + ": " + mp4.error().message);
  return WriteOutput(o.outputs, o.output, *mp4);
}

namespace {
// The .bap source read frame by frame: a file, or standard input ("-").
struct BapSource {
  std::ifstream file;
  std::istream* in = nullptr;
  std::string name;
};
Status OpenBapSource(const std::string& path, BapSource* s) {
  if (IsStdio(path)) {
    s->in = &std::cin;
    s->name = "standard input";
    return Status::Ok();
  }
  s->file.open(path, std::ios::binary);
  if (!s->file) return MakeError(ErrorCode::kIo, path + ": cannot open: " + std::strerror(errno));
  s->in = &s->file;
  s->name = path;
  return Status::Ok();
}

// --union-mask: the OR of every frame's mask, from a first pass over the file.
Result<std::array<uint8_t, codec::kNumBaps>> UnionMask(const FbaEncodeOptions& o) {
  if (IsStdio(o.input)) {
    return MakeError(ErrorCode::kInvalidArgument, "--union-mask needs the mask of the whole clip before the first frame is coded: "
                                                  "give a .bap file (read twice), not standard input");
  }
  BapSource src;
  BS_RETURN_IF_ERROR(OpenBapSource(o.input, &src));
  codec::BapTextReader reader(src.in, src.name, {.strict = o.strict}, nullptr);
  BS_RETURN_IF_ERROR(reader.ReadHeader());
  std::array<uint8_t, codec::kNumBaps> all{};
  codec::BapFrame f;
  for (;;) {
    BS_ASSIGN_OR_RETURN(const bool more, reader.Next(&f));
    if (!more) break;
    for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<uint8_t>(all[k] | f.mask[k]);
  }
  return all;
}
}  // namespace

Result<FbaStreamEncodeResult> EncodeBapStreamToFba(const FbaEncodeOptions& o, std::vector<codec::BapFrame>* recon) {
  FbaStreamEncodeResult r;
  std::array<uint8_t, codec::kNumBaps> all{};
  if (o.union_mask) {
    BS_ASSIGN_OR_RETURN(all, UnionMask(o));
  }
  BapSource src;
  BS_RETURN_IF_ERROR(OpenBapSource(o.input, &src));
  codec::BapTextReader reader(src.in, src.name, {.strict = o.strict}, &r.warnings);
  BS_RETURN_IF_ERROR(reader.ReadHeader());
  const double fps = reader.header().fps;
  const codec::FbaEncodeOptions eo = CodecOptions(o);
  codec::FbaStreamEncoder encoder(eo);
  if (Status st = encoder.Start(fps, &all); !st.ok()) return EncoderFailure(src.name, st.error());
  codec::BapFrame f;
  size_t frames = 0;
  int last = -1;
  for (;;) {
    BS_ASSIGN_OR_RETURN(const bool more, reader.Next(&f));
    if (!more) break;
    if (Status st = encoder.PushFrame(f, &r.bytes, recon); !st.ok()) return EncoderFailure(src.name, st.error());
    ++frames;
    last = f.number;
  }
  if (src.in->bad()) return MakeError(ErrorCode::kIo, src.name + ": read failed");
  if (frames == 0) return MakeError(ErrorCode::kParse, src.name + ": no frame left to encode");
  if (Status st = encoder.Finish(&r.bytes, recon); !st.ok()) return EncoderFailure(src.name, st.error());
  const codec::FbaEncodeError& e = encoder.error();
  r.error.max_err = e.max_err;
  r.error.values = static_cast<long>(e.values);
  if (e.values > 0) {
    r.error.mean_err = e.sum_err / static_cast<double>(e.values);
    r.error.mse = e.sum_sq_err / static_cast<double>(e.values);
  }
  r.frames = frames;
  r.fps = fps;
  r.encoded_stats = encoder.stats();
  r.duration_s = fps > 0 ? static_cast<double>(last + 1) / fps : 0;
  r.kbps = r.duration_s > 0 ? static_cast<double>(r.bytes.size()) * 8.0 / r.duration_s / 1000.0 : 0.0;
  r.stats = FbaStatsJson(o, r.frames, fps, r.duration_s, r.bytes.size(), r.kbps, r.error, r.warnings.size(), r.encoded_stats);
  return r;
}

int RunBapToFba(const FbaEncodeOptions& o) {
  const char* tool = o.tool.c_str();
  std::vector<codec::BapFrame> recon;  // --recon only (the reconstruction of the whole clip)
  auto r = EncodeBapStreamToFba(o, o.recon.empty() ? nullptr : &recon);
  if (!r.ok()) return ReportError(tool, r.error());
  for (const std::string& w : r->warnings) Warn(tool, w);
  Status st = WriteFbaOutput(o, r->bytes);
  if (!st.ok()) return ReportError(tool, st.error());
  if (!o.recon.empty()) {
    st = WriteOutput(o.outputs, o.recon, codec::FormatBapText(ToText(recon, r->fps, Stem(o.recon))));
    if (!st.ok()) return ReportError(tool, st.error());
  }
  if (!o.stats.empty()) {
    st = WriteJson(o.stats, r->stats, o.outputs);
    if (!st.ok()) return ReportError(tool, st.error());
  }
  if (!Quiet()) std::fprintf(stderr, "%s: %zu frames -> %s: %zu bytes, %.2f kbit/s at %.4g fps, %d intra; max error %.0f, mean %.2f (BAP units)\n",
               tool, r->frames, o.output.c_str(), r->bytes.size(), r->kbps, r->fps, r->encoded_stats.intra_frames,
               r->error.max_err, r->error.mean_err);
  return kExitOk;
}

Result<FapEncodeResult> EncodeFapToFba(const FbaEncodeOptions& o) {
  FapEncodeResult r;
  auto text = codec::ReadFapFile(o.input, {.strict = o.strict}, &r.warnings);
  if (!text.ok()) return text.error();
  r.source = std::move(text).value();
  if (r.source.frames.empty()) return MakeError(ErrorCode::kInvalidArgument, o.input + ": no frames to encode");
  if (o.dct) return MakeError(ErrorCode::kInvalidArgument, o.input + ": FAP data is coded in predictive mode only (drop --mode dct)");
  codec::FbaEncodeOptions eo;
  eo.fap_quant = o.quant;
  eo.intra_period = o.intra_period;
  auto enc = codec::FbaEncoder(eo).Encode(codec::FapSequence{r.source.header.fps, r.source.frames});
  if (!enc.ok()) return MakeError(enc.error().code, o.input + ": " + enc.error().message);
  r.encoded = std::move(enc).value();
  double sum = 0;
  long values = 0;
  for (const codec::FapFrame& f : r.source.frames) {
    auto it = std::find_if(r.encoded.face_recon.begin(), r.encoded.face_recon.end(), [&](const codec::FapFrame& g) { return g.number == f.number; });
    if (it == r.encoded.face_recon.end()) continue;  // cannot happen: every source frame is a plane
    auto add = [&](double e) {
      r.max_err = std::max(r.max_err, e);
      sum += e;
      ++values;
    };
    for (size_t k = 2; k < f.mask.size(); ++k) {
      if (f.mask[k]) add(std::abs(static_cast<double>(f.value[k]) - it->value[k]));
    }
    if (f.mask[0]) add(std::abs(static_cast<double>(f.viseme[2]) - it->viseme[2]));
    if (f.mask[1]) {
      add(std::abs(static_cast<double>(f.expression[1]) - it->expression[1]));
      add(std::abs(static_cast<double>(f.expression[3]) - it->expression[3]));
    }
  }
  const double fps = r.source.header.fps;
  r.duration_s = fps > 0 ? (r.source.frames.back().number + 1) / fps : 0;
  const size_t bytes = r.encoded.bytes.size();
  r.kbps = r.duration_s > 0 ? static_cast<double>(bytes) * 8.0 / r.duration_s / 1000.0 : 0.0;
  const codec::FbaEncodeStats& s = r.encoded.stats;
  r.stats = {{"frames", r.source.frames.size()},
             {"fps", fps},
             {"duration_s", r.duration_s},
             {"bytes", bytes},
             {"kbps", r.kbps},
             {"max_err", r.max_err},
             {"mean_err", values > 0 ? sum / static_cast<double>(values) : 0.0},
             {"error_unit", "FAP units (FAPU-based, as in the .fap file)"},
             {"fap_quant", o.quant},
             {"mode", "predictive"},
             {"dropped_frames", static_cast<int>(r.warnings.size())},
             {"planes", s.planes},
             {"intra_frames", s.intra_frames},
             {"placeholder_frames", s.placeholder_frames},
             {"plane_start_codes", s.plane_start_codes},
             {"bits", s.bits}};
  return r;
}

int RunFapToFba(const FbaEncodeOptions& o) {
  const char* tool = o.tool.c_str();
  auto r = EncodeFapToFba(o);
  if (!r.ok()) return ReportError(tool, r.error());
  for (const std::string& w : r->warnings) Warn(tool, w);
  Status st = WriteFbaOutput(o, r->encoded.bytes);
  if (!st.ok()) return ReportError(tool, st.error());
  if (!o.recon.empty()) {
    codec::FapText recon{r->source.header, r->encoded.face_recon};
    recon.header.name = Stem(o.recon);
    st = WriteOutput(o.outputs, o.recon, codec::FormatFapText(recon));
    if (!st.ok()) return ReportError(tool, st.error());
  }
  if (!o.stats.empty()) {
    st = WriteJson(o.stats, r->stats, o.outputs);
    if (!st.ok()) return ReportError(tool, st.error());
  }
  std::fprintf(stderr, "%s: %zu frames -> %s: %zu bytes, %.2f kbit/s at %.4g fps, %d intra; max error %.0f (FAP units)\n", tool,
               r->source.frames.size(), o.output.c_str(), r->encoded.bytes.size(), r->kbps, r->source.header.fps,
               r->encoded.stats.intra_frames, r->max_err);
  return kExitOk;
}

namespace {
// The components of the BAPs one frame sets are animated (the BBA encoder's masks).
void MarkAnimatedFrame(const scene::HanimBody& body, const codec::BapFrame& f, scene::Skeleton* skeleton) {
  for (int n = 1; n <= codec::kNumStandardBaps; ++n) {
    const scene::BapSlot& s = body.slots[static_cast<size_t>(n)];
    if (f.has(n) && s.bone >= 0) {
      auto& m = skeleton->bones[static_cast<size_t>(s.bone)].animated;
      m = static_cast<codec::BoneMask>(m | (1u << s.component));
    }
  }
}
// Only the components of BAPs the frames set are animated.
void MarkAnimated(const scene::HanimBody& body, const std::vector<codec::BapFrame>& frames, scene::Skeleton* skeleton) {
  for (auto& b : skeleton->bones) b.animated = 0;
  for (const codec::BapFrame& f : frames) MarkAnimatedFrame(body, f, skeleton);
}
}  // namespace

Result<scene::DecodedClip> DecodeFbaToClip(const std::vector<uint8_t>& fba, const std::string& name) {
  auto d = codec::FbaDecoder().Decode(fba);
  if (!d.ok()) return MakeError(d.error().code, name + ": " + d.error().message);
  if ((d->object_mask & 2) == 0) return MakeError(ErrorCode::kInvalidArgument, name + ": the FBA stream carries only FAPs (face data), no body animation");
  const scene::HanimBody body = scene::MakeDefaultHanimBody();
  scene::DecodedClip clip;
  clip.skeleton = body.skeleton;
  clip.motion = scene::BapSequenceToMotion(body, codec::BapSequence{d->fps, d->frames});
  MarkAnimated(body, d->frames, &clip.skeleton);
  return clip;
}

Result<SkeletalClip> LoadBapClip(const std::string& path, bool strict, std::vector<std::string>* warnings) {
  BS_ASSIGN_OR_RETURN(codec::BapText t, ReadSource(path, strict, warnings));
  const scene::HanimBody body = scene::MakeDefaultHanimBody();
  SkeletalClip clip;
  clip.source = path;
  clip.skeleton = body.skeleton;
  clip.motion = scene::BapSequenceToMotion(body, t.ToSequence());
  MarkAnimated(body, t.frames, &clip.skeleton);
  clip.decimals = 5;  // 1e-5 rad
  if (warnings) clip.warnings = *warnings;
  return clip;
}

bool BapStreamEncodable(const FbaEncodeOptions& o, const BbaEncodeSettings& settings) {
  if (settings.keyframe_tolerance > 0 || settings.embed_model || !o.recon.empty()) return false;
  return !IsStdio(o.input) || (settings.live && settings.quant > 0);
}

Result<MotionPass> BapMotionPass(const std::string& path, bool strict) {
  const scene::HanimBody body = scene::MakeDefaultHanimBody();
  scene::Skeleton skeleton = body.skeleton;
  size_t frames = 0;  // motion frames (a .bap numbers its frames; a gap holds the pose)
  for (auto& b : skeleton.bones) b.animated = 0;
  if (IsStdio(path)) {
    // one pass only: every component a BAP drives is animated (the encoder drops what does not move)
    codec::BapFrame all;
    for (int n = 1; n <= codec::kNumStandardBaps; ++n) all.set(n, 0);
    MarkAnimatedFrame(body, all, &skeleton);
  } else {
    BapSource src;  // first pass: the BAPs the clip sets, and its length
    BS_RETURN_IF_ERROR(OpenBapSource(path, &src));
    codec::BapTextReader reader(src.in, src.name, {.strict = strict}, nullptr);
    BS_RETURN_IF_ERROR(reader.ReadHeader());
    codec::BapFrame f;
    for (;;) {
      BS_ASSIGN_OR_RETURN(const bool more, reader.Next(&f));
      if (!more) break;
      MarkAnimatedFrame(body, f, &skeleton);
      frames = static_cast<size_t>(f.number) + 1;
    }
    if (frames == 0) return MakeError(ErrorCode::kParse, path + ": no frame left to encode");
  }
  return MotionPass([=](const std::function<Status(const MotionStreamHead&)>& head,
                        const std::function<Status(size_t, const scene::Pose&)>& frame) -> Result<MotionPassEnd> {
    MotionPassEnd end;
    end.decimals = 5;  // 1e-5 rad
    BapSource src;
    BS_RETURN_IF_ERROR(OpenBapSource(path, &src));
    codec::BapTextReader reader(src.in, src.name, {.strict = strict}, &end.warnings);
    BS_RETURN_IF_ERROR(reader.ReadHeader());
    const double fps = reader.header().fps;
    const size_t declared = frames > 0 ? frames : static_cast<size_t>(std::max(reader.header().declared_frames, 1));
    BS_RETURN_IF_ERROR(head(MotionStreamHead{skeleton, fps > 0 ? 1.0 / fps : 1.0 / 25.0, declared}));
    scene::Pose pose = scene::RestPose(body.skeleton);  // scene::BapSequenceToMotion, frame by frame
    size_t next = 0;
    codec::BapFrame f;
    for (;;) {
      BS_ASSIGN_OR_RETURN(const bool more, reader.Next(&f));
      if (!more) break;
      for (; next < static_cast<size_t>(f.number); ++next) BS_RETURN_IF_ERROR(frame(next, pose));
      pose = scene::BapFrameToPose(body, f, pose);
      BS_RETURN_IF_ERROR(frame(next++, pose));
    }
    if (src.in->bad()) return MakeError(ErrorCode::kIo, src.name + ": read failed");
    if (next == 0) return MakeError(ErrorCode::kParse, src.name + ": no frame left to encode");
    return end;
  });
}

namespace {
Status WriteBbaStats(const FbaEncodeOptions& o, const BbaEncodeReport& report, int quant) {
  return WriteJson(o.stats, {{"frames", report.frames},
                             {"fps", report.fps},
                             {"duration_s", report.duration_s},
                             {"bytes", report.bytes},
                             {"kbps", report.kbps},
                             {"max_err", report.error.max_err},
                             {"mean_err", report.error.mean_err},
                             {"err_pct_height", report.error.err_pct_height},
                             {"mse", report.error.mse},
                             {"error_unit", "model units (joint positions, metres)"},
                             {"q", quant}},
                   o.outputs);
}
}  // namespace

int RunBapStreamToBba(const FbaEncodeOptions& o, const BbaEncodeSettings& settings, const codec::BbaMuxerOptions& mux) {
  const char* tool = o.tool.c_str();
  auto source = BapMotionPass(o.input, o.strict);
  if (!source.ok()) return ReportError(tool, source.error());
  BvhStreamEncodeJob job{.input = o.input, .output = o.output, .settings = settings, .mux = mux};
  job.source = *source;
  job.outputs = o.outputs;
  auto report = EncodeBvhStream(job);
  if (!report.ok()) return ReportError(tool, report.error());
  for (const std::string& w : report->warnings) Warn(tool, w);
  if (!o.stats.empty()) {
    if (Status st = WriteBbaStats(o, *report, settings.quant); !st.ok()) return ReportError(tool, st.error());
  }
  if (!Quiet()) std::fprintf(stderr, "%s: %zu frames -> %s: %zu bytes, %.2f kbit/s at %.4g fps; max joint error %.4g m, mean %.4g m\n", tool,
               report->frames, o.output.c_str(), report->bytes, report->kbps, report->fps, report->error.max_err,
               report->error.mean_err);
  return kExitOk;
}

int RunBapToBba(const FbaEncodeOptions& o, const BbaEncodeSettings& settings) {
  const char* tool = o.tool.c_str();
  std::vector<std::string> warnings;
  auto clip = LoadBapClip(o.input, o.strict, &warnings);
  if (!clip.ok()) return ReportError(tool, clip.error());
  for (const std::string& w : warnings) Warn(tool, w);
  auto report = EncodeClipToBba(*clip, settings);
  if (!report.ok()) return ReportError(tool, MakeError(report.error().code, o.input + ": " + report.error().message));
  Status st = WriteOutput(o.outputs, o.output, codec::SerializeBbaFile(report->file));
  if (!st.ok()) return ReportError(tool, st.error());
  if (!o.recon.empty()) {
    auto decoded = DecodeBbaToClip(report->file);
    if (!decoded.ok()) return ReportError(tool, decoded.error());
    const scene::HanimBody body = scene::MakeDefaultHanimBody();
    std::vector<codec::BapFrame> frames;
    for (size_t i = 0; i < decoded->motion.frames.size(); ++i) {
      frames.push_back(scene::PoseToBapFrame(body, decoded->motion.frames[i], static_cast<int>(i)));
    }
    st = WriteOutput(o.outputs, o.recon, codec::FormatBapText(ToText(frames, decoded->motion.fps(), Stem(o.recon))));
    if (!st.ok()) return ReportError(tool, st.error());
  }
  if (!o.stats.empty()) {
    st = WriteBbaStats(o, *report, settings.quant);
    if (!st.ok()) return ReportError(tool, st.error());
  }
  if (!Quiet()) std::fprintf(stderr, "%s: %zu frames -> %s: %zu bytes, %.2f kbit/s at %.4g fps; max joint error %.4g m, mean %.4g m\n", tool,
               report->frames, o.output.c_str(), report->bytes, report->kbps, report->fps, report->error.max_err,
               report->error.mean_err);
  return kExitOk;
}

nlohmann::json FbaFramesJson(const codec::FbaDecoded& d) {
  nlohmann::json frames = nlohmann::json::array();
  for (const codec::BapFrame& f : d.frames) {
    nlohmann::json baps = nlohmann::json::object();
    for (int b = 1; b <= codec::kNumBaps; ++b) {
      if (f.has(b)) baps[std::to_string(b)] = f.at(b);
    }
    frames.push_back({{"frame", f.number}, {"baps", baps}});
  }
  for (size_t i = 0; i < d.face_frames.size() && i < frames.size(); ++i) {
    const codec::FapFrame& f = d.face_frames[i];
    nlohmann::json faps = nlohmann::json::object();
    if (f.mask[0]) faps["1"] = f.viseme;
    if (f.mask[1]) faps["2"] = f.expression;
    for (size_t k = 2; k < f.mask.size(); ++k) {
      if (f.mask[k]) faps[std::to_string(k + 1)] = f.value[k];
    }
    frames[i]["faps"] = faps;
  }
  return {{"fps", d.fps}, {"unit", "1e-5 rad; 1e-3 model unit for BAPs 181-183"}, {"frames", frames}};
}

int RunFbaDecode(const FbaDecodeOptions& o) {
  const char* tool = o.tool.c_str();
  auto read = ReadInputBytes(o.input);  // "-": standard input
  if (!read.ok()) return ReportError(tool, read.error());
  uint32_t first_frame = 0;  // a DASH join at a later segment: its planes are numbered from there
  auto bytes = FbaBytesOf(std::move(*read), o.input, &first_frame);  // an MP4 FBA track: its fba_object
  if (!bytes.ok()) return ReportError(tool, bytes.error());
  codec::FbaDecodeOptions dopt;
  dopt.bqp = o.standard_bqp ? codec::BqpTable::kStandard : codec::BqpTable::kActive;
  auto d = codec::FbaDecoder(dopt).Decode(*bytes);
  if (!d.ok()) return ReportError(tool, MakeError(d.error().code, o.input + ": " + d.error().message));
  const int shift = static_cast<int>(first_frame);
  for (auto& f : d->frames) f.number += shift;
  for (auto& f : d->face_frames) f.number += shift;
  for (auto& p : d->plane_info) p.number += shift;
  if (o.from_frame > 0) {
    const int last = d->frames.empty() ? 0 : d->frames.back().number;
    if (static_cast<int64_t>(o.from_frame) > last) {
      return ReportError(tool, MakeError(ErrorCode::kInvalidArgument, "--from-frame " + std::to_string(o.from_frame) + ": " + o.input +
                                                                          " has frames 0.." + std::to_string(last)));
    }
    int start = 0;  // the last intra frame at or before from_frame
    for (const auto& p : d->plane_info) {
      if (p.intra && p.number <= static_cast<int>(o.from_frame)) start = p.number;
    }
    std::erase_if(d->frames, [&](const codec::BapFrame& f) { return f.number < start; });
    std::erase_if(d->face_frames, [&](const codec::FapFrame& f) { return f.number < start; });
  }
  const std::string ext = o.format.empty() ? Extension(o.output) : o.format;
  Status st;
  const bool has_faps = (d->object_mask & 1) != 0, has_baps = (d->object_mask & 2) != 0;
  if (ext == "fap" && !has_faps) {
    return ReportError(tool, MakeError(ErrorCode::kInvalidArgument, o.input + ": the stream carries no FAPs (face data); decode it to .bap, .bvh or .json"));
  }
  if ((ext == "bap" || ext == "bvh") && !has_baps && has_faps) {
    return ReportError(tool, MakeError(ErrorCode::kInvalidArgument, o.input + ": the stream carries only FAPs (face data); decode it to .fap or .json"));
  }
  if (ext == "fap") {
    codec::FapText text;
    text.header.version = "2.1";
    text.header.name = Stem(o.output);
    text.header.fps = d->fps;
    text.frames = d->face_frames;
    st = WriteOutput(o.outputs, o.output, codec::FormatFapText(text));
  } else if (ext == "bap") {
    st = WriteOutput(o.outputs, o.output, codec::FormatBapText(ToText(d->frames, d->fps, Stem(o.output))));
  } else if (ext == "json") {
    st = WriteOutput(o.outputs, o.output, FbaFramesJson(*d).dump() + "\n");
  } else if (ext == "bvh") {
    const scene::HanimBody body = scene::MakeDefaultHanimBody();
    const scene::Motion m = scene::BapSequenceToMotion(body, codec::BapSequence{d->fps, d->frames});
    st = WriteOutput(o.outputs, o.output, scene::FormatBvh(body.skeleton, m, o.decimals));
  } else {
    return ReportError(tool, MakeError(ErrorCode::kInvalidArgument, o.output + ": the output of an .fba stream must be .bap, .bvh or .json"));
  }
  if (!st.ok()) return ReportError(tool, st.error());
  const double duration = Duration(d->frames, d->fps);
  if (!o.stats.empty()) {
    st = WriteJson(o.stats, {{"frames", d->frames.size()},
                             {"fps", d->fps},
                             {"duration_s", duration},
                             {"bytes", bytes->size()},
                             {"kbps", duration > 0 ? static_cast<double>(bytes->size()) * 8.0 / duration / 1000.0 : 0.0},
                             {"intra_frames", d->intra_frames}},
                   o.outputs);
    if (!st.ok()) return ReportError(tool, st.error());
  }
  if (!Quiet()) std::fprintf(stderr, "%s: %s -> %s: %zu frames at %.4g fps\n", tool, o.input.c_str(), o.output.c_str(), d->frames.size(), d->fps);
  return kExitOk;
}

Result<nlohmann::json> DescribeFba(const std::string& path) {
  BS_ASSIGN_OR_RETURN(std::vector<uint8_t> read, ReadFileBytes(path));
  const bool mp4 = codec::LooksLikeMp4(read.data(), read.size());
  BS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, FbaBytesOf(std::move(read), path));
  auto d = codec::FbaDecoder().Decode(bytes);
  if (!d.ok()) return MakeError(d.error().code, path + ": " + d.error().message);
  nlohmann::json planes = nlohmann::json::array();
  uint64_t intra_bits = 0;
  int start_codes = 0;
  std::vector<int> baps_used(codec::kNumBaps + 1, 0);
  for (const auto& p : d->plane_info) {
    planes.push_back({{"frame", p.number}, {"intra", p.intra}, {"bits", p.bits}, {"baps", p.baps}, {"skip", p.skip},
                      {"start_code", p.start_code}});
    if (p.intra) intra_bits += p.bits;
    start_codes += p.start_code ? 1 : 0;
  }
  for (const auto& f : d->frames) {
    for (int b = 1; b <= codec::kNumBaps; ++b) baps_used[static_cast<size_t>(b)] |= f.has(b) ? 1 : 0;
  }
  nlohmann::json used = nlohmann::json::array();
  for (int b = 1; b <= codec::kNumBaps; ++b) {
    if (baps_used[static_cast<size_t>(b)]) used.push_back({{"bap", b}, {"name", std::string(codec::Bap(b).name)}});
  }
  nlohmann::json faps_used = nlohmann::json::array();
  for (int k = 0; k < codec::kNumFaps; ++k) {
    for (const auto& f : d->face_frames) {
      if (f.mask[static_cast<size_t>(k)]) {
        faps_used.push_back(k + 1);
        break;
      }
    }
  }
  for (size_t i = 0; i < planes.size(); ++i) planes[i]["faps"] = d->plane_info[i].faps;
  const double duration = Duration(d->frames, d->fps);
  const char* format = d->object_mask == 1 ? "MPEG-4 FBA (FAP)" : d->object_mask == 3 ? "MPEG-4 FBA (FAP+BAP)" : "MPEG-4 FBA (BAP)";
  return nlohmann::json{{"file", path},
                        {"container", mp4 ? "mp4" : "fba"},
                        {"format", format},
                        {"fap_quant", d->fap_quant},
                        {"faps", faps_used},
                        {"bytes", bytes.size()},
                        {"fps", d->fps},
                        {"q", d->quant},
                        {"frames", d->frames.size()},
                        {"duration_s", duration},
                        {"kbps", duration > 0 ? static_cast<double>(bytes.size()) * 8.0 / duration / 1000.0 : 0.0},
                        {"intra_frames", d->intra_frames},
                        {"coding", d->coding_type == 1 ? "dct" : "predictive"},
                        {"dct_segments", d->dct_segments},
                        {"intra_bits", intra_bits},
                        {"plane_start_codes", start_codes},
                        {"baps", used},
                        {"planes", planes}};
}

int RunFbaInfo(const FbaInfoOptions& o) {
  const char* tool = o.tool.c_str();
  auto doc = DescribeFba(o.input);
  if (!doc.ok()) return ReportError(tool, doc.error());
  const nlohmann::json& j = *doc;
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return kExitOk;
  }
  std::printf("%s: %zu bytes, %s\n", o.input.c_str(), j["bytes"].get<size_t>(), j["format"].get<std::string>().c_str());
  std::printf("  bap_quant %d, %.6g fps, %zu frames (%.3f s), %d intra (%llu bits), %.2f kbit/s\n", j["q"].get<int>(),
              j["fps"].get<double>(), j["frames"].get<size_t>(), j["duration_s"].get<double>(), j["intra_frames"].get<int>(),
              static_cast<unsigned long long>(j["intra_bits"].get<uint64_t>()), j["kbps"].get<double>());
  if (j["coding"] == "dct") std::printf("  DCT mode (coding_type 1): %d segments\n", j["dct_segments"].get<int>());
  std::string names;
  for (const auto& b : j["baps"]) names += " " + std::to_string(b["bap"].get<int>());
  std::printf("  %zu BAPs used:%s\n", j["baps"].size(), names.c_str());
  if (!j["faps"].empty()) {
    std::string faps;
    for (const auto& f : j["faps"]) faps += " " + std::to_string(f.get<int>());
    std::printf("  fap_quant %d, %zu FAPs used:%s\n", j["fap_quant"].get<int>(), j["faps"].size(), faps.c_str());
  }
  if (o.frames) {
    for (const auto& p : j["planes"]) {
      std::printf("  frame %6d %s %3d BAPs %6llu bits%s%s\n", p["frame"].get<int>(), p["intra"].get<bool>() ? "I" : "P",
                  p["baps"].get<int>(), static_cast<unsigned long long>(p["bits"].get<uint64_t>()),
                  p["skip"].get<int>() ? (" skip " + std::to_string(p["skip"].get<int>())).c_str() : "",
                  p["start_code"].get<bool>() ? " (start code)" : "");
    }
  }
  return kExitOk;
}

}  // namespace bonestream::tools
