// The MPEG-4 AFX Skin&Bones nodes as plain structs: SBSkinnedModel, SBBone, SBSegment, SBSite,
// SBMuscle and NurbsCurve, with every field, type and default of ../shared/reference/sb-nodes.md
// (MPEG-4 field name in each comment), plus the skin geometry. DESIGN.md §3.
//
// Representation (decisions, see scene/README.md "Skin&Bones nodes"):
//  * Flat arrays with parent indices, not a node tree. `SBSkinnedModel::bones` holds every
//    bone, parents before children; `SBBone::parent` is the index of the parent bone in that
//    array (-1: a root, i.e. a node of the `skeleton` field). Muscles, segments and sites give
//    the index of the bone whose `children` hold them (-1: the model frame).
//    "Document order": the order of the `bones` / `muscles` / `segments` / `sites` fields of
//    the text format (the text writer writes the arrays in order, so read -> write -> read
//    keeps every index).
//  * SFRotation is kept as written: glm::dvec4 (axis x, y, z, angle in radians).
//  * SFFloat / MFFloat are double; SFInt32 / MFInt32 are int32_t.
//  * SBBone.scale: the node tables default it to 0 0 0, a degenerate scale no producer means.
//    bonestream reads a scale of exactly 0 0 0 (and a missing scale) as 1 1 1, so the struct
//    default here is 1 1 1; the text writer always writes `scale`.
//  * NurbsCurve.controlPoint is MFVec4f: x y z is the (Euclidean, not premultiplied) point and
//    w its rational weight. The paper's form (MFVec3f controlPoint + MFFloat weight) is
//    converted to this on reading.
//  * A bone or muscle `name` is the DEF name of its node (SBBone and SBMuscle have no name
//    field); the text reader names an undefined bone "bone<ID>" and an undefined muscle
//    "muscle<ID>". SBSegment and SBSite have their own `name` field.
//  * The skin: `skinCoord` (points), `skinNormal` (one normal per skin coordinate, or empty),
//    `skin_texcoord` (one texture coordinate per skin coordinate, or empty), and `skin`, a list
//    of shapes that all index into skinCoord, each with its own triangle list and appearance.
//  * SBBone::inverse_registration: an optional explicit inverse of the bone's rest world matrix
//    (glTF's inverse bind matrix). When present it replaces World_j(rest)^-1 in the skinning
//    matrix K_j = World_j(animated) * World_j(rest)^-1. Not an MPEG-4 field: the text writer
//    moves it into the rest fields (registration.hpp BindPoseModel); .sbm keeps it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/skeleton.hpp"
#include "bonestream/scene/transform.hpp"

namespace bonestream::scene {

// SFRotation "0 0 1 0" (axis z, angle 0): the identity.
inline constexpr glm::dvec4 kIdentityRotation{0.0, 0.0, 1.0, 0.0};

// The `falloff` codes of SBBone / SBMuscle (DESIGN.md §3).
enum Falloff : int32_t {
  kFalloffCubic = -1,    // x^3
  kFalloffSquare = 0,    // x^2
  kFalloffLinear = 1,    // x
  kFalloffSine = 2,      // sin(pi x / 2)
  kFalloffSqrt = 3,      // x^(1/2)
  kFalloffCubeRoot = 4,  // x^(1/3)
};

// ikChainPosition codes.
enum IkChainPosition : int32_t { kIkNone = 0, kIkChainRoot = 1, kIkEndEffector = 2, kIkMiddle = 3 };

// NurbsCurve (the AFX node used for SBMuscle.muscleCurve).
struct NurbsCurve {
  std::vector<double> knot;                 // knot          MFFloat   []
  int32_t order = 4;                        // order         SFInt32   4  (degree + 1)
  std::vector<glm::dvec4> control_point;    // controlPoint  MFVec4f   [] (x y z w, w = weight)
  int32_t tessellation = 0;                 // tessellation  SFInt32   0

  bool operator==(const NurbsCurve&) const = default;
};

// Material of a skin shape (VRML97 Material + ImageTexture url), with the VRML defaults.
struct SBMaterial {
  std::string name;                              // DEF name of the Material node ("" = none)
  glm::dvec3 diffuse_color{0.8, 0.8, 0.8};       // diffuseColor
  glm::dvec3 specular_color{0.0};                // specularColor
  glm::dvec3 emissive_color{0.0};                // emissiveColor
  double ambient_intensity = 0.2;                // ambientIntensity
  double shininess = 0.2;                        // shininess
  double transparency = 0.0;                     // transparency
  std::string texture_url;                       // Appearance.texture ImageTexture.url[0] ("" = none)

  bool operator==(const SBMaterial&) const = default;
};

// One Shape of SBSkinnedModel.skin: triangles indexing the model's skinCoord.
struct SBSkinShape {
  std::string name;                  // DEF name of the Shape ("" = none)
  SBMaterial material;
  std::vector<int32_t> indices;      // 3 per triangle, into SBSkinnedModel::skin_coord

  bool operator==(const SBSkinShape&) const = default;
};

// Rigid geometry (a Shape with its own coordinates), e.g. in an SBSegment: it follows the
// frame it sits in and is not part of the seamless skin.
struct SBRigidShape {
  std::string name;                  // DEF name of the Shape ("" = none)
  SBMaterial material;
  std::vector<glm::dvec3> coord;     // IndexedFaceSet.coord Coordinate.point
  std::vector<glm::dvec3> normal;    // IndexedFaceSet.normal, one per coord, or empty
  std::vector<glm::dvec2> texcoord;  // IndexedFaceSet.texCoord, one per coord, or empty
  std::vector<int32_t> indices;      // 3 per triangle, into coord

  bool operator==(const SBRigidShape&) const = default;
};

struct SBBone {
  std::string name;                          // DEF name (see above)
  int parent = -1;                           // index of the parent in SBSkinnedModel::bones, -1 = root

  int32_t bone_id = 0;                       // boneID            SFInt32   0, 0..1023, unique
  std::vector<int32_t> skin_coord_index;     // skinCoordIndex    MFInt32   []
  std::vector<double> skin_coord_weight;     // skinCoordWeight   MFFloat   [] (one per index)
  glm::dvec3 endpoint{0.0, 0.0, 1.0};        // endpoint          SFVec3f   0 0 1 (bone-local)
  int32_t falloff = kFalloffLinear;          // falloff           SFInt32   1, -1..4
  std::vector<double> section_position;      // sectionPosition   MFFloat   [] (fractions of the bone length)
  std::vector<double> section_inner;         // sectionInner      MFFloat   [] (radius r)
  std::vector<double> section_outer;         // sectionOuter      MFFloat   [] (radius R)
  int32_t rotation_order = 0;                // rotationOrder     SFInt32   0, 0..23 (rotation.hpp)
  glm::dvec3 center{0.0};                    // center            SFVec3f   0 0 0
  glm::dvec4 rotation = kIdentityRotation;   // rotation          SFRotation 0 0 1 0
  glm::dvec3 translation{0.0};               // translation       SFVec3f   0 0 0
  glm::dvec3 scale{1.0};                     // scale             SFVec3f   (0 0 0 read as 1 1 1)
  glm::dvec4 scale_orientation = kIdentityRotation;  // scaleOrientation SFRotation 0 0 1 0
  int32_t ik_chain_position = kIkNone;       // ikChainPosition   SFInt32   0, 0..3
  std::vector<double> ik_yaw_limit;          // ikYawLimit        MFFloat   [] (min max, rad, about X)
  std::vector<double> ik_pitch_limit;        // ikPitchLimit      MFFloat   [] (about Y)
  std::vector<double> ik_roll_limit;         // ikRollLimit       MFFloat   [] (about Z)
  std::vector<double> ik_tx_limit;           // ikTxLimit         MFFloat   [] (min max)
  std::vector<double> ik_ty_limit;           // ikTyLimit         MFFloat   []
  std::vector<double> ik_tz_limit;           // ikTzLimit         MFFloat   []

  // Not an MPEG-4 field: explicit inverse rest registration (glTF inverse bind matrix).
  std::optional<glm::dmat4> inverse_registration;

  // Rigid geometry among the bone's children (Shape nodes): follows the bone.
  std::vector<SBRigidShape> shapes;

  bool operator==(const SBBone&) const = default;
};

struct SBMuscle {
  std::string name;                          // DEF name (see above)
  int parent_bone = -1;                      // index of the bone whose children hold it, -1 = model frame

  int32_t muscle_id = 0;                     // muscleID          SFInt32   0, 0..1023, unique
  std::vector<int32_t> skin_coord_index;     // skinCoordIndex    MFInt32   []
  std::vector<double> skin_coord_weight;     // skinCoordWeight   MFFloat   [] (one per index, or empty)
  std::optional<NurbsCurve> muscle_curve;    // muscleCurve       SFNode    NULL
  int32_t radius = 1;                        // radius            SFInt32   1
  int32_t falloff = kFalloffLinear;          // falloff           SFInt32   1, -1..4

  bool operator==(const SBMuscle&) const = default;
};

struct SBSegment {
  int parent_bone = -1;                      // index of the bone whose children hold it, -1 = model frame

  std::string name;                          // name              SFString  ""
  double mass = 0.0;                         // mass              SFFloat   0
  glm::dvec3 center_of_mass{0.0};            // centerOfMass      SFVec3f   0 0 0
  std::vector<glm::dvec3> moments_of_inertia{3, glm::dvec3(0.0)};  // momentsOfInertia MFVec3f [3 x 0 0 0]

  // The segment's deformation-independent geometry (Shape children): rigid, in the frame of
  // the parent bone.
  std::vector<SBRigidShape> shapes;

  bool operator==(const SBSegment&) const = default;
};

struct SBSite {
  int parent_bone = -1;                      // index of the bone whose children hold it (directly
                                             // or through a segment), -1 = model frame
  int segment = -1;                          // index of the SBSegment whose children hold it, -1 = none

  std::string name;                          // name              SFString  ""
  glm::dvec3 center{0.0};                    // center            SFVec3f   0 0 0
  glm::dvec4 rotation = kIdentityRotation;   // rotation          SFRotation 0 0 1 0
  glm::dvec3 scale{1.0};                     // scale             SFVec3f   1 1 1
  glm::dvec4 scale_orientation = kIdentityRotation;  // scaleOrientation SFRotation 0 0 1 0
  glm::dvec3 translation{0.0};               // translation       SFVec3f   0 0 0

  bool operator==(const SBSite&) const = default;
};

struct SBSkinnedModel {
  std::string name;                          // name              SFString  ""
  glm::dvec3 center{0.0};                    // center            SFVec3f   0 0 0
  glm::dvec4 rotation = kIdentityRotation;   // rotation          SFRotation 0 0 1 0
  glm::dvec3 translation{0.0};               // translation       SFVec3f   0 0 0
  glm::dvec3 scale{1.0};                     // scale             SFVec3f   1 1 1
  glm::dvec4 scale_orientation = kIdentityRotation;  // scaleOrientation SFRotation 0 0 1 0

  std::vector<glm::dvec3> skin_coord;        // skinCoord         Coordinate.point (model frame)
  std::vector<glm::dvec3> skin_normal;       // skinNormal        Normal.vector (one per skin coord, or empty)
  std::vector<glm::dvec2> skin_texcoord;     // the skin shapes' TextureCoordinate.point (one per skin coord, or empty)
  std::vector<SBSkinShape> skin;             // skin              MFNode    []

  std::vector<SBBone> bones;                 // skeleton + bones  (parents first, document order)
  std::vector<SBMuscle> muscles;             // muscles           MFNode    []
  std::vector<SBSegment> segments;           // segments          MFNode    []
  std::vector<SBSite> sites;                 // sites             MFNode    []

  // weighsComputationSkinCoord (a Coordinate): the skin in the posture used to compute
  // plane-based weights; empty = use skin_coord. Same count as skin_coord when given.
  std::vector<glm::dvec3> weighs_computation_skin_coord;

  bool operator==(const SBSkinnedModel&) const = default;

  // Index in `bones` of the bone with this boneID, or -1.
  int BoneIndexOfId(int32_t bone_id) const;
  // Index in `muscles` of the muscle with this muscleID, or -1.
  int MuscleIndexOfId(int32_t muscle_id) const;
};

// The local transform fields of an SBBone / SBSite / the model (SFRotation -> quaternion).
TransformFields BoneTransformFields(const SBBone& b);
TransformFields SiteTransformFields(const SBSite& s);
TransformFields ModelTransformFields(const SBSkinnedModel& m);

// The model's skeleton as a scene::Skeleton: bone order = `bones` order, id = boneID,
// name, parent, rest = the SBBone transform fields, rotation_order and the IK fields
// (IkFieldsOf) copied. Posing goes through scene::WorldTransforms(SkeletonOf(model), pose).
Skeleton SkeletonOf(const SBSkinnedModel& model);
// ikChainPosition and the six limits of `b` (a limit list of fewer than 2 values is absent;
// min and max are sorted).
IkFields IkFieldsOf(const SBBone& b);

}  // namespace bonestream::scene

// SB-NODES-API-READY
