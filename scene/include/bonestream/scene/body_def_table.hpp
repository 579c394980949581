// MPEG-4 Body Deformation Tables (BodyDefTable, paper §3.2): vertex displacements of one
// body segment as piecewise-linear functions of BAP values, applied on top of skinning.
//
//   BodyDefTable {
//     bodySceneGraphNodeName "l_elbow_skin"   # the segment / mesh the vertices belong to
//     bapIDs          [ 38 40 ]               # k BAPs (1..296)
//     vertexIds       [ 12 13 57 ]            # n vertices of that mesh
//     bapCombinations [ 0 0, 100000 0, ... ]  # m key combinations, k values each (BAP units)
//     displacements   [ 0 0 0, ... ]          # m * n vectors: combination-major
//   }
//
// Decisions (codec/README.md "FBA / BAP"):
//  * The key combinations must form a full grid: the Cartesian product of each BAP's set
//    of key values (any order in the file). One BAP = a piecewise-linear curve; k BAPs =
//    multilinear interpolation inside the grid cell that holds the current values.
//  * Outside the outermost keys a BAP is clamped to them (the displacement holds).
//  * Displacements are in the mesh's rest (bind) coordinates and are added to the rest
//    vertices before skinning, so they follow the bones ("on top of skinning").
//  * A BAP the frame does not carry counts as 0.
// Text: the nodes are read from a scene text file (VRML97 / BT syntax: '#' comments,
// commas are white space, DEF names allowed) wherever they appear; other nodes are skipped,
// so a .bt file can hold the SBSkinnedModel and its BodyDefTables together.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::scene {

struct BodyDefTable {
  std::string body_scene_graph_node_name;
  std::vector<int> bap_ids;
  std::vector<int> vertex_ids;
  std::vector<int> bap_combinations;        // m * k
  std::vector<glm::dvec3> displacements;    // m * n

  // Sizes, BAP numbers, grid shape. `where` prefixes messages.
  Status Validate(const std::string& where = "") const;
  // The displacement of every listed vertex (vertex_ids order) for these BAP values
  // (index = BAP number - 1). Precondition: Validate() ok.
  std::vector<glm::dvec3> Evaluate(const std::array<int32_t, codec::kNumBaps>& baps) const;
  // Adds the displacements to `vertices` (the rest mesh of the segment). Errors when a
  // vertex ID is outside the mesh.
  Status Apply(const std::array<int32_t, codec::kNumBaps>& baps, std::vector<glm::dvec3>* vertices) const;
};

// The BAP values a frame sets (0 elsewhere).
std::array<int32_t, codec::kNumBaps> BapValues(const codec::BapFrame& frame);
// The FBA path (ModelPoser with BDTs over a sequence): the BAPs `frame` sets overwrite
// `values`, the others keep their value from the previous frames (as hanim_body.hpp's
// BapFrameToPose holds joint angles). Start from all zero.
void HoldBapValues(const codec::BapFrame& frame, std::array<int32_t, codec::kNumBaps>* values);

Result<std::vector<BodyDefTable>> ParseBodyDefTables(std::string_view text, const std::string& name);
Result<std::vector<BodyDefTable>> ReadBodyDefTables(const std::string& path);
std::string FormatBodyDefTable(const BodyDefTable& table);

}  // namespace bonestream::scene
