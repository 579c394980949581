// glTF 2.0 -> SBSkinnedModel + animations (decisions in gltf_io.hpp and scene/README.md).
#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/rotation.hpp"
#include "gltf_accessor.hpp"

namespace bonestream::scene {
namespace {

using gltf_internal::AccessorData;
using gltf_internal::ReadAccessor;

bool ExtrasBool(const tinygltf::Value& extras, const char* key) {
  if (!extras.IsObject() || !extras.Has(key)) return false;
  const tinygltf::Value& v = extras.Get(key);
  return v.IsBool() && v.Get<bool>();
}

int ExtrasInt(const tinygltf::Value& extras, const char* key, int fallback) {
  if (!extras.IsObject() || !extras.Has(key)) return fallback;
  const tinygltf::Value& v = extras.Get(key);
  if (!v.IsInt()) return fallback;
  return v.Get<int>();
}

// Images are not decoded (the model keeps only their uri).
bool SkipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

std::string NodeName(const tinygltf::Model& m, int node) {
  const std::string& n = m.nodes[static_cast<size_t>(node)].name;
  return n.empty() ? "node" + std::to_string(node) : n;
}

struct NodeTrs {
  glm::dvec3 t{0.0};
  glm::dquat r{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 s{1.0};
};

glm::dmat4 ComposeTrs(const NodeTrs& trs) {
  return glm::translate(glm::dmat4(1.0), trs.t) * glm::mat4_cast(trs.r) * glm::scale(glm::dmat4(1.0), trs.s);
}

// A node's local TRS; a `matrix` is decomposed (translation, column lengths as scale with the
// sign of the determinant on x, the normalized rest as rotation).
Result<NodeTrs> ReadNodeTrs(const tinygltf::Model& m, int node_index, const std::string& name,
                            std::vector<std::string>* warnings) {
  const tinygltf::Node& node = m.nodes[static_cast<size_t>(node_index)];
  const std::string where = name + ": node " + std::to_string(node_index) + " (" + NodeName(m, node_index) + ")";
  NodeTrs trs;
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) {
      return MakeError(ErrorCode::kCorrupt, where + ": matrix has " + std::to_string(node.matrix.size()) +
                                                " numbers, expected 16");
    }
    glm::dmat4 mat;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) mat[c][r] = node.matrix[static_cast<size_t>(c * 4 + r)];
    trs.t = glm::dvec3(mat[3]);
    glm::dmat3 rs(mat);
    for (int c = 0; c < 3; ++c) trs.s[c] = glm::length(rs[c]);
    if (glm::determinant(rs) < 0) trs.s.x = -trs.s.x;
    if (trs.s.x == 0 || trs.s.y == 0 || trs.s.z == 0) {
      return MakeError(ErrorCode::kUnsupported, where + ": matrix has a zero scale");
    }
    glm::dmat3 rot;
    for (int c = 0; c < 3; ++c) rot[c] = rs[c] / trs.s[c];
    trs.r = glm::normalize(glm::quat_cast(rot));
    const glm::dmat4 back = ComposeTrs(trs);
    double err = 0.0, mag = 1e-12;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) {
        err = std::max(err, std::abs(back[c][r] - mat[c][r]));
        mag = std::max(mag, std::abs(mat[c][r]));
      }
    if (err > 1e-6 * mag && warnings) {
      warnings->push_back(where + ": matrix is not a pure translation * rotation * scale (shear or "
                                  "projection, max error " + std::to_string(err) + "); imported as the nearest TRS");
    }
    return trs;
  }
  if (!node.translation.empty()) {
    if (node.translation.size() != 3)
      return MakeError(ErrorCode::kCorrupt, where + ": translation has " + std::to_string(node.translation.size()) +
                                                " numbers, expected 3");
    trs.t = {node.translation[0], node.translation[1], node.translation[2]};
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4)
      return MakeError(ErrorCode::kCorrupt, where + ": rotation has " + std::to_string(node.rotation.size()) +
                                                " numbers, expected 4");
    const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    const double len = glm::length(q);
    if (!(len > 1e-12) || !std::isfinite(len))
      return MakeError(ErrorCode::kCorrupt, where + ": rotation quaternion has length " + std::to_string(len));
    trs.r = q / len;
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3)
      return MakeError(ErrorCode::kCorrupt, where + ": scale has " + std::to_string(node.scale.size()) +
                                                " numbers, expected 3");
    trs.s = {node.scale[0], node.scale[1], node.scale[2]};
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(trs.t[i]) || !std::isfinite(trs.s[i]))
      return MakeError(ErrorCode::kCorrupt, where + ": translation or scale is not finite");
  }
  return trs;
}

SBMaterial ReadMaterial(const tinygltf::Model& m, int index) {
  SBMaterial out;
  if (index < 0 || static_cast<size_t>(index) >= m.materials.size()) return out;
  const tinygltf::Material& mat = m.materials[static_cast<size_t>(index)];
  out.name = mat.name;
  const auto& base = mat.pbrMetallicRoughness.baseColorFactor;
  if (base.size() >= 3) out.diffuse_color = {base[0], base[1], base[2]};
  if (base.size() >= 4) out.transparency = 1.0 - base[3];
  if (mat.emissiveFactor.size() >= 3) out.emissive_color = {mat.emissiveFactor[0], mat.emissiveFactor[1], mat.emissiveFactor[2]};
  const int tex = mat.pbrMetallicRoughness.baseColorTexture.index;
  if (tex >= 0 && static_cast<size_t>(tex) < m.textures.size()) {
    const int src = m.textures[static_cast<size_t>(tex)].source;
    if (src >= 0 && static_cast<size_t>(src) < m.images.size()) {
      const tinygltf::Image& img = m.images[static_cast<size_t>(src)];
      out.texture_url = img.uri.empty() ? img.name : img.uri;
      if (out.texture_url.rfind("data:", 0) == 0) out.texture_url.clear();  // embedded: not kept
    }
  }
  return out;
}

struct Influence {
  int joint;
  double weight;
};

Result<GltfAnimation> ReadAnimation(const tinygltf::Model& m, size_t anim_index, const std::vector<int>& bone_of_node,
                                    const std::string& name, std::vector<std::string>* warnings) {
  const tinygltf::Animation& a = m.animations[anim_index];
  const std::string where = name + ": animation " + std::to_string(anim_index);
  GltfAnimation out;
  out.name = a.name.empty() ? "animation" + std::to_string(anim_index) : a.name;
  std::set<int> skipped_nodes;
  bool skipped_weights = false;
  for (size_t ci = 0; ci < a.channels.size(); ++ci) {
    const tinygltf::AnimationChannel& ch = a.channels[ci];
    const std::string cw = where + " channel " + std::to_string(ci);
    if (ch.target_node < 0 || static_cast<size_t>(ch.target_node) >= m.nodes.size()) {
      // glTF allows a channel without a node (an extension may define the target): ignore it.
      skipped_nodes.insert(ch.target_node);
      continue;
    }
    GltfTrack track;
    if (ch.target_path == "translation") {
      track.path = GltfPath::kTranslation;
    } else if (ch.target_path == "rotation") {
      track.path = GltfPath::kRotation;
    } else if (ch.target_path == "scale") {
      track.path = GltfPath::kScale;
    } else if (ch.target_path == "weights") {
      skipped_weights = true;
      continue;
    } else {
      return MakeError(ErrorCode::kCorrupt, cw + ": unknown target path \"" + ch.target_path + "\"");
    }
    const int bone = bone_of_node[static_cast<size_t>(ch.target_node)];
    if (bone < 0) {
      skipped_nodes.insert(ch.target_node);
      continue;
    }
    track.bone = bone;
    if (ch.sampler < 0 || static_cast<size_t>(ch.sampler) >= a.samplers.size()) {
      return MakeError(ErrorCode::kCorrupt, cw + ": sampler " + std::to_string(ch.sampler) + " does not exist");
    }
    const tinygltf::AnimationSampler& s = a.samplers[static_cast<size_t>(ch.sampler)];
    if (s.interpolation == "LINEAR" || s.interpolation.empty()) {
      track.interpolation = GltfInterpolation::kLinear;
    } else if (s.interpolation == "STEP") {
      track.interpolation = GltfInterpolation::kStep;
    } else if (s.interpolation == "CUBICSPLINE") {
      track.interpolation = GltfInterpolation::kCubicSpline;
    } else {
      return MakeError(ErrorCode::kCorrupt, cw + ": unknown interpolation \"" + s.interpolation + "\"");
    }
    BS_ASSIGN_OR_RETURN(AccessorData in, ReadAccessor(m, s.input, cw + " input"));
    if (in.components != 1) return MakeError(ErrorCode::kCorrupt, cw + ": input accessor is not SCALAR");
    if (in.count == 0) return MakeError(ErrorCode::kCorrupt, cw + ": input accessor has no keys");
    for (size_t k = 0; k < in.count; ++k) {
      if (!std::isfinite(in.values[k]))
        return MakeError(ErrorCode::kCorrupt, cw + ": key time " + std::to_string(k) + " is not finite");
      if (k > 0 && !(in.values[k] > in.values[k - 1]))
        return MakeError(ErrorCode::kCorrupt, cw + ": key times do not increase at key " + std::to_string(k) + " (" +
                                                  std::to_string(in.values[k - 1]) + " then " +
                                                  std::to_string(in.values[k]) + ")");
    }
    const int want = track.path == GltfPath::kRotation ? 4 : 3;
    BS_ASSIGN_OR_RETURN(AccessorData outv,
                        ReadAccessor(m, s.output, cw + " output", track.path == GltfPath::kRotation));
    if (outv.components != want)
      return MakeError(ErrorCode::kCorrupt, cw + ": output has " + std::to_string(outv.components) +
                                                " components, expected " + std::to_string(want));
    const size_t per_key = track.interpolation == GltfInterpolation::kCubicSpline ? 3 : 1;
    if (outv.count != in.count * per_key)
      return MakeError(ErrorCode::kCorrupt, cw + ": output has " + std::to_string(outv.count) + " elements for " +
                                                std::to_string(in.count) + " keys, expected " +
                                                std::to_string(in.count * per_key));
    for (double v : outv.values)
      if (!std::isfinite(v)) return MakeError(ErrorCode::kCorrupt, cw + ": output value is not finite");
    track.times = std::move(in.values);
    track.values = std::move(outv.values);
    out.tracks.push_back(std::move(track));
  }
  if (warnings) {
    if (!skipped_nodes.empty()) {
      std::string list;
      for (int n : skipped_nodes) list += (list.empty() ? "" : ", ") + std::to_string(n);
      warnings->push_back(where + ": channels on nodes that are not bones were dropped (nodes " + list + ")");
    }
    if (skipped_weights) warnings->push_back(where + ": morph-target \"weights\" channels were dropped");
  }
  return out;
}

}  // namespace

Result<GltfScene> ParseGltf(const std::vector<uint8_t>& bytes, const std::string& name, const std::string& base_dir,
                            const GltfImportOptions& options) {
  if (bytes.size() > static_cast<size_t>(UINT_MAX)) {
    return MakeError(ErrorCode::kLimit, name + ": file too large for the glTF reader");
  }
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&SkipImage, nullptr);
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = bytes.size() >= 4 && bytes[0] == 'g' && bytes[1] == 'l' && bytes[2] == 'T' && bytes[3] == 'F';
  bool ok;
  if (binary) {
    ok = loader.LoadBinaryFromMemory(&m, &err, &warn, bytes.data(), static_cast<unsigned int>(bytes.size()), base_dir);
  } else {
    const std::string text(bytes.begin(), bytes.end());
    ok = loader.LoadASCIIFromString(&m, &err, &warn, text.c_str(), static_cast<unsigned int>(text.size()), base_dir);
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    return MakeError(ErrorCode::kParse, name + ": not a valid glTF 2.0 " + std::string(binary ? "binary" : "JSON") +
                                            " file: " + (err.empty() ? "unknown error" : err));
  }
  GltfScene scene;
  std::vector<std::string>& warnings = scene.warnings;
  if (!warn.empty()) {
    while (!warn.empty() && warn.back() == '\n') warn.pop_back();
    warnings.push_back(name + ": " + warn);
  }

  const size_t num_nodes = m.nodes.size();
  // Parents from the children lists.
  std::vector<int> parent(num_nodes, -1);
  for (size_t i = 0; i < num_nodes; ++i) {
    for (int c : m.nodes[i].children) {
      if (c < 0 || static_cast<size_t>(c) >= num_nodes)
        return MakeError(ErrorCode::kCorrupt, name + ": node " + std::to_string(i) + " has child " +
                                                  std::to_string(c) + " which does not exist");
      if (parent[static_cast<size_t>(c)] != -1 || static_cast<size_t>(c) == i)
        return MakeError(ErrorCode::kCorrupt, name + ": node " + std::to_string(c) + " has more than one parent");
      parent[static_cast<size_t>(c)] = static_cast<int>(i);
    }
  }
  for (size_t i = 0; i < num_nodes; ++i) {  // cycles
    int p = parent[i];
    for (size_t steps = 0; p != -1; ++steps) {
      if (steps > num_nodes || static_cast<size_t>(p) == i)
        return MakeError(ErrorCode::kCorrupt, name + ": node " + std::to_string(i) + " is its own ancestor");
      p = parent[static_cast<size_t>(p)];
    }
  }

  // The skin: of the first node with a mesh and a skin.
  int skin_index = -1;
  for (size_t i = 0; i < num_nodes && skin_index < 0; ++i) {
    const tinygltf::Node& n = m.nodes[i];
    if (n.mesh >= 0 && n.skin >= 0) skin_index = n.skin;
  }
  if (skin_index < 0) {
    return MakeError(ErrorCode::kUnsupported, name + ": no skinned mesh (no node has both a mesh and a skin)");
  }
  if (static_cast<size_t>(skin_index) >= m.skins.size())
    return MakeError(ErrorCode::kCorrupt, name + ": skin " + std::to_string(skin_index) + " does not exist");
  const tinygltf::Skin& skin = m.skins[static_cast<size_t>(skin_index)];
  const size_t num_joints = skin.joints.size();
  if (num_joints == 0) return MakeError(ErrorCode::kCorrupt, name + ": skin " + std::to_string(skin_index) + " has no joints");
  std::vector<int> joint_of_node(num_nodes, -1);
  for (size_t j = 0; j < num_joints; ++j) {
    const int n = skin.joints[j];
    if (n < 0 || static_cast<size_t>(n) >= num_nodes)
      return MakeError(ErrorCode::kCorrupt, name + ": skin joint " + std::to_string(j) + " names node " +
                                                std::to_string(n) + " which does not exist");
    if (joint_of_node[static_cast<size_t>(n)] != -1)
      return MakeError(ErrorCode::kCorrupt, name + ": node " + std::to_string(n) + " is listed twice as a joint");
    joint_of_node[static_cast<size_t>(n)] = static_cast<int>(j);
  }
  // Bone set: joints + their ancestors.
  std::vector<bool> is_bone(num_nodes, false);
  for (int n : skin.joints) {
    for (int p = n; p != -1 && !is_bone[static_cast<size_t>(p)]; p = parent[static_cast<size_t>(p)]) is_bone[static_cast<size_t>(p)] = true;
  }
  // A root written by EncodeGltf for the SBSkinnedModel frame (extras "bonestreamModel")
  // becomes the model transform instead of a bone.
  int model_root = -1;
  for (size_t i = 0; i < num_nodes && model_root < 0; ++i) {
    if (parent[i] == -1 && is_bone[i] && joint_of_node[i] < 0 && ExtrasBool(m.nodes[i].extras, "bonestreamModel")) {
      model_root = static_cast<int>(i);
      is_bone[i] = false;
      for (int c : m.nodes[i].children) parent[static_cast<size_t>(c)] = -1;
    }
  }
  std::vector<int> id_of_node(num_nodes, -1);
  int next_id = static_cast<int>(num_joints);
  size_t num_bones = 0;
  for (size_t i = 0; i < num_nodes; ++i) {
    if (!is_bone[i]) continue;
    ++num_bones;
    id_of_node[i] = joint_of_node[i] >= 0 ? joint_of_node[i] : next_id++;
  }
  if (num_bones > static_cast<size_t>(codec::kMaxIdCount)) {
    return MakeError(ErrorCode::kOutOfRange, name + ": " + std::to_string(num_bones) +
                                                 " bones (joints and their ancestors); SB allows at most 1024");
  }
  {  // boneIDs from node extras (written by EncodeGltf) when every bone has a distinct one
    std::vector<int> ids(num_nodes, -1);
    std::set<int> seen;
    bool all = true;
    for (size_t i = 0; i < num_nodes && all; ++i) {
      if (!is_bone[i]) continue;
      const int id = ExtrasInt(m.nodes[i].extras, "boneID", -1);
      if (id < 0 || id > codec::kMaxBoneId || !seen.insert(id).second) all = false;
      ids[i] = id;
    }
    if (all) id_of_node = ids;
  }
  // Depth-first, parents first, node order among roots and children order below.
  std::vector<int> order;
  std::vector<int> stack;
  for (size_t i = num_nodes; i-- > 0;) {
    if (parent[i] == -1 && is_bone[i]) stack.push_back(static_cast<int>(i));
  }
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    order.push_back(n);
    const auto& ch = m.nodes[static_cast<size_t>(n)].children;
    for (size_t k = ch.size(); k-- > 0;) {
      if (is_bone[static_cast<size_t>(ch[k])]) stack.push_back(ch[k]);
    }
  }
  std::vector<int> bone_of_node(num_nodes, -1);
  for (size_t b = 0; b < order.size(); ++b) bone_of_node[static_cast<size_t>(order[b])] = static_cast<int>(b);

  // Inverse bind matrices.
  std::vector<glm::dmat4> ibm(num_joints, glm::dmat4(1.0));
  if (skin.inverseBindMatrices >= 0) {
    BS_ASSIGN_OR_RETURN(AccessorData d, ReadAccessor(m, skin.inverseBindMatrices, name + ": skin inverseBindMatrices"));
    if (d.components != 16) return MakeError(ErrorCode::kCorrupt, name + ": inverseBindMatrices is not MAT4");
    if (d.count < num_joints)
      return MakeError(ErrorCode::kCorrupt, name + ": " + std::to_string(d.count) + " inverse bind matrices for " +
                                                std::to_string(num_joints) + " joints");
    for (size_t j = 0; j < num_joints; ++j)
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) ibm[j][c][r] = d.values[j * 16 + static_cast<size_t>(c * 4 + r)];
  }

  SBSkinnedModel& model = scene.model;
  model.bones.resize(order.size());
  for (size_t b = 0; b < order.size(); ++b) {
    const int n = order[b];
    SBBone& bone = model.bones[b];
    bone.name = NodeName(m, n);
    bone.parent = parent[static_cast<size_t>(n)] == -1 ? -1 : bone_of_node[static_cast<size_t>(parent[static_cast<size_t>(n)])];
    bone.bone_id = id_of_node[static_cast<size_t>(n)];
    BS_ASSIGN_OR_RETURN(NodeTrs trs, ReadNodeTrs(m, n, name, &warnings));
    bone.translation = trs.t;
    bone.rotation = QuatToAxisAngle(trs.r);
    bone.scale = trs.s;
    const int order_code = ExtrasInt(m.nodes[static_cast<size_t>(n)].extras, "rotationOrder", 0);
    bone.rotation_order = order_code >= 0 && order_code < kRotationOrderCount ? order_code : 0;
    if (joint_of_node[static_cast<size_t>(n)] >= 0) bone.inverse_registration = ibm[static_cast<size_t>(joint_of_node[static_cast<size_t>(n)])];
  }
  for (size_t b = 0; b < order.size(); ++b) {  // endpoint: the first child bone's offset
    for (int c : m.nodes[static_cast<size_t>(order[b])].children) {
      const int cb = bone_of_node[static_cast<size_t>(c)];
      if (cb < 0) continue;
      if (glm::length(model.bones[static_cast<size_t>(cb)].translation) > 0) model.bones[b].endpoint = model.bones[static_cast<size_t>(cb)].translation;
      break;
    }
  }

  if (model_root >= 0) {
    BS_ASSIGN_OR_RETURN(NodeTrs trs, ReadNodeTrs(m, model_root, name, &warnings));
    model.translation = trs.t;
    model.rotation = QuatToAxisAngle(trs.r);
    model.scale = trs.s;
    model.name = m.nodes[static_cast<size_t>(model_root)].name;
  }

  // Skin geometry.
  std::vector<std::vector<Influence>> influences;
  bool all_normals = true, all_texcoords = true;
  std::vector<glm::dvec3> normals;
  std::vector<glm::dvec2> texcoords;
  bool dropped_negative = false;
  std::map<std::map<std::string, int>, std::pair<size_t, size_t>> shared_vertices;
  for (size_t ni = 0; ni < num_nodes; ++ni) {
    const tinygltf::Node& node = m.nodes[ni];
    if (node.mesh < 0) continue;
    if (static_cast<size_t>(node.mesh) >= m.meshes.size())
      return MakeError(ErrorCode::kCorrupt, name + ": node " + std::to_string(ni) + " names mesh " +
                                                std::to_string(node.mesh) + " which does not exist");
    if (node.skin != skin_index) {
      warnings.push_back(name + ": node " + std::to_string(ni) + " (" + NodeName(m, static_cast<int>(ni)) +
                         "): mesh " + std::to_string(node.mesh) +
                         (node.skin < 0 ? " is not skinned" : " uses another skin") + "; skipped");
      continue;
    }
    if (model.name.empty()) model.name = node.name;
    const tinygltf::Mesh& mesh = m.meshes[static_cast<size_t>(node.mesh)];
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = mesh.primitives[pi];
      const std::string pw = name + ": mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(pi);
      if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) {
        warnings.push_back(pw + ": mode " + std::to_string(prim.mode) + " is not triangles; skipped");
        continue;
      }
      const auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) return MakeError(ErrorCode::kCorrupt, pw + ": no POSITION attribute");
      size_t base = model.skin_coord.size(), nv = 0;
      // Primitives with the very same attribute accessors share their vertices.
      if (const auto shared = shared_vertices.find(prim.attributes); shared != shared_vertices.end()) {
        base = shared->second.first;
        nv = shared->second.second;
      } else {
      BS_ASSIGN_OR_RETURN(AccessorData pos, ReadAccessor(m, pos_it->second, pw + " POSITION"));
      if (pos.components != 3) return MakeError(ErrorCode::kCorrupt, pw + ": POSITION is not VEC3");
      nv = pos.count;
      shared_vertices[prim.attributes] = {base, nv};
      if (base + nv > static_cast<size_t>(INT32_MAX))
        return MakeError(ErrorCode::kLimit, pw + ": too many vertices");
      for (size_t v = 0; v < nv; ++v) model.skin_coord.emplace_back(pos.values[3 * v], pos.values[3 * v + 1], pos.values[3 * v + 2]);
      if (const auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) {
        BS_ASSIGN_OR_RETURN(AccessorData d, ReadAccessor(m, it->second, pw + " NORMAL"));
        if (d.components != 3 || d.count != nv)
          return MakeError(ErrorCode::kCorrupt, pw + ": NORMAL is not VEC3 with one element per vertex");
        for (size_t v = 0; v < nv; ++v) normals.emplace_back(d.values[3 * v], d.values[3 * v + 1], d.values[3 * v + 2]);
      } else {
        all_normals = false;
      }
      if (const auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end()) {
        BS_ASSIGN_OR_RETURN(AccessorData d, ReadAccessor(m, it->second, pw + " TEXCOORD_0"));
        if (d.components != 2 || d.count != nv)
          return MakeError(ErrorCode::kCorrupt, pw + ": TEXCOORD_0 is not VEC2 with one element per vertex");
        for (size_t v = 0; v < nv; ++v) texcoords.emplace_back(d.values[2 * v], d.values[2 * v + 1]);
      } else {
        all_texcoords = false;
      }
      influences.resize(base + nv);
      for (int set = 0;; ++set) {
        const auto jt = prim.attributes.find("JOINTS_" + std::to_string(set));
        const auto wt = prim.attributes.find("WEIGHTS_" + std::to_string(set));
        if (jt == prim.attributes.end() && wt == prim.attributes.end()) break;
        if (jt == prim.attributes.end() || wt == prim.attributes.end())
          return MakeError(ErrorCode::kCorrupt, pw + ": JOINTS_" + std::to_string(set) + " and WEIGHTS_" +
                                                    std::to_string(set) + " must come together");
        const std::string sw = pw + " JOINTS_" + std::to_string(set);
        const int jtype = jt->second >= 0 && static_cast<size_t>(jt->second) < m.accessors.size()
                              ? m.accessors[static_cast<size_t>(jt->second)].componentType : -1;
        if (jtype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && jtype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)
          return MakeError(ErrorCode::kCorrupt, sw + ": must be an unsigned byte or short accessor");
        BS_ASSIGN_OR_RETURN(AccessorData jd, ReadAccessor(m, jt->second, sw));
        BS_ASSIGN_OR_RETURN(AccessorData wd, ReadAccessor(m, wt->second, pw + " WEIGHTS_" + std::to_string(set), true));
        if (jd.components != 4 || wd.components != 4 || jd.count != nv || wd.count != nv)
          return MakeError(ErrorCode::kCorrupt, sw + " / WEIGHTS: expected VEC4 with one element per vertex");
        for (size_t v = 0; v < nv; ++v) {
          for (int k = 0; k < 4; ++k) {
            const double w = wd.values[4 * v + static_cast<size_t>(k)];
            if (!std::isfinite(w)) return MakeError(ErrorCode::kCorrupt, sw + ": weight of vertex " + std::to_string(v) + " is not finite");
            if (w == 0.0) continue;
            if (w < 0.0) {
              dropped_negative = true;
              continue;
            }
            const double jv = jd.values[4 * v + static_cast<size_t>(k)];
            if (jv >= static_cast<double>(num_joints))
              return MakeError(ErrorCode::kCorrupt, sw + ": vertex " + std::to_string(v) + " names joint " +
                                                        std::to_string(static_cast<long>(jv)) + " of a skin with " +
                                                        std::to_string(num_joints) + " joints");
            const int joint = static_cast<int>(jv);
            auto& list = influences[base + v];
            auto same = std::find_if(list.begin(), list.end(), [&](const Influence& x) { return x.joint == joint; });
            if (same != list.end()) {
              same->weight += w;
            } else {
              list.push_back({joint, w});
            }
          }
        }
      }
      }  // new vertices
      SBSkinShape shape;
      shape.name = mesh.name.empty() ? "mesh" + std::to_string(node.mesh) : mesh.name;
      if (mesh.primitives.size() > 1) shape.name += "_" + std::to_string(pi);
      shape.material = ReadMaterial(m, prim.material);
      if (prim.indices >= 0) {
        BS_ASSIGN_OR_RETURN(AccessorData id, ReadAccessor(m, prim.indices, pw + " indices"));
        const int itype = m.accessors[static_cast<size_t>(prim.indices)].componentType;
        if (id.components != 1 || (itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                                   itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                                   itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
          return MakeError(ErrorCode::kCorrupt, pw + ": indices must be an unsigned integer SCALAR accessor");
        if (id.count % 3 != 0)
          return MakeError(ErrorCode::kCorrupt, pw + ": " + std::to_string(id.count) + " indices is not a multiple of 3");
        shape.indices.reserve(id.count);
        for (size_t k = 0; k < id.count; ++k) {
          if (id.values[k] >= static_cast<double>(nv))
            return MakeError(ErrorCode::kCorrupt, pw + ": index " + std::to_string(k) + " = " +
                                                      std::to_string(static_cast<long>(id.values[k])) + " >= vertex count " +
                                                      std::to_string(nv));
          shape.indices.push_back(static_cast<int32_t>(base + static_cast<size_t>(id.values[k])));
        }
      } else {
        if (nv % 3 != 0)
          return MakeError(ErrorCode::kCorrupt, pw + ": " + std::to_string(nv) + " unindexed vertices is not a multiple of 3");
        for (size_t k = 0; k < nv; ++k) shape.indices.push_back(static_cast<int32_t>(base + k));
      }
      if (!prim.targets.empty()) warnings.push_back(pw + ": morph targets are not supported; ignored");
      model.skin.push_back(std::move(shape));
    }
  }
  if (model.name.empty()) model.name = m.scenes.empty() ? "" : m.scenes[0].name;
  if (all_normals) {
    model.skin_normal = std::move(normals);
  } else if (!normals.empty()) {
    warnings.push_back(name + ": some primitives have no NORMAL; normals dropped");
  }
  if (all_texcoords) {
    model.skin_texcoord = std::move(texcoords);
  } else if (!texcoords.empty()) {
    warnings.push_back(name + ": some primitives have no TEXCOORD_0; texture coordinates dropped");
  }
  if (dropped_negative) warnings.push_back(name + ": negative skin weights were dropped");

  // Painted weights, vertex order within each bone.
  std::vector<int> bone_of_joint(num_joints);
  for (size_t j = 0; j < num_joints; ++j) bone_of_joint[j] = bone_of_node[static_cast<size_t>(skin.joints[j])];
  size_t unweighted = 0, renormalized = 0;
  double min_sum = 1e300, max_sum = 0.0;
  for (size_t v = 0; v < influences.size(); ++v) {
    auto& list = influences[v];
    if (list.empty()) {
      ++unweighted;
      continue;
    }
    std::sort(list.begin(), list.end(), [&](const Influence& a, const Influence& b) {
      return bone_of_joint[static_cast<size_t>(a.joint)] < bone_of_joint[static_cast<size_t>(b.joint)];
    });
    double sum = 0.0;
    for (const Influence& x : list) sum += x.weight;
    min_sum = std::min(min_sum, sum);
    max_sum = std::max(max_sum, sum);
    const bool rescale = options.normalize_weights && sum != 1.0;
    if (rescale && std::abs(sum - 1.0) > 1e-4) ++renormalized;
    for (const Influence& x : list) {
      SBBone& b = model.bones[static_cast<size_t>(bone_of_joint[static_cast<size_t>(x.joint)])];
      b.skin_coord_index.push_back(static_cast<int32_t>(v));
      b.skin_coord_weight.push_back(rescale ? x.weight / sum : x.weight);
    }
  }
  if (unweighted > 0)
    warnings.push_back(name + ": " + std::to_string(unweighted) + " vertices have no skin weight (they follow the model transform)");
  if (renormalized > 0)
    warnings.push_back(name + ": " + std::to_string(renormalized) + " vertices had weight sums off 1 (" +
                       std::to_string(min_sum) + " .. " + std::to_string(max_sum) + "); renormalized");

  for (size_t a = 0; a < m.animations.size(); ++a) {
    BS_ASSIGN_OR_RETURN(GltfAnimation anim, ReadAnimation(m, a, bone_of_node, name, &warnings));
    scene.animations.push_back(std::move(anim));
  }
  return scene;
}

Result<GltfScene> ReadGltf(const std::string& path, const GltfImportOptions& options) {
  BS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, ReadFileBytes(path));
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return ParseGltf(bytes, path, dir, options);
}

}  // namespace bonestream::scene
