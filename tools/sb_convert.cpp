// sb_convert: convert a Skin&Bones model between glTF (.gltf / .glb), the compact .sbm and
// the MPEG-4 BT / VRML97 text format (.bt / .wrl).
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "model_loader.hpp"
#include "tool_common.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "sb_convert";

int Run(int argc, char** argv) {
  CLI::App app{"Convert a Skin&Bones model between .gltf/.glb, .sbm and the text format (.bt, .wrl)."};
  std::string input, output;
  SaveOptions opt;
  app.add_option("input", input, "model: .gltf, .glb, .sbm, .bt, .wrl or .xmt")->required();
  app.add_option("-o,--output", output, "output: .gltf, .glb, .sbm, .bt, .wrl or .xmt")->required();
  app.add_flag("--lossless", opt.sbm.lossless, ".sbm: raw arrays, exact round trip (no Draco)");
  app.add_option("--position-bits", opt.sbm.position_bits, ".sbm: Draco position quantization bits")->check(CLI::Range(1, 30));
  app.add_option("--normal-bits", opt.sbm.normal_bits, ".sbm: Draco normal quantization bits")->check(CLI::Range(1, 30));
  app.add_option("--texcoord-bits", opt.sbm.texcoord_bits, ".sbm: Draco texture coordinate quantization bits")->check(CLI::Range(1, 30));
  app.add_option("--level", opt.sbm.level, ".sbm: compression effort 0..10")->check(CLI::Range(0, 10));
  app.add_flag("--mpeg4-strict", opt.mpeg4_strict, ".bt/.wrl: leave out what MPEG-4 BIFS tools reject");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (ModelKind(output).empty())
    return ReportError(kTool, MakeError(ErrorCode::kInvalidArgument, output + ": unknown model file type (expected .gltf, .glb, .sbm, .bt, .wrl, .xmt)"));
  auto model = LoadModel(input);
  if (!model.ok()) return ReportError(kTool, model.error());
  for (const auto& w : model->warnings) Warn(kTool, w);
  std::vector<std::string> warnings;
  const Status st = SaveModel(output, *model, opt, &warnings);
  for (const auto& w : warnings) Warn(kTool, w);
  if (!st.ok()) return ReportError(kTool, st.error());
  std::fprintf(stderr, "%s: %s -> %s: %zu bones, %zu vertices, %zu animation(s)\n", kTool, input.c_str(), output.c_str(),
               model->model.bones.size(), model->model.skin_coord.size(), model->animations.size());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
