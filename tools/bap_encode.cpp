// bap_encode: motion (BVH, glTF, MPEG-4 .bap) -> a BBA (.bba) or FBA (.fba) stream.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "bba_stream_io.hpp"
#include "fba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/scene/joint_limits.hpp"
#include "tool_common.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "bap_encode";

nlohmann::json ReportJson(const BbaEncodeReport& r) {
  return {{"frames", r.frames},
          {"key_frames", r.key_frames},
          {"fps", r.fps},
          {"duration_s", r.duration_s},
          {"bytes", r.bytes},
          {"stream_bytes", r.stream_bytes},
          {"kbps", r.kbps},
          {"stream_kbps", r.stream_kbps},
          {"max_err", r.error.max_err},
          {"mean_err", r.error.mean_err},
          {"err_pct_height", r.error.err_pct_height},
          {"mse", r.error.mse},
          {"height", r.error.height},
          {"q", r.file.header.quant},
          {"mode", r.file.header.mode == codec::BbaCodingMode::kDct ? "dct" : "predictive"},
          {"intra_frames", r.stats.intra_frames},
          {"predicted_frames", r.stats.predicted_frames},
          {"escapes", r.stats.escapes}};
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Encode motion (BVH, glTF/GLB, MPEG-4 .bap) into a bone-based animation stream (.bba) or an "
               "MPEG-4 FBA body animation stream (.fba)."};
  std::string input, output, stats_path, clamp_joints;
  BbaEncodeSettings settings;
  std::string mode = "predictive";
  double gltf_fps = 30.0;
  app.add_option("input", input, "motion file: .bvh, .gltf/.glb (first animation), .bap; - = BVH on standard input")->required();
  app.add_option("-o,--output", output, "output stream: .bba (any input) or .fba (.bap or .fap input); - = .bba on standard output (no index)")->required();
  bool repeat_model = false;
  std::string latency;
  app.add_flag("--repeat-model", repeat_model, ".bba: repeat the header and model before every intra unit (receivers can join mid-stream)");
  app.add_option("--latency", latency, ".bba: encode live: low (predictive: every unit out with its frame) or normal (one intra period; DCT: 16 frames)")
      ->check(CLI::IsMember({"low", "normal"}));
  app.add_option("--q", settings.quant, "global quantizer Q, 0..31 (0 = lossless at the source precision)")
      ->check(CLI::Range(0, 31));
  app.add_option("--intra-period", settings.intra_period, "frames between intra frames (default: one second)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--keyframe-tolerance", settings.keyframe_tolerance,
                 "drop frames whose interpolation stays within E model units of every joint position")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--prediction-order", settings.prediction_order, "1: previous frame (FBA), 2: linear extrapolation")
      ->check(CLI::Range(1, 2));
  app.add_option("--mode", mode, "coding mode: predictive or dct")->check(CLI::IsMember({"predictive", "dct"}));
  app.add_option("--rotation-step", settings.rotation_step, "base rotation step in rad (default 2e-4)");
  app.add_option("--translation-step", settings.translation_step, "base translation step (default 2e-5 of the height)");
  app.add_option("--gltf-fps", gltf_fps, "frame rate at which a glTF animation is sampled")->check(CLI::PositiveNumber);
  app.add_option("--stats", stats_path, "write statistics as JSON");
  app.add_option("--clamp-joints", clamp_joints,
                 "clamp every frame to joint limits before encoding: LIMITS.json (anatomical joint models, scene/README.md) "
                 "on top of the skeleton's SBBone limits (.bvh / glTF input)");
  app.add_flag("--embed-model", settings.embed_model,
               "carry the whole Skin&Bones model (.sbm: skin, weights, bones) as the model chunk (glTF input)");
  // FBA-HOOK: options of the .bap -> .fba path
  FbaEncodeOptions fba;
  app.add_flag("--strict", fba.strict, ".bap input: reject frames whose mask line has the wrong length (default: drop them)");
  app.add_option("--recon", fba.recon, ".bap input: write the decoder's reconstruction as a .bap file");
  app.add_flag("--union-mask", fba.union_mask, ".bap -> .fba: one mask for the clip, unset BAPs hold their value (fewer intra frames)");
  CLI11_PARSE(app, argc, argv);
  settings.mode = mode == "dct" ? codec::BbaCodingMode::kDct : codec::BbaCodingMode::kPredictive;

  settings.live = !latency.empty();
  settings.latency = latency == "low" ? codec::BbaLatency::kLow : codec::BbaLatency::kNormal;
  const std::string in_ext = IsStdio(input) ? "bvh" : Extension(input);
  const std::string out_ext = IsStdio(output) ? "bba" : Extension(output);
  // FBA-HOOK: .bap input or .fba output dispatch
  if (in_ext == "fap") {  // MPEG-4 FAP text -> FAP-only .fba (SPEC-FBA §9)
    fba.input = input, fba.output = output, fba.stats = stats_path, fba.quant = settings.quant;
    fba.intra_period = settings.intra_period > 0 ? settings.intra_period : 0;
    fba.dct = mode == "dct";
    if (out_ext != "fba") return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": a .fap file is encoded to an .fba stream"));
    return RunFapToFba(fba);
  }
  if (in_ext == "bap" || out_ext == "fba") {
    fba.input = input, fba.output = output, fba.stats = stats_path, fba.quant = settings.quant;
    fba.intra_period = settings.intra_period > 0 ? settings.intra_period : 0;
    fba.dct = mode == "dct";
    if (!clamp_joints.empty()) return ReportError(kTool, MakeError(ErrorCode::kUnsupported, "--clamp-joints applies to .bvh / glTF input, not .bap"));
    if (in_ext != "bap") return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": an .fba stream is encoded from a .bap file"));
    if (out_ext == "fba") return RunBapToFba(fba);
    if (out_ext == "bba") return RunBapToBba(fba, settings);
  }
  if (out_ext != "bba") {
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": the output must be a .bba file for ." + in_ext + " input"));
  }
  auto clip = LoadSkeletalClipOrStdin(input, gltf_fps);
  if (!clip.ok()) return ReportError(kTool, clip.error());
  for (const auto& w : clip->warnings) Warn(kTool, w);
  if (!clamp_joints.empty()) {
    auto models = scene::ReadJointModels(clamp_joints, clip->skeleton);
    if (!models.ok()) return ReportError(kTool, models.error());
    const size_t n = scene::ClampMotion(clip->skeleton, *models, &clip->motion);
    std::fprintf(stderr, "%s: --clamp-joints %s: %zu bone-frame(s) clamped\n", kTool, clamp_joints.c_str(), n);
  }
  auto report = EncodeClipToBba(*clip, settings);
  if (!report.ok()) return ReportError(kTool, MakeError(report.error().code, input + ": " + report.error().message));
  codec::BbaMuxerOptions mux;
  mux.write_index = !IsStdio(output);  // the index goes into files, not pipes
  mux.repeat_model = repeat_model;
  Status st = WriteOutputBytes(output, codec::SerializeBbaFile(report->file, mux));
  if (!st.ok()) return ReportError(kTool, st.error());
  if (!stats_path.empty()) {
    st = WriteJson(stats_path, ReportJson(*report));
    if (!st.ok()) return ReportError(kTool, st.error());
  }
  std::fprintf(stderr, "%s: %zu frames (%zu sent) -> %s: %zu bytes, %.2f kbit/s at %.4g fps; max error %.4g (%.4f %% of height), mean %.4g\n",
               kTool, report->frames, report->key_frames, output.c_str(), report->bytes, report->kbps, report->fps,
               report->error.max_err, report->error.err_pct_height, report->error.mean_err);
  return kExitOk;
}
