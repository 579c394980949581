// SBSkinnedModel (+ Motion) -> skinned glTF 2.0 / .glb; a posed skin -> static glTF.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/rotation.hpp"
#include "gltf_accessor.hpp"

namespace bonestream::scene {
namespace {

using gltf_internal::BufferBuilder;


bool EndsWithGlb(const std::string& path) {
  return path.size() >= 4 && (path.compare(path.size() - 4, 4, ".glb") == 0 || path.compare(path.size() - 4, 4, ".GLB") == 0);
}

std::vector<double> MatrixValues(const glm::dmat4& m) {
  std::vector<double> v(16);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) v[static_cast<size_t>(c * 4 + r)] = m[c][r];
  return v;
}

// Sets a node's TRS from transform fields; a non-identity center or scaleOrientation needs a
// matrix. Returns false when a matrix was used.
bool SetNodeTransform(tinygltf::Node* node, const TransformFields& f) {
  const bool trivial_center = f.center == glm::dvec3(0.0);
  const bool trivial_so = std::abs(std::abs(f.scale_orientation.w) - 1.0) < 1e-15 || f.scale == glm::dvec3(f.scale.x);
  if (!trivial_center || !trivial_so) {
    node->matrix = MatrixValues(ComposeTransform(f));
    return false;
  }
  if (f.translation != glm::dvec3(0.0)) node->translation = {f.translation.x, f.translation.y, f.translation.z};
  const glm::dquat q = glm::normalize(f.rotation);
  if (q != glm::dquat(1.0, 0.0, 0.0, 0.0)) node->rotation = {q.x, q.y, q.z, q.w};
  if (f.scale != glm::dvec3(1.0)) node->scale = {f.scale.x, f.scale.y, f.scale.z};
  return true;
}

int AddMaterial(tinygltf::Model* g, const SBMaterial& m) {
  tinygltf::Material mat;
  mat.name = m.name;
  mat.pbrMetallicRoughness.baseColorFactor = {m.diffuse_color.x, m.diffuse_color.y, m.diffuse_color.z,
                                              1.0 - m.transparency};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.emissiveFactor = {m.emissive_color.x, m.emissive_color.y, m.emissive_color.z};
  if (m.transparency > 0) mat.alphaMode = "BLEND";
  mat.doubleSided = true;
  g->materials.push_back(mat);
  return static_cast<int>(g->materials.size()) - 1;
}

std::vector<float> ToFloats(const std::vector<glm::dvec3>& v) {
  std::vector<float> out;
  out.reserve(v.size() * 3);
  for (const auto& p : v) {
    out.push_back(static_cast<float>(p.x));
    out.push_back(static_cast<float>(p.y));
    out.push_back(static_cast<float>(p.z));
  }
  return out;
}

std::vector<float> ToFloats(const std::vector<glm::dvec2>& v) {
  std::vector<float> out;
  out.reserve(v.size() * 2);
  for (const auto& p : v) {
    out.push_back(static_cast<float>(p.x));
    out.push_back(static_cast<float>(p.y));
  }
  return out;
}

// The mesh (one primitive per skin shape, shared vertex accessors) with extra attributes.
Result<int> AddSkinMesh(tinygltf::Model* g, BufferBuilder* bb, const SBSkinnedModel& model,
                        const std::vector<glm::dvec3>& positions, const std::vector<glm::dvec3>& normals,
                        const std::map<std::string, int>& extra_attributes) {
  const size_t nv = positions.size();
  for (size_t s = 0; s < model.skin.size(); ++s) {
    for (int32_t i : model.skin[s].indices) {
      if (i < 0 || static_cast<size_t>(i) >= nv)
        return MakeError(ErrorCode::kInvalidArgument, "skin shape " + std::to_string(s) + ": index " +
                                                          std::to_string(i) + " outside 0.." + std::to_string(nv) + "");
    }
  }
  std::map<std::string, int> attrs = extra_attributes;
  attrs["POSITION"] = bb->AddFloats(ToFloats(positions), TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  if (!normals.empty()) {
    std::vector<glm::dvec3> n = normals;
    for (auto& x : n) {
      const double len = glm::length(x);
      if (len > 0) x /= len;
    }
    attrs["NORMAL"] = bb->AddFloats(ToFloats(n), TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  }
  if (model.skin_texcoord.size() == nv && nv > 0) {
    attrs["TEXCOORD_0"] = bb->AddFloats(ToFloats(model.skin_texcoord), TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  }
  tinygltf::Mesh mesh;
  mesh.name = model.name.empty() ? "skin" : model.name;
  for (const SBSkinShape& shape : model.skin) {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes = attrs;
    std::vector<uint32_t> idx(shape.indices.begin(), shape.indices.end());
    prim.indices = bb->AddUint32(idx, TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    prim.material = AddMaterial(g, shape.material);
    mesh.primitives.push_back(prim);
  }
  g->meshes.push_back(mesh);
  return static_cast<int>(g->meshes.size()) - 1;
}

Result<std::vector<uint8_t>> Serialize(tinygltf::Model* g, bool binary) {
  g->asset.version = "2.0";
  g->asset.generator = "bonestream";
  if (g->buffers.empty()) g->buffers.emplace_back();
  std::ostringstream os;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(g, os, !binary, binary)) {
    return MakeError(ErrorCode::kIo, "glTF writer failed");
  }
  const std::string s = os.str();
  return std::vector<uint8_t>(s.begin(), s.end());
}

}  // namespace

Result<std::vector<uint8_t>> EncodeGltf(const SBSkinnedModel& model, const Motion* motion,
                                        const GltfExportOptions& options, std::vector<std::string>* warnings) {
  auto warn = [&](const std::string& w) {
    if (warnings) warnings->push_back(w);
  };
  const size_t nb = model.bones.size();
  const size_t nv = model.skin_coord.size();
  if (nb == 0) return MakeError(ErrorCode::kInvalidArgument, "glTF export: the model has no bones (glTF needs a joint)");
  for (size_t b = 0; b < nb; ++b) {
    const int p = model.bones[b].parent;
    if (p >= static_cast<int>(b) || p < -1)
      return MakeError(ErrorCode::kInvalidArgument, "glTF export: bone " + std::to_string(b) + " has parent " +
                                                        std::to_string(p) + " (parents must come first)");
  }
  if (!model.skin_normal.empty() && model.skin_normal.size() != nv)
    return MakeError(ErrorCode::kInvalidArgument, "glTF export: skinNormal count differs from skinCoord");
  if (!model.muscles.empty()) warn("glTF export: " + std::to_string(model.muscles.size()) + " muscles are not representable in glTF; dropped");
  if (!model.sites.empty()) warn("glTF export: " + std::to_string(model.sites.size()) + " sites dropped");
  if (!model.segments.empty()) warn("glTF export: " + std::to_string(model.segments.size()) + " segments dropped");

  // Per-vertex influences from the painted weights (bone index, weight), largest first.
  std::vector<std::vector<std::pair<int, double>>> infl(nv);
  bool plane_weights = false;
  for (size_t b = 0; b < nb; ++b) {
    const SBBone& bone = model.bones[b];
    if (!bone.section_position.empty()) plane_weights = true;
    if (bone.skin_coord_weight.size() != bone.skin_coord_index.size())
      return MakeError(ErrorCode::kInvalidArgument, "glTF export: bone " + std::to_string(b) +
                                                        " has unequal skinCoordIndex / skinCoordWeight counts");
    for (size_t k = 0; k < bone.skin_coord_index.size(); ++k) {
      const int32_t v = bone.skin_coord_index[k];
      if (v < 0 || static_cast<size_t>(v) >= nv)
        return MakeError(ErrorCode::kInvalidArgument, "glTF export: bone " + std::to_string(b) + " weights vertex " +
                                                          std::to_string(v) + " outside skinCoord");
      if (bone.skin_coord_weight[k] != 0.0) infl[static_cast<size_t>(v)].push_back({static_cast<int>(b), bone.skin_coord_weight[k]});
    }
  }
  if (plane_weights) warn("glTF export: plane-based (section) weights are not exported; only painted weights");
  size_t sets = 1, unweighted = 0;
  // Each vertex's weights as float32 summing to 1 (glTF 2.0 requires normalized weights; the
  // model's may be off by float rounding or painted unnormalized, as the SB node allows):
  // divided by their sum, the float rounding residue given to the largest (issue 10).
  std::vector<std::vector<float>> infl_f(nv);
  for (size_t v = 0; v < nv; ++v) {
    auto& list = infl[v];
    std::stable_sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    sets = std::max(sets, (list.size() + 3) / 4);
    if (list.empty()) ++unweighted;
    double sum = 0;
    for (const auto& inf : list) sum += inf.second;
    auto& wf = infl_f[v];
    for (const auto& inf : list) wf.push_back(static_cast<float>(sum > 0 ? inf.second / sum : inf.second));
    if (sum > 0 && !wf.empty()) {
      float rest = 0.0f;
      for (size_t k = 1; k < wf.size(); ++k) rest += wf[k];
      wf[0] = 1.0f - rest;
    }
  }

  tinygltf::Model g;
  BufferBuilder bb(&g);
  // Node 0: the model frame.
  tinygltf::Node root;
  root.name = model.name.empty() ? "model" : model.name;
  SetNodeTransform(&root, ModelTransformFields(model));
  root.extras = tinygltf::Value(tinygltf::Value::Object{{"bonestreamModel", tinygltf::Value(true)}});
  g.nodes.push_back(root);
  std::vector<bool> uses_matrix(nb, false);
  for (size_t b = 0; b < nb; ++b) {
    const SBBone& bone = model.bones[b];
    tinygltf::Node n;
    n.name = bone.name;
    uses_matrix[b] = !SetNodeTransform(&n, BoneTransformFields(bone));
    n.extras = tinygltf::Value(tinygltf::Value::Object{{"boneID", tinygltf::Value(static_cast<int>(bone.bone_id))},
                                                       {"rotationOrder", tinygltf::Value(static_cast<int>(bone.rotation_order))}});
    g.nodes.push_back(n);
    const int parent_node = bone.parent < 0 ? 0 : bone.parent + 1;
    g.nodes[static_cast<size_t>(parent_node)].children.push_back(static_cast<int>(b) + 1);
  }
  // The skin.
  const Skeleton skel = SkeletonOf(model);
  const std::vector<glm::dmat4> rest_world = WorldTransforms(skel, RestPose(skel));
  tinygltf::Skin skin;
  skin.name = "skeleton";
  std::vector<float> ibm;
  for (size_t b = 0; b < nb; ++b) {
    skin.joints.push_back(static_cast<int>(b) + 1);
    const glm::dmat4 m = model.bones[b].inverse_registration ? *model.bones[b].inverse_registration : glm::inverse(rest_world[b]);
    for (double x : MatrixValues(m)) ibm.push_back(static_cast<float>(x));
  }
  const int root_joint = static_cast<int>(nb);
  if (unweighted > 0) {  // unweighted vertices follow the model frame: the root as a joint
    skin.joints.push_back(0);
    for (double x : MatrixValues(glm::dmat4(1.0))) ibm.push_back(static_cast<float>(x));
  }
  if (skin.joints.size() > 65535) return MakeError(ErrorCode::kLimit, "glTF export: too many joints");
  skin.inverseBindMatrices = bb.AddFloats(ibm, TINYGLTF_TYPE_MAT4, 0, false);
  g.skins.push_back(skin);

  std::map<std::string, int> extra;
  if (nv > 0) {
    for (size_t s = 0; s < sets; ++s) {
      std::vector<uint16_t> joints(nv * 4, 0);
      std::vector<float> weights(nv * 4, 0.0f);
      for (size_t v = 0; v < nv; ++v) {
        const auto& list = infl[v];
        if (list.empty() && s == 0) {
          joints[v * 4] = static_cast<uint16_t>(root_joint);
          weights[v * 4] = 1.0f;
          continue;
        }
        for (size_t k = 0; k < 4 && s * 4 + k < list.size(); ++k) {
          joints[v * 4 + k] = static_cast<uint16_t>(list[s * 4 + k].first);
          weights[v * 4 + k] = infl_f[v][s * 4 + k];
        }
      }
      extra["JOINTS_" + std::to_string(s)] = bb.AddUint16(joints, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
      extra["WEIGHTS_" + std::to_string(s)] = bb.AddFloats(weights, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    }
  }
  std::vector<int> scene_nodes = {0};
  if (nv > 0 && !model.skin.empty()) {
    BS_ASSIGN_OR_RETURN(int mesh, AddSkinMesh(&g, &bb, model, model.skin_coord, model.skin_normal, extra));
    tinygltf::Node mn;
    mn.name = (model.name.empty() ? "model" : model.name) + "_skin";
    mn.mesh = mesh;
    mn.skin = 0;
    g.nodes.push_back(mn);
    scene_nodes.push_back(static_cast<int>(g.nodes.size()) - 1);
  }
  tinygltf::Scene scene;
  scene.name = model.name;
  scene.nodes = scene_nodes;
  g.scenes.push_back(scene);
  g.defaultScene = 0;

  if (motion && !motion->frames.empty()) {
    const size_t nf = motion->frames.size();
    for (size_t f = 0; f < nf; ++f) {
      if (motion->frames[f].size() != nb)
        return MakeError(ErrorCode::kInvalidArgument, "glTF export: motion frame " + std::to_string(f) + " has " +
                                                          std::to_string(motion->frames[f].size()) + " bones, the model " +
                                                          std::to_string(nb));
    }
    if (!(motion->frame_time > 0)) return MakeError(ErrorCode::kInvalidArgument, "glTF export: motion frame time is not positive");
    std::vector<float> times(nf);
    for (size_t f = 0; f < nf; ++f) times[f] = static_cast<float>(static_cast<double>(f) * motion->frame_time);
    const int input = bb.AddFloats(times, TINYGLTF_TYPE_SCALAR, 0, true);
    tinygltf::Animation anim;
    anim.name = options.animation_name;
    bool dropped_cso = false;
    for (size_t b = 0; b < nb; ++b) {
      bool groups[codec::kBoneGroups] = {false, false, false, false, false};
      for (size_t f = 0; f < nf; ++f)
        for (int c = 0; c < codec::kBoneComponents; ++c)
          if (motion->frames[f][b][static_cast<size_t>(c)] != 0.0) groups[codec::GroupOf(c)] = true;
      if (!groups[0] && !groups[1] && !groups[2] && !groups[3] && !groups[4]) continue;
      if (uses_matrix[b] || groups[codec::kGroupScaleOrientation] || groups[codec::kGroupCenter]) {
        dropped_cso = true;
        if (uses_matrix[b]) continue;
      }
      std::vector<float> tv, rv, sv;
      glm::dquat prev(1.0, 0.0, 0.0, 0.0);
      for (size_t f = 0; f < nf; ++f) {
        const TransformFields tf = AnimatedFields(skel.bones[b], motion->frames[f][b]);
        for (int i = 0; i < 3; ++i) {
          tv.push_back(static_cast<float>(tf.translation[i]));
          sv.push_back(static_cast<float>(tf.scale[i]));
        }
        glm::dquat q = glm::normalize(tf.rotation);
        if (f > 0 && glm::dot(q, prev) < 0) q = -q;
        prev = q;
        rv.insert(rv.end(), {static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z), static_cast<float>(q.w)});
      }
      auto add_channel = [&](const std::vector<float>& values, int type, const char* path) {
        tinygltf::AnimationSampler s;
        s.input = input;
        s.output = bb.AddFloats(values, type, 0, false);
        s.interpolation = "LINEAR";
        anim.samplers.push_back(s);
        tinygltf::AnimationChannel ch;
        ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
        ch.target_node = static_cast<int>(b) + 1;
        ch.target_path = path;
        anim.channels.push_back(ch);
      };
      if (groups[codec::kGroupTranslation]) add_channel(tv, TINYGLTF_TYPE_VEC3, "translation");
      if (groups[codec::kGroupRotation]) add_channel(rv, TINYGLTF_TYPE_VEC4, "rotation");
      if (groups[codec::kGroupScale]) add_channel(sv, TINYGLTF_TYPE_VEC3, "scale");
    }
    if (dropped_cso) warn("glTF export: center / scaleOrientation animation is not representable in glTF; dropped");
    if (!anim.channels.empty()) g.animations.push_back(anim);
  }
  if (options.animations) {
    for (const GltfAnimation& a : *options.animations) {
      tinygltf::Animation anim;
      anim.name = a.name;
      bool dropped = false;
      for (const GltfTrack& t : a.tracks) {
        if (t.bone < 0 || static_cast<size_t>(t.bone) >= nb)
          return MakeError(ErrorCode::kInvalidArgument, "glTF export: animation \"" + a.name + "\" names bone " +
                                                            std::to_string(t.bone) + " of " + std::to_string(nb));
        if (uses_matrix[static_cast<size_t>(t.bone)]) {
          dropped = true;
          continue;
        }
        const int comps = t.path == GltfPath::kRotation ? 4 : 3;
        const size_t per_key = t.interpolation == GltfInterpolation::kCubicSpline ? 3 : 1;
        if (t.times.empty() || t.values.size() != t.times.size() * per_key * static_cast<size_t>(comps))
          return MakeError(ErrorCode::kInvalidArgument, "glTF export: animation \"" + a.name + "\": malformed track");
        tinygltf::AnimationSampler s;
        s.input = bb.AddFloats(std::vector<float>(t.times.begin(), t.times.end()), TINYGLTF_TYPE_SCALAR, 0, true);
        s.output = bb.AddFloats(std::vector<float>(t.values.begin(), t.values.end()),
                                comps == 4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, 0, false);
        s.interpolation = t.interpolation == GltfInterpolation::kLinear ? "LINEAR"
                          : t.interpolation == GltfInterpolation::kStep ? "STEP" : "CUBICSPLINE";
        anim.samplers.push_back(s);
        tinygltf::AnimationChannel ch;
        ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
        ch.target_node = t.bone + 1;
        ch.target_path = t.path == GltfPath::kTranslation ? "translation" : t.path == GltfPath::kRotation ? "rotation" : "scale";
        anim.channels.push_back(ch);
      }
      if (dropped) warn("glTF export: animation \"" + a.name + "\": tracks on bones with a center / scaleOrientation dropped");
      if (!anim.channels.empty()) g.animations.push_back(anim);
    }
  }
  return Serialize(&g, options.binary);
}

Status WriteGltf(const std::string& path, const SBSkinnedModel& model, const Motion* motion,
                 std::vector<std::string>* warnings) {
  GltfExportOptions options;
  options.binary = EndsWithGlb(path);
  BS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, EncodeGltf(model, motion, options, warnings));
  return WriteFileAtomic(path, bytes);
}

Result<std::vector<uint8_t>> EncodePosedGltf(const SBSkinnedModel& model, const std::vector<glm::dvec3>& positions,
                                             const std::vector<glm::dvec3>& normals, bool binary) {
  if (positions.size() != model.skin_coord.size())
    return MakeError(ErrorCode::kInvalidArgument, "posed glTF: " + std::to_string(positions.size()) +
                                                      " positions for " + std::to_string(model.skin_coord.size()) +
                                                      " skin coordinates");
  if (!normals.empty() && normals.size() != positions.size())
    return MakeError(ErrorCode::kInvalidArgument, "posed glTF: normal count differs from position count");
  tinygltf::Model g;
  BufferBuilder bb(&g);
  BS_ASSIGN_OR_RETURN(int mesh, AddSkinMesh(&g, &bb, model, positions, normals, {}));
  tinygltf::Node n;
  n.name = model.name.empty() ? "posed" : model.name;
  n.mesh = mesh;
  g.nodes.push_back(n);
  tinygltf::Scene scene;
  scene.nodes = {0};
  g.scenes.push_back(scene);
  g.defaultScene = 0;
  return Serialize(&g, binary);
}

Status WritePosedGltf(const std::string& path, const SBSkinnedModel& model, const std::vector<glm::dvec3>& positions,
                      const std::vector<glm::dvec3>& normals) {
  BS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, EncodePosedGltf(model, positions, normals, EndsWithGlb(path)));
  return WriteFileAtomic(path, bytes);
}

}  // namespace bonestream::scene
