// bba_decode: a .bba (or .fba) stream -> motion (BVH, JSON, .bap).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "bba_stream_io.hpp"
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
  int decimals = 6;
  bool strict = false;
  app.add_option("input", input, "stream: .bba or .fba; - = standard input (.bba)")->required();
  app.add_option("-o,--output", output, "output: .bvh or .json (.bap or .fap for .fba input); - = standard output")->required();
  app.add_option("--format", format, "output format when the output name has no extension (or is -): bvh or json")
      ->check(CLI::IsMember({"bvh", "json"}));
  app.add_flag("--strict", strict, ".bba: stop at the first damaged unit (default: decode every intact unit, conceal the rest, exit 4)");
  app.add_option("--from-frame", from_frame, "start decoding at the last intra frame at or before this frame (seek)");
  app.add_option("--decimals", decimals, "decimals of BVH values")->check(CLI::Range(0, 12));
  app.add_option("--stats", stats_path, "write statistics as JSON");
  // FBA-HOOK: options of the .fba path
  CLI11_PARSE(app, argc, argv);

  const std::string in_ext = Extension(input);
  const std::string out_ext = !format.empty() && (IsStdio(output) || Extension(output).empty()) ? format : Extension(output);
  // FBA-HOOK: .fba input dispatch
  if (in_ext == "fba") return RunFbaDecode({.tool = kTool, .input = input, .output = output, .stats = stats_path, .decimals = decimals});
  if (out_ext != "bvh" && out_ext != "json") {
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": the output must be .bvh or .json"));
  }
  std::FILE* in = IsStdio(input) ? stdin : std::fopen(input.c_str(), "rb");
  if (!in) return ReportError(kTool, MakeError(ErrorCode::kIo, input + ": cannot open: " + std::strerror(errno)));
  auto decoded = DecodeBbaStream(in, IsStdio(input) ? "standard input" : input, {.strict = strict, .from_frame = from_frame});
  if (in != stdin) std::fclose(in);
  if (!decoded.ok()) return ReportError(kTool, decoded.error());
  const DecodedClip* clip = &decoded->clip;
  for (const auto& m : decoded->messages) Warn(kTool, input + ": " + m);
  Status st = out_ext == "bvh" ? WriteOutputBytes(output, scene::FormatBvh(clip->skeleton, clip->motion, decimals))
                               : WriteOutputBytes(output, MotionJson(*clip).dump() + "\n");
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
                                {"kbps", duration > 0 ? static_cast<double>(bytes) * 8.0 / duration / 1000.0 : 0.0}});
    if (!st.ok()) return ReportError(kTool, st.error());
  }
  std::fprintf(stderr, "%s: %s -> %s: %zu frames at %.4g fps\n", kTool, input.c_str(), output.c_str(),
               clip->motion.frames.size(), clip->motion.fps());
  if (decoded->recovered) {
    std::fprintf(stderr, "%s: %s: recovered from damaged input (%llu frames concealed; exit code %d)\n", kTool, input.c_str(),
                 static_cast<unsigned long long>(decoded->concealed_frames), kExitRecovered);
    return kExitRecovered;
  }
  return kExitOk;
}
