// Triangle meshes for the renderer: primitives tessellated once, and our own OBJ files read with assimp.
// Meshes are flat arrays of per-vertex positions and normals (no indices) because that is what
// glDrawArrays wants with client-side vertex arrays, the fastest path through Mesa's fixed-function pipeline.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Core>

#include "sim/visual.h"

namespace h2rat::sim::render {

struct TriangleMesh {
  std::vector<float> positions;  // x, y, z per vertex, three vertices per triangle
  std::vector<float> normals;    // unit normals, same layout
  int vertex_count() const { return static_cast<int>(positions.size() / 3); }
};

// The same triangles with shared vertices: Mesa's vertex pipeline shades each distinct index once (its vertex
// cache), where glDrawArrays shades three vertices per triangle. Built by merging exactly equal
// (position, normal) pairs, so flat-shaded edges stay sharp.
struct IndexedMesh {
  std::vector<float> positions, normals;
  std::vector<unsigned> indices;
};
IndexedMesh index_mesh(const TriangleMesh& mesh);

// Unit-size primitives in the VisualShape conventions: box of extents 1 x 1 x 1 centred at the origin;
// cylinder of radius 1 and length 1 along z centred at the origin; sphere of radius 1. The renderer scales
// them per instance. A capsule cannot be scaled without distorting its caps, so it is tessellated per size.
TriangleMesh make_unit_box();
TriangleMesh make_unit_cylinder(int segments);
TriangleMesh make_unit_sphere(int slices, int stacks);
TriangleMesh make_capsule(float radius, float length, int slices, int stacks);

// Reads every mesh in a file (assimp: OBJ, STL, ...) into one TriangleMesh, in the file's units.
// Throws std::runtime_error with the file name and assimp's reason if it cannot be read or holds no triangles.
TriangleMesh load_mesh_file(const std::string& path);

// The meshes a renderer needs, made or loaded on first use and kept for its lifetime.
class MeshLibrary {
 public:
  // The mesh for a shape and the scale to apply to it (unit primitives are scaled to the shape's size).
  const IndexedMesh& mesh_for(const VisualShape& shape, Eigen::Vector3f& scale);

 private:
  IndexedMesh box_, cylinder_, sphere_;
  bool primitives_made_ = false;
  std::map<std::tuple<float, float>, IndexedMesh> capsules_;
  std::map<std::string, std::unique_ptr<IndexedMesh>> files_;
};

}  // namespace h2rat::sim::render
