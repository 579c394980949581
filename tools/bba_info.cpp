// bba_info: what a .bba (or .fba) file holds: header, model, masks, bits per frame.
#include <cstdio>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "command_line.hpp"
#include "fba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_dct.hpp"
#include "bonestream/scene/rotation.hpp"
#include "bonestream/scene/skeleton_chunk.hpp"
#include "tool_common.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "bba_info";
constexpr const char* kClassNames[codec::kBbaClasses] = {"translation", "rotation", "scale", "scaleOrientation axis",
                                                         "scaleOrientation angle", "center", "muscle controlPoint",
                                                         "muscle weight", "muscle knot"};

std::string MaskText(const codec::BbaHeader& h, const codec::BbaFrameMask& m) {
  std::string s;
  for (const auto& e : m.bones) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%s%u:%04x", s.empty() ? "" : " ", h.bones[e.bone].id, e.mask);
    s += buf;
  }
  for (const auto& e : m.muscles) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%sm%u:cp%d/k%d%s%s%s", s.empty() ? "" : " ", h.muscles[e.muscle].id, e.mask.num_control_points,
                  e.mask.num_knots, e.mask.control_points ? "C" : "", e.mask.weights ? "W" : "", e.mask.knots ? "K" : "");
    s += buf;
  }
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Show what a .bba (or .fba) stream holds: header, model, masks, bits per frame."};
  std::string input;
  bool json = false, frames = false;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, false, "  bba_info walk.bba\n  bba_info walk.bba --frames\n  bba_info dance.fba --json");
  app.add_option("input", input, "stream: .bba or .fba")->required();
  app.add_flag("--json", json, "print JSON instead of text");
  app.add_flag("--frames", frames, "list every access unit (text mode)");
  // FBA-HOOK: options of the .fba path
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;
  // FBA-HOOK: .fba input dispatch
  if (Extension(input) == "fba") return RunFbaInfo({.tool = kTool, .input = input, .json = json, .frames = frames});

  auto file = codec::ReadBbaFile(input);
  if (!file.ok()) return ReportError(kTool, file.error());
  const codec::BbaHeader& h = file->header;
  nlohmann::json doc;
  doc["file"] = input;
  doc["bytes"] = codec::SerializeBbaFile(*file).size();
  doc["header"] = {{"version", h.version},
                   {"fps", h.frame_rate},
                   {"mode", h.mode == codec::BbaCodingMode::kDct ? "dct" : "predictive"},
                   {"q", h.quant},
                   {"intra_period", h.intra_period},
                   {"prediction_order", h.prediction_order},
                   {"bones", h.bones.size()},
                   {"muscles", h.muscles.size()}};
  nlohmann::json classes = nlohmann::json::array();
  for (int c = 0; c < codec::kBbaClasses; ++c) {
    const auto& r = h.ranges[static_cast<size_t>(c)];
    classes.push_back({{"class", kClassNames[c]},
                       {"step", h.step[static_cast<size_t>(c)]},
                       {"qstep", h.LevelStep(c)},
                       {"intra_range", {r.intra.min, r.intra.max}},
                       {"predicted_range", {r.predicted.min, r.predicted.max}}});
  }
  doc["classes"] = classes;
  nlohmann::json model = {{"type", static_cast<int>(file->model.type)}, {"bytes", file->model.bytes.size()}};
  if (file->model.type == codec::BbaModelType::kSkeleton) {
    auto s = scene::ParseSkeleton(file->model.bytes.data(), file->model.bytes.size());
    if (!s.ok()) return ReportError(kTool, MakeError(s.error().code, input + ": model chunk: " + s.error().message));
    nlohmann::json bones = nlohmann::json::array();
    for (const auto& b : s->bones) {
      bones.push_back({{"id", b.id}, {"name", b.name}, {"parent", b.parent}, {"rotation_order", scene::RotationOrderName(b.rotation_order)},
                       {"end_site", b.end_site}, {"animated", b.animated}});
    }
    model["skeleton"] = bones;
    model["height"] = s->Height();
  }
  doc["model"] = model;
  nlohmann::json units = nlohmann::json::array();
  uint64_t bits = 0, intra_bits = 0;
  size_t intra = 0, frames_total = 0;
  std::map<std::string, size_t> masks;
  for (const auto& u : file->units) {
    auto s = codec::InspectBbaUnit(h, u);
    if (!s.ok()) return ReportError(kTool, MakeError(s.error().code, input + ": frame " + std::to_string(u.frame_number) + ": " + s.error().message));
    bits += s->bits;
    size_t unit_frames = 1 + s->key_frame_index;
    nlohmann::json segment;
    if (h.mode == codec::BbaCodingMode::kDct) {  // DCT-HOOK: segment structure
      auto seg = codec::InspectBbaDctUnit(h, u);
      if (!seg.ok()) return ReportError(kTool, MakeError(seg.error().code, input + ": " + seg.error().message));
      unit_frames = static_cast<size_t>(seg->frames);
      segment = {{"first_frame", seg->first_frame}, {"frames", seg->frames}};
    }
    frames_total += unit_frames;
    if (s->intra) {
      ++intra;
      intra_bits += s->bits;
    }
    nlohmann::json ju = {{"frame", u.frame_number}, {"intra", s->intra}, {"key_frame_index", s->key_frame_index}, {"bits", s->bits},
                         {"mask_repeat", s->mask_repeat}};
    if (!segment.is_null()) ju["segment"] = segment;
    if (s->has_mask) {
      const std::string m = MaskText(h, s->mask);
      ju["mask"] = m;
      ++masks[m];
    }
    units.push_back(std::move(ju));
  }
  const double duration = static_cast<double>(frames_total) / h.frame_rate;
  doc["summary"] = {{"access_units", file->units.size()},
                    {"frames", frames_total},
                    {"intra_units", intra},
                    {"duration_s", duration},
                    {"stream_bits", bits},
                    {"intra_bits", intra_bits},
                    {"bits_per_unit", file->units.empty() ? 0.0 : static_cast<double>(bits) / static_cast<double>(file->units.size())},
                    {"stream_kbps", duration > 0 ? static_cast<double>(bits) / duration / 1000.0 : 0.0},
                    {"distinct_masks", masks.size()}};
  doc["units"] = units;
  if (json) {
    std::printf("%s\n", doc.dump(2).c_str());
    return kExitOk;
  }
  std::printf("%s: %zu bytes, BBA stream version %u\n", input.c_str(), doc["bytes"].get<size_t>(), h.version);
  std::printf("  %s mode, Q %d, %.6g fps, intra every %u frames, prediction order %d\n",
              h.mode == codec::BbaCodingMode::kDct ? "DCT" : "predictive", h.quant, h.frame_rate, h.intra_period, h.prediction_order);
  std::printf("  %zu bones, %zu muscles\n", h.bones.size(), h.muscles.size());
  for (const auto& c : classes) {
    std::printf("  %-24s step %-12.6g intra %s  predicted %s\n", c["class"].get<std::string>().c_str(), c["qstep"].get<double>(),
                c["intra_range"].dump().c_str(), c["predicted_range"].dump().c_str());
  }
  std::printf("  model: type %d, %zu bytes%s\n", static_cast<int>(file->model.type), file->model.bytes.size(),
              model.contains("skeleton") ? (", " + std::to_string(model["skeleton"].size()) + " bones").c_str() : "");
  std::printf("  %zu access units for %zu frames (%.3f s): %zu intra; %.1f bits per unit; %.2f kbit/s (stream)\n",
              file->units.size(), frames_total, duration, intra, doc["summary"]["bits_per_unit"].get<double>(),
              doc["summary"]["stream_kbps"].get<double>());
  for (const auto& [m, n] : masks) std::printf("  mask (%zu units): %s\n", n, m.c_str());
  if (frames) {
    for (const auto& u : units) {
      std::string seg;
      if (u.contains("segment")) {
        seg = " segment of " + std::to_string(u["segment"]["frames"].get<int>()) + " frames from " +
              std::to_string(u["segment"]["first_frame"].get<long>());
      }
      std::printf("  frame %6u %s kfi %u %6llu bits%s%s\n", u["frame"].get<uint32_t>(), u["intra"].get<bool>() ? "I" : "P",
                  u["key_frame_index"].get<uint32_t>(), static_cast<unsigned long long>(u["bits"].get<uint64_t>()),
                  u["mask_repeat"].get<bool>() ? " (mask repeat)" : "", seg.c_str());
    }
  }
  return kExitOk;
}
