// sb_convert: convert a Skin&Bones model between glTF (.gltf / .glb), the compact .sbm and
// the MPEG-4 BT / VRML97 text format (.bt / .wrl).
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "command_line.hpp"
#include "model_loader.hpp"
#include "option_rules.hpp"
#include "output_plan.hpp"
#include "tool_common.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "sb_convert";

int Run(int argc, char** argv) {
  CLI::App app{"Convert a Skin&Bones model between .gltf/.glb, .sbm and the text format (.bt, .wrl)."};
  std::string input, output;
  SaveOptions opt;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, true,
                   "  sb_convert model.glb -o model.sbm --position-bits 14\n"
                   "  sb_convert model.sbm -o model.glb\n"
                   "  sb_convert model.glb -o model.bt --mpeg4-strict");
  app.add_option("input", input, "model: .gltf, .glb, .sbm, .bt, .wrl, .xmt, or a .bba with an embedded model")->required();
  app.add_option("-o,--output", output, "output: .gltf, .glb, .sbm, .bt, .wrl or .xmt")->required();
  auto* lossless_opt = app.add_flag("--lossless", opt.sbm.lossless, ".sbm: raw arrays, exact round trip (no Draco)");
  auto* pbits_opt = app.add_option("--position-bits", opt.sbm.position_bits, ".sbm: Draco position quantization bits")->check(CLI::Range(1, 30));
  auto* nbits_opt = app.add_option("--normal-bits", opt.sbm.normal_bits, ".sbm: Draco normal quantization bits")->check(CLI::Range(1, 30));
  auto* tbits_opt = app.add_option("--texcoord-bits", opt.sbm.texcoord_bits, ".sbm: Draco texture coordinate quantization bits")->check(CLI::Range(1, 30));
  auto* level_opt = app.add_option("--level", opt.sbm.level, ".sbm: compression effort 0..10")->check(CLI::Range(0, 10));
  auto* strict_opt = app.add_flag("--mpeg4-strict", opt.mpeg4_strict, ".bt/.wrl: leave out what MPEG-4 BIFS tools reject");
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;
  if (ModelKind(output).empty())
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": unknown model file type (expected .gltf, .glb, .sbm, .bt, .wrl, .xmt)"));
  OptionRules rules(kTool);
  for (auto* o : {lossless_opt, pbits_opt, nbits_opt, tbits_opt, level_opt})
    rules.OnlyWith(o, ModelKind(output) == "sbm", "it sets the .sbm encoder; the output is ." + Extension(output));
  rules.OnlyWith(strict_opt, ModelKind(output) == "text" || ModelKind(output) == "xmt", "it applies to .bt/.wrl/.xmt output");
  if (!rules.ok()) return rules.exit_code();
  OutputPlan plan(kTool);
  plan.set_no_overwrite(common.no_overwrite);
  plan.AddInput(input);
  plan.AddOutput(output, "-o");
  if (Status st = plan.Check(); !st.ok()) return ReportError(kTool, st.error());
  auto model = LoadModel(input);
  if (!model.ok()) return ReportError(kTool, model.error());
  for (const auto& w : model->warnings) Warn(kTool, w);
  std::vector<std::string> warnings;
  Status st = Status::Ok();
  if (model->stream_motion && ModelKind(output) == "gltf") {  // a .bba with an embedded model: animated by the stream
    scene::GltfExportOptions o;
    o.binary = Extension(output) == "glb";
    o.animation_name = input;
    auto bytes = scene::EncodeGltf(model->model, &*model->stream_motion, o, &warnings);
    st = bytes.ok() ? plan.Write(output, *bytes) : Status(bytes.error());
  } else {
    if (model->stream_motion) warnings.push_back(input + ": the stream's animation is carried only into glTF output; " + output + " gets the model");
    st = SaveModel(output, *model, opt, &warnings, &plan);
  }
  for (const auto& w : warnings) Warn(kTool, w);
  if (!st.ok()) return ReportError(kTool, st.error());
  if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
  const size_t kept = model->stream_motion && ModelKind(output) == "gltf" ? 1 : AnimationsKept(output, *model);
  const std::string dropped =
      kept < model->animations.size() ? " (" + std::to_string(model->animations.size() - kept) + " dropped)" : "";
  if (!Quiet())
    std::fprintf(stderr, "%s: %s -> %s: %zu bones, %zu vertices, %zu animation(s)%s\n", kTool, input.c_str(), output.c_str(),
                 model->model.bones.size(), model->model.skin_coord.size(), kept, dropped.c_str());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
