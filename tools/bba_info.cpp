// bba_info: what a .bba (or .fba) file holds: header, model, masks, bits per frame.
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "command_line.hpp"
#include "fba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/scene/rotation.hpp"
#include "bonestream/scene/skeleton_chunk.hpp"
#include "mp4_io.hpp"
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
// The components of a bone mask in words, grouped by class: "translation, rotation" for
// whole classes, "rotation angle 3" for a part of one.
std::string ComponentWords(codec::BoneMask mask) {
  struct Group {
    const char* name;
    int first, count;
    const char* parts[4];
  };
  static const Group kGroups[] = {{"translation", 0, 3, {"x", "y", "z"}},
                                  {"rotation", 3, 3, {"angle 1", "angle 2", "angle 3"}},
                                  {"scale", 6, 3, {"x", "y", "z"}},
                                  {"scaleOrientation", 9, 4, {"axis x", "axis y", "axis z", "angle"}},
                                  {"center", 13, 3, {"x", "y", "z"}}};
  std::string out;
  for (const Group& g : kGroups) {
    std::string parts;
    int n = 0;
    for (int k = 0; k < g.count; ++k) {
      if (mask & (1u << (g.first + k))) {
        parts += std::string(parts.empty() ? "" : " and ") + g.parts[k];
        ++n;
      }
    }
    if (n == 0) continue;
    out += (out.empty() ? "" : ", ") + std::string(g.name) + (n == g.count ? "" : " " + parts);
  }
  return out.empty() ? "nothing" : out;
}

// A frame mask as lines of "<components>: bone 0 (Hips), bone 2 (LeftUpLeg), ...".
std::vector<std::string> MaskWords(const codec::BbaHeader& h, const codec::BbaFrameMask& m, const std::map<int, std::string>& names) {
  std::map<std::string, std::string> by_components;  // components -> bones
  std::vector<std::string> order;
  for (const auto& e : m.bones) {
    const std::string words = ComponentWords(e.mask);
    const int id = h.bones[e.bone].id;
    const auto name = names.find(id);
    std::string bone = "bone " + std::to_string(id) + (name != names.end() && !name->second.empty() ? " (" + name->second + ")" : "");
    auto [it, fresh] = by_components.try_emplace(words, bone);
    if (fresh) {
      order.push_back(words);
    } else {
      it->second += ", " + bone;
    }
  }
  std::vector<std::string> lines;
  for (const auto& w : order) lines.push_back(w + ": " + by_components[w]);
  for (const auto& e : m.muscles) {
    std::string what;
    if (e.mask.control_points) what += "control points";
    if (e.mask.weights) what += std::string(what.empty() ? "" : ", ") + "weights";
    if (e.mask.knots) what += std::string(what.empty() ? "" : ", ") + "knots";
    lines.push_back((what.empty() ? "nothing" : what) + ": muscle " + std::to_string(h.muscles[e.muscle].id) + " (" +
                    std::to_string(e.mask.num_control_points) + " control points, " + std::to_string(e.mask.num_knots) + " knots)");
  }
  return lines;
}

const char* ModelTypeWords(codec::BbaModelType t) {
  switch (t) {
    case codec::BbaModelType::kNone: return "none (the model travels elsewhere)";
    case codec::BbaModelType::kSkeleton: return "skeleton";
    case codec::BbaModelType::kSbm: return "complete Skin&Bones model (.sbm)";
  }
  return "unknown";
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Show what a .bba (or .fba) stream holds: header, model, masks, bits per frame."};
  std::string input;
  bool json = false, frames = false;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, false, "  bba_info walk.bba\n  bba_info walk.bba --frames\n  bba_info dance.fba --json");
  app.add_option("input", input, "stream: .bba, .mp4 (BBA or FBA track) or .fba")->required();
  app.add_flag("--json", json, "print JSON instead of text");
  app.add_flag("--frames", frames, "list every access unit (text mode)");
  // FBA-HOOK: options of the .fba path
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;
  // FBA-HOOK: .fba input dispatch
  if (Extension(input) == "fba" || (IsMp4Name(input) && IsFbaMp4File(input))) return RunFbaInfo({.tool = kTool, .input = input, .json = json, .frames = frames});

  auto in = ReadStreamFile(input);
  if (!in.ok()) return ReportError(kTool, in.error());
  const codec::BbaFile* file = &in->file;
  const bool mp4 = in->container == StreamContainer::kMp4;
  const codec::BbaHeader& h = file->header;
  nlohmann::json doc;
  doc["file"] = input;
  doc["bytes"] = in->bytes;  // the file as it is
  doc["container"] = mp4 ? "mp4" : "bba";
  if (!mp4) doc["container_version"] = file->container_version;
  doc["header"] = {{"version", h.version},
                   {"fps", h.frame_rate},
                   {"mode", h.mode == codec::BbaCodingMode::kDct ? "dct" : "predictive"},
                   {"q", h.quant},
                   {"intra_period", h.intra_period},
                   {"prediction_order", h.prediction_order},
                   {"entropy_coder", codec::EntropyCoderName(h.entropy_coder)},
                   {"bones", h.bones.size()},
                   {"muscles", h.muscles.size()}};
  doc["header"]["interpolation"] = codec::InterpolationName(h.interpolation);
  if (!h.bone_step_shift.empty()) doc["header"]["bone_step_shift"] = h.bone_step_shift;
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
  std::map<std::string, std::vector<std::string>> mask_words;
  std::map<int, std::string> bone_names;
  if (model.contains("skeleton"))
    for (const auto& b : model["skeleton"]) bone_names[b["id"].get<int>()] = b["name"].get<std::string>();
  for (const auto& u : file->units) {
    auto s = codec::InspectBbaUnit(h, u);
    if (!s.ok()) return ReportError(kTool, MakeError(s.error().code, input + ": frame " + std::to_string(u.frame_number) + ": " + s.error().message));
    bits += s->bits;
    nlohmann::json segment;  // the mode's own structure (bba_mode_codec.hpp: Inspect)
    if (s->segment) segment = {{"first_frame", u.frame_number}, {"frames", s->frames}};
    frames_total += s->frames;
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
      if (++masks[m] == 1) mask_words[m] = MaskWords(h, s->mask, bone_names);
    }
    units.push_back(std::move(ju));
  }
  const double duration = static_cast<double>(frames_total) / h.frame_rate;
  auto bone_names_of_model = [&bone_names](int id) { return bone_names.count(id) ? bone_names.at(id) : std::string(); };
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
  if (mp4) {
    std::printf("%s: %zu bytes, MP4 file, one BBA track, stream syntax version %u\n", input.c_str(), doc["bytes"].get<size_t>(), h.version);
  } else {
    std::printf("%s: %zu bytes, .bba container version %u, stream syntax version %u\n", input.c_str(), doc["bytes"].get<size_t>(),
                static_cast<unsigned>(file->container_version), h.version);
  }
  std::printf("  %s mode, Q %d, %.6g fps, intra every %u frames, prediction order %d\n",
              h.mode == codec::BbaCodingMode::kDct ? "DCT" : "predictive", h.quant, h.frame_rate, h.intra_period, h.prediction_order);
  if (h.entropy_coder == codec::BbaEntropyCoder::kRans) std::printf("  rANS entropy coder (SPEC.md §10, entropy_coder 1)\n");
  if (h.entropy_coder == codec::BbaEntropyCoder::kRansChained) {
    std::printf("  rANS entropy coder, states chained through intra periods (SPEC.md §10, entropy_coder 2)\n");
  }
  if (h.interpolation == codec::BbaInterpolation::kLinear) std::printf("  linear interpolation of dropped frames (SPEC.md §6.5)\n");
  std::printf("  %zu bones, %zu muscles\n", h.bones.size(), h.muscles.size());
  if (!h.bone_step_shift.empty()) {
    // SPEC.md §4.1: rotation, scale and scaleOrientation-angle steps of a bone times 2^shift
    std::string shifted;
    for (size_t b = 0; b < h.bone_step_shift.size(); ++b) {
      if (h.bone_step_shift[b] == 0) continue;
      const int id = h.bones[b].id;
      const auto name = bone_names_of_model(id);
      shifted += " " + (name.empty() ? "boneID " + std::to_string(id) : name) + " x" + std::to_string(1u << h.bone_step_shift[b]);
    }
    std::printf("  per-bone rotation/scale steps (lever allocation):%s\n", shifted.empty() ? " none coarsened" : shifted.c_str());
  }
  for (const auto& c : classes) {
    std::printf("  %-24s step %-12.6g intra %s  predicted %s\n", c["class"].get<std::string>().c_str(), c["qstep"].get<double>(),
                c["intra_range"].dump().c_str(), c["predicted_range"].dump().c_str());
  }
  std::printf("  model: %s, %zu bytes%s\n", ModelTypeWords(file->model.type), file->model.bytes.size(),
              model.contains("skeleton") ? (", " + std::to_string(model["skeleton"].size()) + " bones").c_str() : "");
  std::printf("  %zu access units for %zu frames (%.3f s): %zu intra; %.1f bits per unit; %.2f kbit/s (stream)\n",
              file->units.size(), frames_total, duration, intra, doc["summary"]["bits_per_unit"].get<double>(),
              doc["summary"]["stream_kbps"].get<double>());
  size_t mask_no = 0;
  for (const auto& [m, n] : masks) {
    std::printf("  frame mask %zu of %zu, used by %zu access unit(s):\n", ++mask_no, masks.size(), n);
    for (const auto& line : mask_words[m]) std::printf("    %s\n", line.c_str());
  }
  if (frames) {
    for (const auto& u : units) {
      std::string seg;
      if (u.contains("segment")) {
        seg = " segment of " + std::to_string(u["segment"]["frames"].get<int>()) + " frames from " +
              std::to_string(u["segment"]["first_frame"].get<long>());
      }
      std::printf("  frame %6u %s, key frame index %u, %6llu bits%s%s\n", u["frame"].get<uint32_t>(),
                  u["intra"].get<bool>() ? "intra    " : "predicted",
                  u["key_frame_index"].get<uint32_t>(), static_cast<unsigned long long>(u["bits"].get<uint64_t>()),
                  u["mask_repeat"].get<bool>() ? ", mask repeated" : "", seg.c_str());
    }
  }
  return kExitOk;
}
