// bba_decode: a .bba (or .fba, or an MP4 BBA track) stream -> motion (BVH, JSON, .bap).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "bba_stream_io.hpp"
#include "bvh_precision.hpp"
#include "command_line.hpp"
#include "option_rules.hpp"
#include "mp4_io.hpp"
#include "output_plan.hpp"
#include "fba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/bvh.hpp"
#include "tool_common.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "bba_decode";

nlohmann::json MotionJson(const DecodedClip& clip) {
  nlohmann::json bones = nlohmann::json::array();
  for (const auto& b : clip.skeleton.bones) bones.push_back({{"id", b.id}, {"name", b.name}, {"parent", b.parent}});
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& pose : clip.motion.frames) {
    nlohmann::json f = nlohmann::json::array();
    for (const auto& v : pose) f.push_back(v);
    frames.push_back(std::move(f));
  }
  return {{"fps", clip.motion.fps()}, {"bones", bones}, {"components", "tx ty tz ra rb rc sx sy sz sox soy soz soa cx cy cz"}, {"frames", frames}};
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Decode a bone-based animation stream (.bba) or an MPEG-4 FBA stream (.fba) into motion."};
  std::string input, output, stats_path, format;
  uint32_t from_frame = 0;
  int decimals = -1;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, true,
                   "  bba_decode walk.bba -o walk.bvh\n"
                   "  bba_decode walk.bba -o walk.json --from-frame 300\n"
                   "  bba_decode dance.fba -o dance.bap --stats dance.json\n"
                   "  bba_decode walk.mp4 -o walk.bvh                 # the BBA track of an MP4 (progressive or fragmented)\n"
                   "  cat walk.bba | bba_decode - -o - --format bvh > walk.bvh");
  bool strict = false;
  app.add_option("input", input, "stream: .bba, .mp4 (BBA track; also a DASH init segment + media segments concatenated) or .fba; - = standard input (.bba)")->required();
  app.add_option("-o,--output", output, "output: .bvh or .json (.bap or .fap for .fba input); - = standard output")->required();
  app.add_option("--format", format, "output format when the output name has no extension (or is -): bvh or json")
      ->check(CLI::IsMember({"bvh", "json"}));
  auto* strict_opt = app.add_flag("--strict", strict, ".bba: stop at the first damaged unit (default: decode every intact unit, conceal the rest, exit 4)");
  auto* from_opt = app.add_option("--from-frame", from_frame, "start decoding at the last intra frame at or before this frame (seek; .bba)");
  auto* precision_opt = app.add_option("--precision,--decimals", decimals,
                                       "decimals of BVH values (-1: from the quantization step, exact to half a step)")
                            ->check(CLI::Range(-1, 12));
  app.add_option("--stats", stats_path, "write statistics as JSON");
  // FBA-HOOK: options of the .fba path
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;

  const std::string in_ext = IsStdio(input) ? "bba" : Extension(input);
  const std::string out_ext = !format.empty() && (IsStdio(output) || Extension(output).empty()) ? format : Extension(output);
  OptionRules rules(kTool);
  rules.OnlyWith(from_opt, in_ext != "fba", ".fba streams are decoded from their first frame (no seek yet)");
  rules.OnlyWith(strict_opt, in_ext != "fba", "an .fba stream has no units to conceal: any damage already stops it");
  rules.OnlyWith(strict_opt, !IsMp4Name(input), "an MP4 file is read strictly (any damaged box is an error)");
  rules.OnlyWith(precision_opt, out_ext == "bvh", "it sets the decimals of a .bvh output; the output is ." + out_ext);
  if (!rules.ok()) return rules.exit_code();
  OutputPlan plan(kTool);
  plan.set_no_overwrite(common.no_overwrite);
  plan.AddInput(input);
  plan.AddOutput(output, "-o");
  plan.AddOutput(stats_path, "--stats");
  if (Status st = plan.Check(); !st.ok()) return ReportError(kTool, st.error());
  // FBA-HOOK: .fba input dispatch
  if (in_ext == "fba") {
    const int rc = RunFbaDecode({.tool = kTool, .input = input, .output = output, .stats = stats_path,
                                 .decimals = decimals >= 0 ? decimals : BvhDecimalsForFba(), .outputs = &plan});
    return rc == kExitOk ? plan.Commit(kTool) : rc;
  }
  if (out_ext != "bvh" && out_ext != "json") {
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": the output must be .bvh or .json"));
  }
  auto decode = [&]() -> Result<StreamDecodeReport> {
    if (IsMp4Name(input)) return DecodeMp4File(input, from_frame);
    std::FILE* in = IsStdio(input) ? stdin : std::fopen(input.c_str(), "rb");
    if (!in) return MakeError(ErrorCode::kIo, input + ": cannot open: " + std::strerror(errno));
    auto r = DecodeBbaStream(in, IsStdio(input) ? "standard input" : input, {.strict = strict, .from_frame = from_frame});
    if (in != stdin) std::fclose(in);
    return r;
  };
  auto decoded = decode();
  if (!decoded.ok()) return ReportError(kTool, decoded.error());
  if (from_frame > decoded->last_frame)
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, "--from-frame " + std::to_string(from_frame) + ": " + input +
                                                                         " has frames 0.." + std::to_string(decoded->last_frame)));
  if (decimals < 0) decimals = BvhDecimalsForHeader(decoded->header);
  const DecodedClip* clip = &decoded->clip;
  for (const auto& m : decoded->messages) Warn(kTool, input + ": " + m);
  Status st = out_ext == "bvh" ? plan.Write(output, scene::FormatBvh(clip->skeleton, clip->motion, decimals))
                               : plan.Write(output, MotionJson(*clip).dump() + "\n");
  if (!st.ok()) return ReportError(kTool, st.error());
  const double duration = static_cast<double>(clip->motion.frames.size()) * clip->motion.frame_time;
  const auto bytes = decoded->bytes;
  if (!stats_path.empty()) {
    st = WriteJson(stats_path, {{"frames", clip->motion.frames.size()},
                                {"fps", clip->motion.fps()},
                                {"duration_s", duration},
                                {"bytes", bytes},
                                {"concealed_frames", decoded->concealed_frames},
                                {"recovered", decoded->recovered},
                                {"kbps", duration > 0 ? static_cast<double>(bytes) * 8.0 / duration / 1000.0 : 0.0}},
                   &plan);
    if (!st.ok()) return ReportError(kTool, st.error());
  }
  if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
  if (!Quiet())
    std::fprintf(stderr, "%s: %s -> %s: %zu frames at %.4g fps\n", kTool, input.c_str(), output.c_str(),
                 clip->motion.frames.size(), clip->motion.fps());
  if (decoded->recovered) {
    std::fprintf(stderr, "%s: %s: recovered from damaged input (%llu frames concealed; exit code %d)\n", kTool, input.c_str(),
                 static_cast<unsigned long long>(decoded->concealed_frames), kExitRecovered);
    return kExitRecovered;
  }
  return kExitOk;
}
