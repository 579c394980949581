// sb_pose: pose a Skin&Bones model (glTF / .sbm / .bt / .wrl) and write the skin (.obj, .glb,
// .gltf) or its final weights (.csv).
//   sb_pose MODEL --time SECONDS [--animation I] -o OUT.obj|.glb
//   sb_pose MODEL --set "bone:ID.FIELD=VALUES" [--set ...] -o OUT.obj
//   sb_pose MODEL --stream IN.bba --frame N -o OUT.obj
//   sb_pose MODEL --stream IN.bba -o OUT.glb        (the model animated by the whole stream)
//   sb_pose MODEL --weights OUT.csv
//   sb_pose MODEL --set "bone:ID.position=X Y Z" --joints OUT.json   (IK: an end effector's target)
//   ... --joint-limits LIMITS.json   (anatomical joint models for the IK solver)
// --joints OUT.json (with any pose) writes every bone's world position and rotation.
// Without --time / --set / --stream the rest pose is written.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/registration.hpp"
#include "bonestream/scene/sb_pose.hpp"
#include "bonestream/scene/sb_validate.hpp"
#include "joints_json.hpp"
#include "command_line.hpp"
#include "model_loader.hpp"
#include "bonestream/scene/armature_bake.hpp"
#include "option_rules.hpp"
#include "output_plan.hpp"
#include "skeleton_match.hpp"
#include "fba_jobs.hpp"
#include "mp4_io.hpp"
#include "tool_common.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {
constexpr const char* kTool = "sb_pose";

Error Usage(const std::string& message) { return MakeError(ErrorCode::kInvalidArgument, message); }

// "1 2, 3" -> {1, 2, 3}; commas are white space as in VRML.
Result<std::vector<double>> ParseNumbers(const std::string& text, const std::string& spec) {
  std::string s = text;
  std::replace(s.begin(), s.end(), ',', ' ');
  std::vector<double> out;
  const char* p = s.c_str();
  while (*p) {
    while (*p == ' ' || *p == '\t') ++p;
    if (!*p) break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v)) return Usage("--set \"" + spec + "\": \"" + std::string(p) + "\" is not a number");
    out.push_back(v);
    p = end;
  }
  return out;
}

// Applies one --set "bone:ID.FIELD=VALUES" / "muscle:ID.FIELD=VALUES" to `m`.
// "bone:ID.position=X Y Z" adds an IK target for an end effector (ikChainPosition 2) instead.
Status ApplySet(scene::SBSkinnedModel* m, const std::string& spec, std::vector<std::pair<int, glm::dvec3>>* targets) {
  const auto colon = spec.find(':'), dot = spec.find('.'), eq = spec.find('=');
  if (colon == std::string::npos || dot == std::string::npos || eq == std::string::npos || !(colon < dot && dot < eq))
    return Usage("--set \"" + spec + "\": expected bone:ID.FIELD=VALUES or muscle:ID.FIELD=VALUES");
  const std::string kind = spec.substr(0, colon), id_text = spec.substr(colon + 1, dot - colon - 1);
  const std::string field = spec.substr(dot + 1, eq - dot - 1);
  if (id_text.empty() || id_text.find_first_not_of("0123456789") != std::string::npos || id_text.size() > 6)
    return Usage("--set \"" + spec + "\": \"" + id_text + "\" is not a bone / muscle ID");
  const int id = std::stoi(id_text);
  BS_ASSIGN_OR_RETURN(std::vector<double> v, ParseNumbers(spec.substr(eq + 1), spec));
  auto need = [&](size_t n) -> Status {
    if (v.size() != n)
      return Usage("--set \"" + spec + "\": " + field + " takes " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
    return Status::Ok();
  };
  if (kind == "bone") {
    const int b = m->BoneIndexOfId(id);
    if (b < 0) return Usage("--set \"" + spec + "\": the model has no bone with boneID " + std::to_string(id));
    scene::SBBone& bone = m->bones[static_cast<size_t>(b)];
    if (field == "position") {
      BS_RETURN_IF_ERROR(need(3));
      if (bone.ik_chain_position != scene::kIkEndEffector)
        return Usage("--set \"" + spec + "\": bone " + std::to_string(id) + " has ikChainPosition " +
                     std::to_string(bone.ik_chain_position) + "; position (an IK target) needs an end effector (2)");
      targets->push_back({b, {v[0], v[1], v[2]}});
      return Status::Ok();
    }
    if (field == "translation" || field == "center" || field == "scale") {
      BS_RETURN_IF_ERROR(need(3));
      glm::dvec3& f = field == "translation" ? bone.translation : field == "center" ? bone.center : bone.scale;
      f = {v[0], v[1], v[2]};
    } else if (field == "rotation" || field == "scaleOrientation") {
      BS_RETURN_IF_ERROR(need(4));
      (field == "rotation" ? bone.rotation : bone.scale_orientation) = {v[0], v[1], v[2], v[3]};
    } else {
      return Usage("--set \"" + spec + "\": bone field \"" + field +
                   "\" cannot be posed (translation, rotation, scale, scaleOrientation, center, position)");
    }
    return Status::Ok();
  }
  if (kind == "muscle") {
    const int mi = m->MuscleIndexOfId(id);
    if (mi < 0) return Usage("--set \"" + spec + "\": the model has no muscle with muscleID " + std::to_string(id));
    scene::SBMuscle& mu = m->muscles[static_cast<size_t>(mi)];
    if (!mu.muscle_curve) return Usage("--set \"" + spec + "\": muscle " + std::to_string(id) + " has no curve");
    scene::NurbsCurve& c = *mu.muscle_curve;
    if (field == "controlPoint") {
      if (v.size() % 4 != 0 || v.size() / 4 != c.control_point.size())
        return Usage("--set \"" + spec + "\": controlPoint takes " + std::to_string(c.control_point.size()) +
                     " points of x y z w (" + std::to_string(4 * c.control_point.size()) + " numbers), got " +
                     std::to_string(v.size()) + " numbers");
      for (size_t k = 0; k < c.control_point.size(); ++k) c.control_point[k] = {v[4 * k], v[4 * k + 1], v[4 * k + 2], v[4 * k + 3]};
    } else if (field == "weight") {
      BS_RETURN_IF_ERROR(need(c.control_point.size()));
      for (size_t k = 0; k < v.size(); ++k) c.control_point[k].w = v[k];
    } else if (field == "knot") {
      BS_RETURN_IF_ERROR(need(c.knot.size()));
      c.knot = v;
    } else {
      return Usage("--set \"" + spec + "\": muscle field \"" + field + "\" cannot be posed (controlPoint, weight, knot)");
    }
    return Status::Ok();
  }
  return Usage("--set \"" + spec + "\": \"" + kind + "\" is neither bone nor muscle");
}

std::string FormatObj(const scene::SBSkinnedModel& m, const std::vector<glm::dvec3>& positions) {
  std::string out = "# bonestream sb_pose: " + std::to_string(positions.size()) + " vertices\n";
  char buf[128];
  for (const auto& p : positions) {
    std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
    out += buf;
  }
  for (size_t s = 0; s < m.skin.size(); ++s) {
    out += "g " + (m.skin[s].name.empty() ? "shape" + std::to_string(s) : m.skin[s].name) + "\n";
    const auto& idx = m.skin[s].indices;
    for (size_t i = 0; i + 2 < idx.size(); i += 3) {
      std::snprintf(buf, sizeof buf, "f %d %d %d\n", idx[i] + 1, idx[i + 1] + 1, idx[i + 2] + 1);
      out += buf;
    }
  }
  return out;
}

std::string FormatWeights(const scene::SBSkinnedModel& m, const scene::SkinWeights& w) {
  std::string out = "vertex,boneID,weight\n";
  char buf[96];
  for (size_t v = 0; v < w.size(); ++v) {
    std::vector<std::pair<int, double>> row;
    for (const auto& inf : w[v])
      if (inf.weight != 0.0) row.push_back({m.bones[static_cast<size_t>(inf.bone)].bone_id, inf.weight});
    std::sort(row.begin(), row.end());
    for (const auto& [id, weight] : row) {
      std::snprintf(buf, sizeof buf, "%zu,%d,%.9g\n", v, id, weight);
      out += buf;
    }
  }
  return out;
}

// The stream that --time plays on a scene: the url of its first SBVCAnimation that lists the
// model, relative to the scene's folder ("" when the scene has none).
Result<std::string> SceneStreamPath(const LoadedModel& m, const std::string& scene_path) {
  for (const auto& a : m.scene_animations) {
    if (!a.animates_model) continue;
    for (const std::string& url : a.url) {
      if (url.rfind("od:", 0) == 0) continue;  // an object descriptor: no file of its own
      const std::string ext = Extension(url);
      if (ext == "fba")
        return MakeError(ErrorCode::kUnsupported, scene_path + ": SBVCAnimation url \"" + url +
                                                      "\": an .fba stream animates an FBA body, not a Skin&Bones model");
      if (ext != "bba") continue;
      const std::filesystem::path p(url);
      return p.is_absolute() ? url : (std::filesystem::path(scene_path).parent_path() / p).string();
    }
  }
  return std::string();
}

int Run(int argc, char** argv) {
  CLI::App app{"Pose a Skin&Bones model (glTF, .sbm, .bt, .wrl) and write the posed skin or its weights."};
  std::string input, output, weights_path, stream_path, joints_path, joint_limits;
  double time = 0.0;
  int animation = 0;
  long frame = -1;
  bool dqs = false;
  std::vector<std::string> sets;
  CommonOptions common;
  SetUpCommandLine(kTool, app, &common, true,
                   "  sb_pose model.glb --time 0.5 -o posed.obj\n"
                   "  sb_pose model.glb --set \"bone:3.rotation=0 0 1 0.5\" -o posed.glb\n"
                   "  sb_pose model.glb --stream clip.bba --frame 10 -o posed.obj\n"
                   "  sb_pose model.glb --weights weights.csv");
  app.add_option("model", input, "model: .gltf, .glb, .sbm, .bt, .wrl, .xmt, or a .bba with an embedded model (posed by its own frames)")->required();
  app.add_option("-o,--output", output, "posed skin: .obj, .glb or .gltf");
  auto* time_opt = app.add_option("--time", time, "pose at this time (seconds): the model's own animation, or the stream a scene's SBVCAnimation names");
  auto* anim_opt = app.add_option("--animation", animation, "which animation --time uses (0-based)")->check(CLI::NonNegativeNumber);
  auto* set_opt = app.add_option("--set", sets, "new field values: \"bone:ID.FIELD=VALUES\" or \"muscle:ID.FIELD=VALUES\"");
  auto* stream_opt = app.add_option("--stream", stream_path, "pose from a BBA stream (.bba, or an .mp4 BBA track; an .mp4 FBA track gives the body on the default H-Anim skeleton); bone IDs matched to the model");
  auto* frame_opt = app.add_option("--frame", frame,
                 "frame of --stream (0-based); without it a .glb / .gltf output gets the whole stream as an animation")
      ->check(CLI::NonNegativeNumber);
  std::string map = "ids";
  auto* map_opt = app.add_option("--map", map, "--stream: match stream bones to model bones by boneID (checked: names, rest offsets) or by name")
                      ->check(CLI::IsMember({"ids", "names"}));
  app.add_option("--weights", weights_path, "write the final normalized weights: vertex,boneID,weight (.csv)");
  app.add_option("--joints", joints_path, "write every bone's world position and rotation (.json), IK results included");
  app.add_option("--joint-limits", joint_limits, "anatomical joint models (.json, scene/README.md) the IK solver honours");
  auto* dqs_opt = app.add_flag("--dqs", dqs, "dual-quaternion skinning instead of linear blend skinning");
  time_opt->excludes(set_opt)->excludes(stream_opt);
  set_opt->excludes(stream_opt);
  if (const int code = ParseCommandLine(kTool, app, common, argc, argv); code >= 0) return code;
  OptionRules rules(kTool);
  rules.OnlyWith(anim_opt, time_opt->count() > 0, "it chooses the animation --time samples");
  rules.OnlyWith(frame_opt, stream_opt->count() > 0 || Extension(input) == "bba", "it picks a frame of --stream (or of a .bba model)");
  rules.OnlyWith(dqs_opt, !output.empty(), "it changes the posed skin (-o), not the weights");
  if (!rules.ok()) return rules.exit_code();
  if (map_opt->count() > 0 && stream_opt->count() == 0) return ReportError(kTool, Usage("--map does nothing for this run: it matches the bones of --stream"));
  if (output.empty() && weights_path.empty() && joints_path.empty())
    return ReportError(kTool, Usage("give -o OUT.obj|.glb|.gltf, --weights OUT.csv and/or --joints OUT.json"));
  const std::string out_ext = Extension(output);
  if (!output.empty() && out_ext != "obj" && out_ext != "glb" && out_ext != "gltf")
    return ReportError(kTool, Usage(output + ": the output must be .obj, .glb or .gltf"));

  OutputPlan plan(kTool);
  plan.set_no_overwrite(common.no_overwrite);
  plan.AddInput(input);
  plan.AddInput(stream_path);
  plan.AddOutput(output, "-o");
  plan.AddOutput(weights_path, "--weights");
  plan.AddInput(joint_limits);
  plan.AddOutput(joints_path, "--joints");
  if (Status st = plan.Check(); !st.ok()) return ReportError(kTool, st.error());
  auto loaded = LoadModel(input);
  if (!loaded.ok()) return ReportError(kTool, loaded.error());
  for (const auto& w : loaded->warnings) Warn(kTool, w);
  const scene::SBSkinnedModel& model = loaded->model;
  scene::PoseOptions po;
  po.method = dqs ? scene::SkinningMethod::kDualQuaternion : scene::SkinningMethod::kLinear;
  auto poser = scene::ModelPoser::Create(model, po);
  if (!poser.ok()) return ReportError(kTool, MakeError(poser.error().code, input + ": " + poser.error().message));
  for (const auto& w : poser->ik_warnings()) Warn(kTool, input + ": " + w);
  if (!joint_limits.empty()) {
    auto models = scene::ReadJointModels(joint_limits, poser->skeleton());
    if (!models.ok()) return ReportError(kTool, models.error());
    const Status st = poser->SetJointModels(std::move(models).value());
    if (!st.ok()) return ReportError(kTool, MakeError(st.error().code, joint_limits + ": " + st.error().message));
  }

  if (!weights_path.empty()) {
    const Status st = plan.Write(weights_path, FormatWeights(model, poser->weights()));
    if (!st.ok()) return ReportError(kTool, st.error());
  }
  if (output.empty() && joints_path.empty()) return plan.Commit(kTool);

  Result<scene::PosedModel> posed = Usage("no pose");
  std::string what = "rest pose";
  // --time on a scene (.bt / .wrl / .xmt) plays the stream its SBVCAnimation names.
  bool scene_stream = false;
  if (time_opt->count() > 0 && loaded->animations.empty()) {
    auto url = SceneStreamPath(*loaded, input);
    if (!url.ok()) return ReportError(kTool, url.error());
    if (!url->empty()) {
      if (!std::isfinite(time) || time < 0) return ReportError(kTool, Usage("--time must be finite and >= 0"));
      stream_path = *url;
      scene_stream = true;
    }
  }
  if (time_opt->count() > 0 && !scene_stream) {
    if (loaded->animations.empty())
      return ReportError(kTool, MakeError(ErrorCode::kUnsupported, input + ": the model has no animation for --time"));
    if (static_cast<size_t>(animation) >= loaded->animations.size())
      return ReportError(kTool, Usage(input + ": --animation " + std::to_string(animation) + " does not exist (the model has " +
                                      std::to_string(loaded->animations.size()) + ")"));
    if (!std::isfinite(time)) return ReportError(kTool, Usage("--time must be finite"));
    auto pose = scene::SampleGltfPose(model, loaded->animations[static_cast<size_t>(animation)], time);
    if (!pose.ok()) return ReportError(kTool, pose.error());
    posed = poser->PoseDeltas(*pose);
    what = "animation \"" + loaded->animations[static_cast<size_t>(animation)].name + "\" at " + std::to_string(time) + " s";
  } else if (!sets.empty()) {
    scene::SBSkinnedModel animated = model;
    std::vector<std::pair<int, glm::dvec3>> targets;
    for (const std::string& s : sets) {
      const Status st = ApplySet(&animated, s, &targets);
      if (!st.ok()) return ReportError(kTool, st.error());
    }
    posed = poser->PoseFields(animated, targets);
    what = std::to_string(sets.size()) + " field change(s)";
  } else if (stream_opt->count() == 0 && loaded->stream_motion) {  // MODEL is a .bba with an embedded model
    const scene::Motion& m = *loaded->stream_motion;
    if (frame < 0) {
      if (out_ext == "obj") return ReportError(kTool, Usage(input + ": a stream with an .obj output needs --frame N"));
      scene::GltfExportOptions o;
      o.binary = out_ext == "glb";
      o.animation_name = input;
      std::vector<std::string> warnings;
      auto bytes = scene::EncodeGltf(model, &m, o, &warnings);
      for (const auto& w : warnings) Warn(kTool, w);
      if (!bytes.ok()) return ReportError(kTool, bytes.error());
      if (Status st = plan.Write(output, *bytes); !st.ok()) return ReportError(kTool, st.error());
      return plan.Commit(kTool);
    }
    if (static_cast<size_t>(frame) >= m.frames.size())
      return ReportError(kTool, Usage(input + ": --frame " + std::to_string(frame) + " does not exist (the stream has " +
                                      std::to_string(m.frames.size()) + " frames)"));
    posed = poser->PoseDeltas(m.frames[static_cast<size_t>(frame)]);
    what = "frame " + std::to_string(frame) + " of its own stream";
  } else if (stream_opt->count() > 0 || scene_stream) {
    // a BBA stream, or an MP4 FBA track (the body animation on the default H-Anim body)
    auto clip = [&]() -> Result<scene::DecodedClip> {
      if (IsMp4Name(stream_path) && IsFbaMp4File(stream_path)) {
        BS_ASSIGN_OR_RETURN(std::vector<uint8_t> read, ReadFileBytes(stream_path));
        BS_ASSIGN_OR_RETURN(std::vector<uint8_t> fba, FbaBytesOf(std::move(read), stream_path));
        return DecodeFbaToClip(fba, stream_path);
      }
      BS_ASSIGN_OR_RETURN(codec::BbaFile file, ReadBbaOrMp4File(stream_path));
      auto decoded = DecodeBbaToClip(file);
      if (!decoded.ok()) return MakeError(decoded.error().code, stream_path + ": " + decoded.error().message);
      return decoded;
    }();
    if (!clip.ok()) return ReportError(kTool, clip.error());
    if (scene_stream) {  // the frame at --time, the last one past the end
      const double f = clip->motion.frame_time > 0 ? std::floor(time / clip->motion.frame_time + 0.5) : 0.0;
      frame = static_cast<long>(std::min(f, static_cast<double>(clip->motion.frames.empty() ? 0 : clip->motion.frames.size() - 1)));
    }
    // Stream bones -> model bones, after checking that the skeletons fit (skeleton_match.hpp).
    std::vector<std::string> match_warnings;
    // the stream's skeleton has the model's own transform baked in (armature_bake.hpp)
    const scene::ArmatureTransform armature = scene::ArmatureOf(model, nullptr);
    scene::Skeleton baked = SkeletonOf(model);
    scene::BakeArmature(armature, &baked, nullptr);
    auto match = MatchStreamToModel(clip->skeleton, baked, map == "names" ? BoneMapping::kNames : BoneMapping::kIds, &match_warnings);
    if (!match.ok()) return ReportError(kTool, MakeError(match.error().code, stream_path + " on " + input + ": " + match.error().message));
    for (const auto& w : match_warnings) Warn(kTool, stream_path + ": " + w);
    const std::vector<int>& model_bone = *match;
    // Stream values are relative to the registration of the stream's skeleton; a model with
    // another registration (a .bt carries the bind pose in its rest fields) gets them rebased.
    size_t rebased = 0;
    for (size_t i = 0; i < model_bone.size(); ++i)
      if (model_bone[i] >= 0 && !scene::SameRegistration(clip->skeleton.bones[i], baked.bones[static_cast<size_t>(model_bone[i])])) ++rebased;
    if (rebased > 0 && !Quiet())
      std::fprintf(stderr, "%s: %zu bone(s) of %s have another registration than the stream's skeleton: values rebased\n", kTool,
                   rebased, input.c_str());
    // the stream's mask per model bone: an IK chain end whose translation it carries is solved
    std::vector<codec::BoneMask> mask(model.bones.size(), 0);
    for (size_t i = 0; i < model_bone.size(); ++i)
      if (model_bone[i] >= 0) mask[static_cast<size_t>(model_bone[i])] = clip->skeleton.bones[i].animated;
    auto to_model = [&](const scene::Pose& values) {
      scene::Pose pose = scene::RestPose(baked);
      for (size_t i = 0; i < model_bone.size() && i < values.size(); ++i) {
        if (model_bone[i] < 0) continue;
        const scene::Bone& from = clip->skeleton.bones[i];
        const scene::Bone& to = baked.bones[static_cast<size_t>(model_bone[i])];
        pose[static_cast<size_t>(model_bone[i])] = scene::SameRegistration(from, to) ? values[i] : scene::RebaseBoneValues(from, values[i], to);
      }
      return scene::UnbakePose(armature, poser->skeleton(), std::move(pose));
    };
    if (frame < 0) {
      if (out_ext == "obj" || output.empty()) return ReportError(kTool, Usage("--stream with an .obj or --joints output needs --frame N"));
      scene::Motion motion;
      motion.frame_time = clip->motion.frame_time;
      for (const auto& f : clip->motion.frames) {
        auto solved = poser->SolveStreamPose(to_model(f), mask);  // IK chains as FK values
        if (!solved.ok()) return ReportError(kTool, solved.error());
        motion.frames.push_back(std::move(solved).value());
      }
      std::vector<std::string> warnings;
      scene::GltfExportOptions o;
      o.binary = out_ext == "glb";
      o.animation_name = stream_path;
      auto bytes = scene::EncodeGltf(model, &motion, o, &warnings);
      for (const auto& w : warnings) Warn(kTool, w);
      if (!bytes.ok()) return ReportError(kTool, bytes.error());
      const Status st = plan.Write(output, *bytes);
      if (!st.ok()) return ReportError(kTool, st.error());
      if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
      if (!Quiet()) std::fprintf(stderr, "%s: %s + %s -> %s: animated glTF, %zu frames\n", kTool, input.c_str(), stream_path.c_str(),
                   output.c_str(), motion.frames.size());
      return kExitOk;
    }
    if (static_cast<size_t>(frame) >= clip->motion.frames.size())
      return ReportError(kTool, Usage(stream_path + ": --frame " + std::to_string(frame) + " does not exist (the stream has " +
                                      std::to_string(clip->motion.frames.size()) + " frames)"));
    posed = poser->PoseStream(to_model(clip->motion.frames[static_cast<size_t>(frame)]), mask);
    what = "frame " + std::to_string(frame) + " of " + stream_path;
  } else {
    posed = poser->PoseDeltas(scene::RestPose(poser->skeleton()));
  }
  if (!posed.ok()) return ReportError(kTool, posed.error());
  if (!joints_path.empty()) {
    const Status js = plan.Write(joints_path, JointsJson(model, *posed).dump(2) + "\n");
    if (!js.ok()) return ReportError(kTool, js.error());
    for (const auto& [end, r] : posed->ik)
      if (!r.reached)
        Warn(kTool, "IK: the target of bone " + std::to_string(model.bones[static_cast<size_t>(end)].bone_id) + " is out of reach (" +
                        std::to_string(r.distance) + " away)");
    if (output.empty()) {
      if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
      if (!Quiet()) std::fprintf(stderr, "%s: %s (%s) -> %s: %zu bones\n", kTool, input.c_str(), what.c_str(), joints_path.c_str(),
                   posed->bone_world.size());
      return kExitOk;
    }
  }
  const Status st = out_ext == "obj" ? plan.Write(output, FormatObj(model, posed->positions))
                                     : scene::WritePosedGltf(plan.StagingPath(output), model, posed->positions, posed->normals);
  if (!st.ok()) return ReportError(kTool, st.error());
  if (const int rc = plan.Commit(kTool); rc != kExitOk) return rc;
  if (!Quiet()) std::fprintf(stderr, "%s: %s (%s) -> %s: %zu vertices\n", kTool, input.c_str(), what.c_str(), output.c_str(),
               posed->positions.size());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
