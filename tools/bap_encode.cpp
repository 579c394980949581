// bap_encode: motion (BVH, glTF, MPEG-4 .bap) -> a BBA (.bba, .mp4) or FBA (.fba) stream.
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "bba_stream_io.hpp"
#include "bvh_stream_encode.hpp"
#include "command_line.hpp"
#include "option_rules.hpp"
#include "mp4_io.hpp"
#include "output_plan.hpp"
#include "rate_search.hpp"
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
          {"interpolation", codec::InterpolationName(r.file.header.interpolation)},
          {"intra_frames", r.stats.intra_frames},
          {"predicted_frames", r.stats.predicted_frames},
          {"escapes", r.stats.escapes}};
}
// The --stats file, the commit and the summary line of a .bba encode.
int FinishEncode(OutputPlan& plan, const std::string& output, const std::string& stats_path, const BbaEncodeReport& r) {
  if (!stats_path.empty()) {
    const Status st = WriteJson(stats_path, ReportJson(r), &plan);
    if (!st.ok()) return ReportError(kTool, st.error());
  }
  if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
  if (!Quiet())
    std::fprintf(stderr, "%s: %zu frames (%zu sent) -> %s: %zu bytes, %.2f kbit/s at %.4g fps; max error %.4g (%.4f %% of height), mean %.4g\n",
                 kTool, r.frames, r.key_frames, output.c_str(), r.bytes, r.kbps, r.fps,
                 r.error.max_err, r.error.err_pct_height, r.error.mean_err);
  return kExitOk;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Encode motion (BVH, glTF/GLB, MPEG-4 .bap) into a bone-based animation stream (.bba) or an "
               "MPEG-4 FBA body animation stream (.fba)."};
  std::string input, output, stats_path, clamp_joints;
  BbaEncodeSettings settings;
  std::string mode = "predictive";
  std::string allocation, max_error;
  double bitrate = 0.0;
  double gltf_fps = 30.0;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, true,
                   "  bap_encode walk.bvh -o walk.bba --q 4 --stats walk.json\n"
                   "  bap_encode model.glb -o clip.bba --embed-model     # skin + weights travel in the file\n"
                   "  bap_encode walk.bvh -o walk.mp4                  # MP4 file (moov first), one BBA track\n"
                   "  bap_encode walk.bvh -o walk_frag.mp4 --fragment 2  # fragmented MP4, a fragment per >= 2 s\n"
                   "  bap_encode dance.bap -o dance.fba --q 2 --recon dance_recon.bap\n"
                   "  bap_encode dance.bap -o dance.mp4                # MP4 file, one FBA track (a sample per plane)\n"
                   "  cat walk.bvh | bap_encode - -o - --latency low | bba_decode - -o out.bvh");
  app.add_option("input", input, "motion file: .bvh, .gltf/.glb (first animation), .bap, .fap (or an .fba stream, to .mp4); - = standard input: .bap for .fba output or when it starts with a digit or #, else BVH")->required();
  app.add_option("-o,--output", output, "output stream: .bba or .mp4 (BVH / glTF input: a BBA track) or .fba or .mp4 (.bap / .fap / .fba input: an FBA track); - = standard output "
                                        "(.fba for .bap / .fap input, else .bba without its index; --format chooses)")->required();
  std::string format;
  auto* format_opt = app.add_option("--format", format, "the stream written to standard output (-o -): bba or fba")
                         ->check(CLI::IsMember({"bba", "fba"}));
  double fragment_s = 0;
  bool faststart = true;
  auto* fragment_opt = app.add_option("--fragment", fragment_s, ".mp4: fragmented MP4 (moov + mvex, then moof/mdat fragments of at least S seconds, each from an intra unit)")
                           ->check(CLI::PositiveNumber);
  auto* faststart_opt = app.add_flag("--faststart,!--no-faststart", faststart, ".mp4: moov before mdat, so that a reader can stream the file (default on)");
  bool repeat_model = false;
  std::string latency;
  auto* repeat_opt = app.add_flag("--repeat-model", repeat_model, ".bba: repeat the header and model before every intra unit (receivers can join mid-stream)");
  auto* latency_opt = app.add_option("--latency", latency, ".bba: encode live: low (predictive: every unit out with its frame) or normal (one intra period; DCT: 16 frames)")
      ->check(CLI::IsMember({"low", "normal"}));
  app.add_option("--q", settings.quant, "global quantizer Q, 0..31 (0 = lossless at the source precision)")
      ->check(CLI::Range(0, 31));
  std::string intra_text;
  auto* intra_opt = app.add_option("--intra-period", intra_text,
                                   "frames between intra frames: N, -1 (one second) or auto (.bba: sized by rate, intra units at most 2 % "
                                   "of the stream, between 1 s and --max-intra-seconds). Default: auto with --max-error/--bitrate, else -1");
  double max_intra_seconds = 10.0;
  auto* max_intra_opt = app.add_option("--max-intra-seconds", max_intra_seconds,
                                       "with --intra-period auto: the longest intra period in seconds (the seek / join latency cap; default 10)")
                            ->check(CLI::Range(1.0, 3600.0));
  bool refine_bones = true;
  auto* refine_opt = app.add_flag("--refine-bones,!--no-refine-bones", refine_bones,
                                  "with --max-error: after the search, coarsen single bones' steps while the max error holds "
                                  "(one encode per try; default on)");
  auto* tol_opt = app.add_option("--keyframe-tolerance", settings.keyframe_tolerance,
                                 "drop frames whose interpolation stays within E model units of every joint position (.bba)")
                      ->check(CLI::NonNegativeNumber);
  std::string keyframe_selection;
  auto* selection_opt = app.add_option("--keyframe-selection", keyframe_selection,
                                       ".bba key frames: greedy (from each key the farthest that fits) or fewest (the fewest keys, dynamic "
                                       "programming). Default: fewest with --max-error/--bitrate, else greedy")
                            ->check(CLI::IsMember({"greedy", "fewest"}));
  auto* order_opt = app.add_option("--prediction-order", settings.prediction_order, "1: previous frame, 2: linear extrapolation (.bba)")
                        ->check(CLI::Range(1, 2));
  app.add_option("--mode", mode, "coding mode: predictive or dct")->check(CLI::IsMember({"predictive", "dct"}));
  std::string coder;
  auto* coder_opt = app.add_option("--entropy-coder", coder, "predictive .bba: fba (MPEG-4 arithmetic coder, default), rans (fast profile, rANS states chained "
                                    "through each intra period: entropy_coder 2) or rans1 (states explicit in every unit: entropy_coder 1)")
                        ->check(CLI::IsMember({"fba", "rans", "rans1"}));
  std::string interpolation;
  auto* interpolation_opt = app.add_option("--interpolation", interpolation,
                                           ".bba: how the decoder fills dropped frames: slerp (rotations along the shortest arc, default) or "
                                           "linear (every value linearly: faster, bit-exact everywhere; the fast profile with --entropy-coder rans)")
                                ->check(CLI::IsMember({"slerp", "linear"}));
  auto* rot_opt = app.add_option("--rotation-step", settings.rotation_step, "base rotation step in rad, > 0 (.bba; 0 = the default 2e-4)")
                      ->check(CLI::PositiveNumber);
  auto* tr_opt = app.add_option("--translation-step", settings.translation_step,
                                "base translation step, > 0 (.bba; 0 = the default 2e-5 of the height)")
                     ->check(CLI::PositiveNumber);
  auto* fps_opt = app.add_option("--gltf-fps", gltf_fps, "frame rate at which a glTF animation is sampled (glTF input)")
                      ->check(CLI::Range(1e-3, 1e4));
  auto* alloc_opt = app.add_option("--allocation", allocation,
                                   ".bba: uniform (one step per class) or lever (coarser rotation steps for bones that move few joints; "
                                   "header version 2). Default: lever with --max-error/--bitrate, else uniform")
                        ->check(CLI::IsMember({"uniform", "lever"}));
  auto* max_error_opt = app.add_option("--max-error", max_error,
                                       ".bba: search steps, prediction order and key frames for the smallest stream whose max joint error "
                                       "is at most E (model units, or E% of the skeleton height)");
  auto* bitrate_opt = app.add_option("--bitrate", bitrate, ".bba: search for the smallest max joint error whose stream fits R kbit/s")
                          ->check(CLI::PositiveNumber);
  max_error_opt->excludes(bitrate_opt);
  app.add_option("--stats", stats_path, "write statistics as JSON");
  auto* clamp_opt = app.add_option("--clamp-joints", clamp_joints,
                 "clamp every frame to joint limits before encoding: LIMITS.json (anatomical joint models, scene/README.md) "
                 "on top of the skeleton's SBBone limits (.bvh / glTF input)");
  auto* embed_opt = app.add_flag("--embed-model", settings.embed_model,
                                 "carry the whole Skin&Bones model (.sbm: skin, weights, bones) as the model chunk (glTF input, .bba)");
  // FBA-HOOK: options of the .bap -> .fba path
  FbaEncodeOptions fba;
  auto* strict_opt = app.add_flag("--strict", fba.strict, ".bap input: reject frames whose mask line has the wrong length (default: drop them)");
  auto* recon_opt = app.add_option("--recon", fba.recon, ".bap input: write the decoder's reconstruction as a .bap file");
  auto* union_opt = app.add_flag("--union-mask", fba.union_mask, ".bap -> .fba: one mask for the clip, unset BAPs hold their value (fewer intra frames)");
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;
  settings.mode = mode == "dct" ? codec::BbaCodingMode::kDct : codec::BbaCodingMode::kPredictive;
  settings.entropy_coder = coder == "rans"    ? codec::BbaEntropyCoder::kRansChained
                           : coder == "rans1" ? codec::BbaEntropyCoder::kRans
                                              : codec::BbaEntropyCoder::kFba;
  settings.interpolation = interpolation == "linear" ? codec::BbaInterpolation::kLinear : codec::BbaInterpolation::kSlerp;

  const bool targeted = !max_error.empty() || bitrate > 0;
  bool auto_intra = targeted && intra_text.empty();
  if (intra_text == "auto") {
    auto_intra = true;
  } else if (!intra_text.empty()) {
    char* end = nullptr;
    const long v = std::strtol(intra_text.c_str(), &end, 10);
    if (end != intra_text.c_str() + intra_text.size() || v < -1 || v > (1L << 30)) {
      return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument,
                                          "--intra-period must be a number of frames (-1..2^30) or auto, got '" + intra_text + "'"));
    }
    settings.intra_period = static_cast<int>(v);
  }
  settings.keyframe_selection = keyframe_selection == "fewest" || (keyframe_selection.empty() && targeted)
                                    ? scene::KeyFrameSelection::kFewest
                                    : scene::KeyFrameSelection::kGreedy;
  settings.allocation = allocation == "lever" || (allocation.empty() && targeted) ? scene::BbaAllocation::kLever : scene::BbaAllocation::kUniform;
  settings.live = !latency.empty();
  settings.latency = latency == "low" ? codec::BbaLatency::kLow : codec::BbaLatency::kNormal;
  // "-": BVH, or .bap text when an .fba stream is asked for or the first byte is a digit or
  // '#' (a .bap header or comment; a BVH file starts with HIERARCHY)
  auto stdin_format = [&]() -> std::string {
    if ((!IsStdio(output) && Extension(output) == "fba") || format == "fba") return "bap";
    const int c = std::fgetc(stdin);
    if (c == EOF) return "bvh";
    std::ungetc(c, stdin);
    return std::isdigit(c) || c == '#' ? "bap" : "bvh";
  };
  const std::string in_ext = IsStdio(input) ? stdin_format() : Extension(input);
  const bool bap_input = in_ext == "bap" || in_ext == "fap";
  const std::string out_ext = !IsStdio(output) ? Extension(output) : !format.empty() ? format : bap_input ? "fba" : "bba";
  // an FBA stream: .fba output, or .mp4 from .bap / .fap / .fba (an FBA track)
  const bool fba_out = out_ext == "fba" || (out_ext == "mp4" && (bap_input || in_ext == "fba"));
  // Every option must do something on this path, or be refused (option_checks.hpp).
  OptionRules rules(kTool);
  rules.OnlyWith(fps_opt, in_ext == "gltf" || in_ext == "glb", "it samples glTF animations; the input is ." + in_ext);
  rules.OnlyWith(recon_opt, in_ext == "bap" || in_ext == "fap", "the reconstruction is written as .bap / .fap, for .bap / .fap input only");
  rules.OnlyWith(strict_opt, in_ext == "bap", "it checks .bap mask lines; the input is ." + in_ext);
  rules.OnlyWith(union_opt, fba_out && in_ext == "bap", "it is an option of the .fba encoder");
  rules.OnlyWith(embed_opt, (out_ext == "bba" || out_ext == "mp4") && (in_ext == "gltf" || in_ext == "glb"),
                 "only a glTF input carries a skinned model and only .bba / .mp4 carry a model");
  for (auto* o : {fragment_opt, faststart_opt}) rules.OnlyWith(o, out_ext == "mp4", "it is an option of the .mp4 writer");
  rules.OnlyWith(faststart_opt, fragment_opt->count() == 0, "a fragmented file always has its moov first");
  for (auto* o : {tol_opt, selection_opt, order_opt, rot_opt, tr_opt}) rules.OnlyWith(o, !fba_out, "the .fba (FBA) encoder has no such setting");
  rules.OnlyWith(coder_opt, (out_ext == "bba" || out_ext == "mp4") && !fba_out && mode != "dct", "the rANS entropy coder is a profile of the predictive BBA stream");
  rules.OnlyWith(interpolation_opt, (out_ext == "bba" || out_ext == "mp4") && !fba_out, "it is a field of the BBA stream header (.bba / .mp4)");
  for (auto* o : {alloc_opt, max_error_opt, bitrate_opt})
    rules.OnlyWith(o, (out_ext == "bba" || out_ext == "mp4") && in_ext != "bap" && in_ext != "fap",
                   "it allocates skeleton steps: .bvh / glTF input to .bba / .mp4");
  rules.OnlyWith(max_error_opt, settings.quant != 0, "--q 0 is lossless; a target error needs --q 1 or more");
  rules.OnlyWith(bitrate_opt, settings.quant != 0, "--q 0 is lossless; a target rate needs --q 1 or more");
  rules.OnlyWith(clamp_opt, in_ext != "bap" && in_ext != "fap", "it clamps skeleton joints: .bvh / glTF input");
  rules.OnlyWith(repeat_opt, out_ext == "bba", "it is an option of the .bba container");
  rules.OnlyWith(latency_opt, (out_ext == "bba" || out_ext == "mp4") && !fba_out, "it is an option of the BBA encoder (.bba / .mp4)");
  rules.OnlyWith(format_opt, IsStdio(output), "it names the stream written to standard output; -o " + output + " names its own");
  rules.OnlyWith(max_intra_opt, auto_intra, "it caps --intra-period auto");
  rules.OnlyWith(refine_opt, !max_error.empty(), "it refines the steps of a --max-error search");
  rules.OnlyWith(selection_opt, tol_opt->count() > 0 || !max_error.empty(),
                 "it chooses the key frames of --keyframe-tolerance or of a --max-error search");
  rules.OnlyWith(intra_opt, intra_text != "auto" || ((out_ext == "bba" || out_ext == "mp4") && !bap_input && latency.empty()),
                 "auto sizes the period from a whole-clip .bba encode (.bvh / glTF input, no --latency)");
  if (!rules.ok()) return rules.exit_code();

  OutputPlan plan(kTool);
  plan.set_no_overwrite(common.no_overwrite);
  plan.AddInput(input);
  plan.AddInput(clamp_joints);
  plan.AddOutput(output, "-o");
  plan.AddOutput(fba.recon, "--recon");
  plan.AddOutput(stats_path, "--stats");
  if (Status st = plan.Check(); !st.ok()) return ReportError(kTool, st.error());

  // FBA-HOOK: .bap input or .fba output dispatch
  fba.mp4 = out_ext == "mp4";  // .bap / .fap -> an MP4 FBA track (SPEC-FBA §10)
  fba.mp4_options = {.faststart = faststart, .fragment_seconds = fragment_s};
  if (in_ext == "fba") {  // .fba -> .mp4: the same stream as an MP4 FBA track
    if (out_ext != "mp4") return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": an .fba input is written as .mp4 (an FBA track)"));
    auto fba_bytes = ReadInputBytes(input);
    if (!fba_bytes.ok()) return ReportError(kTool, fba_bytes.error());
    auto mp4 = FbaToMp4(*fba_bytes, fba.mp4_options);
    if (!mp4.ok()) return ReportError(kTool, MakeError(mp4.error().code, input + ": " + mp4.error().message));
    if (Status st = plan.Write(output, *mp4); !st.ok()) return ReportError(kTool, st.error());
    return plan.Commit(kTool);
  }
  if (in_ext == "fap") {  // MPEG-4 FAP text -> FAP-only .fba (SPEC-FBA §9)
    fba.input = input, fba.output = output, fba.stats = stats_path, fba.quant = settings.quant;
    fba.intra_period = settings.intra_period > 0 ? settings.intra_period : 0;
    fba.dct = mode == "dct";
    if (out_ext != "fba" && out_ext != "mp4") return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": a .fap file is encoded to an .fba stream"));
    fba.outputs = &plan;
    const int rc = RunFapToFba(fba);
    return rc == kExitOk ? plan.Commit(kTool) : rc;
  }
  if (in_ext == "bap" || out_ext == "fba") {
    fba.input = input, fba.output = output, fba.stats = stats_path, fba.quant = settings.quant;
    fba.intra_period = settings.intra_period > 0 ? settings.intra_period : 0;
    fba.dct = mode == "dct";
    fba.outputs = &plan;
    if (in_ext != "bap") return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": an .fba stream is encoded from a .bap file"));
    codec::BbaMuxerOptions bap_mux;
    bap_mux.write_index = !IsStdio(output);
    bap_mux.repeat_model = repeat_model;
    // .bap -> .bba frame by frame when nothing needs the whole clip (fba_jobs.hpp)
    const bool bap_stream = out_ext == "bba" && BapStreamEncodable(fba, settings);
    const int rc = out_ext == "fba" || out_ext == "mp4" ? RunBapToFba(fba)
                   : bap_stream                       ? RunBapStreamToBba(fba, settings, bap_mux)
                   : out_ext == "bba"                 ? RunBapToBba(fba, settings)
                                                      : -1;
    if (rc >= 0) return rc == kExitOk ? plan.Commit(kTool) : rc;
  }
  if (out_ext != "bba" && out_ext != "mp4") {
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": the output must be a .bba or .mp4 file for ." + in_ext + " input"));
  }
  codec::BbaMuxerOptions mux;
  mux.write_index = !IsStdio(output);  // the index goes into files, not pipes
  mux.repeat_model = repeat_model;
  // BVH read frame by frame into a .bba (the .mp4 writer and the target search take the whole clip)
  if (out_ext == "bba" && !targeted && !auto_intra && BvhStreamEncodable(input, settings) && (clamp_joints.empty() || !IsStdio(input))) {
    // BVH read frame by frame, units written as they come (bvh_stream_encode.hpp)
    BvhStreamEncodeJob job{.input = input, .output = output, .settings = settings, .mux = mux};
    job.outputs = &plan;
    long total = 0;
    scene::JointModels models;
    size_t clamped = 0;
    if (!IsStdio(input)) {
      auto head = ReadBvhHierarchy(input);
      if (!head.ok()) return ReportError(kTool, head.error());
      total = static_cast<long>(3 * head->declared_frames);
      if (!clamp_joints.empty()) {
        auto read = scene::ReadJointModels(clamp_joints, head->skeleton);
        if (!read.ok()) return ReportError(kTool, read.error());
        models = std::move(*read);
        job.clamp = &models;
        job.clamped = &clamped;
      }
    }
    Progress progress(kTool, "encode", total);
    if (total > 0) job.progress = &progress;
    auto report = EncodeBvhStream(job);
    progress.Done();
    if (!report.ok()) return ReportError(kTool, InFile(input, report.error()));
    for (const auto& w : report->warnings) Warn(kTool, w);
    if (job.clamp && !Quiet()) std::fprintf(stderr, "%s: --clamp-joints %s: %zu bone-frame(s) clamped\n", kTool, clamp_joints.c_str(), clamped);
    return FinishEncode(plan, output, stats_path, *report);
  }
  auto clip = LoadSkeletalClipOrStdin(input, gltf_fps);
  if (!clip.ok()) return ReportError(kTool, clip.error());
  for (const auto& w : clip->warnings) Warn(kTool, w);
  if (!clamp_joints.empty()) {
    auto models = scene::ReadJointModels(clamp_joints, clip->skeleton);
    if (!models.ok()) return ReportError(kTool, models.error());
    const size_t n = scene::ClampMotion(clip->skeleton, *models, &clip->motion);
    if (!Quiet()) std::fprintf(stderr, "%s: --clamp-joints %s: %zu bone-frame(s) clamped\n", kTool, clamp_joints.c_str(), n);
  }
  if (clip->motion.frames.empty()) return ReportError(kTool, MakeError(ErrorCode::kParse, input + ": the motion has no frames to encode"));
  std::optional<BbaEncodeReport> searched_report;
  if (targeted) {
    RateSearchRequest request;
    request.max_error = max_error;
    request.kbps = bitrate;
    request.search_key_frames = tol_opt->count() == 0 && settings.mode == codec::BbaCodingMode::kPredictive;
    request.search_prediction_order = order_opt->count() == 0;
    request.auto_intra_period = auto_intra;
    request.max_intra_seconds = max_intra_seconds;
    request.refine_bones = refine_bones;
    auto searched = SearchEncodeSettings(*clip, settings, request);
    if (!searched.ok()) return ReportError(kTool, InFile(input, searched.error()));
    const scene::BbaRateSearchResult& r = searched->result;
    settings = r.settings;
    searched_report = std::move(searched->report);
    if (!r.met) {
      const std::string what = !max_error.empty() ? "max error " + Num(searched->target_error) : Num(bitrate) + " kbit/s";
      return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument,
                                          input + ": no setting reaches " + what + " (the closest: max error " + Num(r.point.max_error) +
                                              " at " + Num(r.point.kbps) + " kbit/s)"));
    }
    if (!Quiet()) {
      int refined = 0;
      for (int d : settings.bone_step_shift_delta) refined += d != 0;
      std::fprintf(stderr, "%s: searched %zu encodes: step scale %.4g, prediction order %d, key-frame tolerance %.4g, intra period %d, "
                   "%d bone(s) refined -> max error %.4g at %.2f kbit/s\n",
                   kTool, r.evaluations, settings.step_scale, settings.prediction_order, settings.keyframe_tolerance,
                   searched_report ? static_cast<int>(searched_report->file.header.intra_period) : settings.intra_period, refined,
                   r.point.max_error, r.point.kbps);
    }
  } else if (auto_intra) {
    // one encode at one second sizes the period (SPEC.md §7.2), the second is the result
    auto first = EncodeClipToBba(*clip, settings);
    if (!first.ok()) return ReportError(kTool, InFile(input, first.error()));
    scene::BbaIntraRefresh refresh{.enabled = true, .frame_rate = first->fps, .max_seconds = max_intra_seconds};
    double intra_bits = 0, predicted_bits = 0;
    UnitBits(first->file, &intra_bits, &predicted_bits);
    settings.intra_period = scene::AutoIntraPeriod(refresh, intra_bits, predicted_bits);
  }
  auto report = [&]() -> Result<BbaEncodeReport> {
    if (searched_report) return std::move(*searched_report);  // the search's own encode of these settings
    Progress progress(kTool, "encode", static_cast<long>(3 * clip->motion.frames.size()));
    auto r = EncodeClipToBba(*clip, settings, &progress);
    progress.Done();
    return r;
  }();
  if (!report.ok()) return ReportError(kTool, InFile(input, report.error()));
  std::vector<uint8_t> bytes;
  if (out_ext == "mp4") {
    auto mp4 = BbaToMp4(report->file, static_cast<uint32_t>(report->frames), {.faststart = faststart, .fragment_seconds = fragment_s});
    if (!mp4.ok()) return ReportError(kTool, InFile(output, mp4.error()));
    bytes = std::move(*mp4);
  } else {
    bytes = codec::SerializeBbaFile(report->file, mux);
  }
  // the size and rate reported are those of the file written (an index only in files, the
  // header and model again at each intra unit with --repeat-model), not of the job's default layout
  report->bytes = bytes.size();
  report->kbps = static_cast<double>(report->bytes) * 8.0 / report->duration_s / 1000.0;
  Status st = plan.Write(output, bytes);
  if (!st.ok()) return ReportError(kTool, st.error());
  return FinishEncode(plan, output, stats_path, *report);
}
