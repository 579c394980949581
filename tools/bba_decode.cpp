// bba_decode: a .bba (or .fba, or an MP4 BBA track) stream -> motion (BVH, JSON, .bap).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "bba_stream_io.hpp"
#include "motion_sink.hpp"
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

// The first byte of standard input, left unread (EOF: -1).
int PeekStdinByte() {
  const int c = std::getc(stdin);
  if (c != EOF) std::ungetc(c, stdin);
  return c;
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
  app.add_option("input", input, "stream: .bba, .mp4 (BBA or FBA track; also a DASH init segment + media segments concatenated) or .fba; "
                                "- = standard input (.bba or .fba, told apart by the first byte)")->required();
  app.add_option("-o,--output", output, "output: .bvh or .json (.bap or .fap for .fba input); - = standard output")->required();
  app.add_option("--format", format, "output format when the output name has no extension (or is -): bvh or json (.fba input: also bap, fap)")
      ->check(CLI::IsMember({"bvh", "json", "bap", "fap"}));
  auto* strict_opt = app.add_flag("--strict", strict, ".bba: stop at the first damaged unit (default: decode every intact unit, conceal the rest, exit 4)");
  app.add_option("--from-frame", from_frame, "start at the last intra frame at or before this frame (.bba files: a seek through the index)");
  auto* precision_opt = app.add_option("--precision,--decimals", decimals,
                                       "decimals of BVH values (-1: from the quantization step, exact to half a step)")
                            ->check(CLI::Range(-1, 12));
  app.add_option("--stats", stats_path, "write statistics as JSON");
  // FBA-HOOK: options of the .fba path
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;

  // standard input: a .bba starts with its magic (0x89 'B' 'B' 'A'), an .fba with a start code (0x00 0x00 0x01)
  const std::string in_ext = IsStdio(input) ? (PeekStdinByte() == codec::kBbaMagic[0] ? "bba" : "fba") : Extension(input);
  const bool fba_mp4 = !IsStdio(input) && IsMp4Name(input) && IsFbaMp4File(input);  // an MP4 FBA track: the .fba path
  const std::string out_ext = !format.empty() && (IsStdio(output) || Extension(output).empty()) ? format : Extension(output);
  OptionRules rules(kTool);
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
  if (in_ext == "fba" || fba_mp4) {
    const int rc = RunFbaDecode({.tool = kTool, .input = input, .output = output, .format = out_ext, .stats = stats_path,
                                 .decimals = decimals >= 0 ? decimals : BvhDecimalsForFba(), .from_frame = from_frame, .outputs = &plan});
    return rc == kExitOk ? plan.Commit(kTool) : rc;
  }
  if (out_ext != "bvh" && out_ext != "json") {  // (.bap and .fap are FBA outputs)
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": the output must be .bvh or .json"));
  }
  // frames written as they are decoded (motion_sink.hpp)
  const std::unique_ptr<MotionSink> sink = MakeMotionSink(out_ext, &plan, output);
  const StreamDecodeOptions options{.strict = strict, .from_frame = from_frame, .sink = sink.get(), .bvh_decimals = decimals};
  auto decode = [&]() -> Result<StreamDecodeReport> {
    if (IsMp4Name(input)) return DecodeMp4File(input, options);
    std::FILE* in = IsStdio(input) ? stdin : std::fopen(input.c_str(), "rb");
    if (!in) return MakeError(ErrorCode::kIo, input + ": cannot open: " + std::strerror(errno));
    auto r = DecodeBbaStream(in, IsStdio(input) ? "standard input" : input, options);
    if (in != stdin) std::fclose(in);
    return r;
  };
  auto decoded = decode();
  if (!decoded.ok()) return ReportError(kTool, decoded.error());
  if (from_frame > decoded->last_frame)
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, "--from-frame " + std::to_string(from_frame) + ": " + input +
                                                                         " has frames 0.." + std::to_string(decoded->last_frame)));
  for (const auto& m : decoded->messages) Warn(kTool, input + ": " + m);
  Status st = sink->End();
  if (!st.ok()) return ReportError(kTool, st.error());
  const size_t frames = sink->frames();
  const double fps = sink->frame_time() > 0 ? 1.0 / sink->frame_time() : 0.0;
  const double duration = static_cast<double>(frames) * sink->frame_time();
  const auto bytes = decoded->bytes;
  if (!stats_path.empty()) {
    st = WriteJson(stats_path, {{"frames", frames},
                                {"fps", fps},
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
                 frames, fps);
  if (decoded->recovered) {
    std::fprintf(stderr, "%s: %s: recovered from damaged input (%llu frames concealed; exit code %d)\n", kTool, input.c_str(),
                 static_cast<unsigned long long>(decoded->concealed_frames), kExitRecovered);
    return kExitRecovered;
  }
  return kExitOk;
}
