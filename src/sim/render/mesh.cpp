#include "sim/render/mesh.h"

#include <array>
#include <cmath>
#include <stdexcept>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

namespace h2rat::sim::render {
namespace {

constexpr float kPi = 3.14159265358979f;

void push(std::vector<float>& v, const Eigen::Vector3f& p) { v.insert(v.end(), {p.x(), p.y(), p.z()}); }

void add_triangle(TriangleMesh& m, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                  const Eigen::Vector3f& na, const Eigen::Vector3f& nb, const Eigen::Vector3f& nc) {
  push(m.positions, a), push(m.positions, b), push(m.positions, c);
  push(m.normals, na), push(m.normals, nb), push(m.normals, nc);
}

void add_flat_quad(TriangleMesh& m, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                   const Eigen::Vector3f& d) {
  const Eigen::Vector3f n = (b - a).cross(d - a).normalized();
  add_triangle(m, a, b, c, n, n, n);
  add_triangle(m, a, c, d, n, n, n);
}

// A point on a sphere of radius 1 at polar angle theta (0 = +z) and azimuth phi.
Eigen::Vector3f on_sphere(float theta, float phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

// Sphere band between polar angles, radius r, its centre shifted by dz (capsules reuse this for their caps).
void add_sphere_band(TriangleMesh& m, float r, float dz, float theta0, float theta1, int slices, int stacks) {
  const Eigen::Vector3f shift(0, 0, dz);
  for (int i = 0; i < stacks; ++i) {
    const float t0 = theta0 + (theta1 - theta0) * i / stacks, t1 = theta0 + (theta1 - theta0) * (i + 1) / stacks;
    for (int j = 0; j < slices; ++j) {
      const float p0 = 2 * kPi * j / slices, p1 = 2 * kPi * (j + 1) / slices;
      const Eigen::Vector3f n00 = on_sphere(t0, p0), n01 = on_sphere(t0, p1), n10 = on_sphere(t1, p0),
                            n11 = on_sphere(t1, p1);
      add_triangle(m, r * n00 + shift, r * n10 + shift, r * n11 + shift, n00, n10, n11);
      add_triangle(m, r * n00 + shift, r * n11 + shift, r * n01 + shift, n00, n11, n01);
    }
  }
}

}  // namespace

TriangleMesh make_unit_box() {
  TriangleMesh m;
  const float h = 0.5f;
  // Corners: bit 0 = x, bit 1 = y, bit 2 = z.
  auto c = [h](int bits) {
    return Eigen::Vector3f(bits & 1 ? h : -h, bits & 2 ? h : -h, bits & 4 ? h : -h);
  };
  add_flat_quad(m, c(0), c(2), c(3), c(1));  // -z
  add_flat_quad(m, c(4), c(5), c(7), c(6));  // +z
  add_flat_quad(m, c(0), c(1), c(5), c(4));  // -y
  add_flat_quad(m, c(2), c(6), c(7), c(3));  // +y
  add_flat_quad(m, c(0), c(4), c(6), c(2));  // -x
  add_flat_quad(m, c(1), c(3), c(7), c(5));  // +x
  return m;
}

TriangleMesh make_unit_cylinder(int segments) {
  TriangleMesh m;
  const Eigen::Vector3f up(0, 0, 1), down(0, 0, -1);
  for (int j = 0; j < segments; ++j) {
    const float a0 = 2 * kPi * j / segments, a1 = 2 * kPi * (j + 1) / segments;
    const Eigen::Vector3f r0(std::cos(a0), std::sin(a0), 0), r1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3f b0 = r0 - 0.5f * up, b1 = r1 - 0.5f * up, t0 = r0 + 0.5f * up, t1 = r1 + 0.5f * up;
    add_triangle(m, b0, b1, t1, r0, r1, r1);
    add_triangle(m, b0, t1, t0, r0, r1, r0);
    add_triangle(m, 0.5f * up, t0, t1, up, up, up);
    add_triangle(m, 0.5f * down, b1, b0, down, down, down);
  }
  return m;
}

TriangleMesh make_unit_sphere(int slices, int stacks) {
  TriangleMesh m;
  add_sphere_band(m, 1.0f, 0.0f, 0.0f, kPi, slices, stacks);
  return m;
}

TriangleMesh make_capsule(float radius, float length, int slices, int stacks) {
  TriangleMesh m;
  const float half = 0.5f * length;
  add_sphere_band(m, radius, half, 0.0f, 0.5f * kPi, slices, stacks);
  add_sphere_band(m, radius, -half, 0.5f * kPi, kPi, slices, stacks);
  for (int j = 0; j < slices; ++j) {
    const float a0 = 2 * kPi * j / slices, a1 = 2 * kPi * (j + 1) / slices;
    const Eigen::Vector3f r0(std::cos(a0), std::sin(a0), 0), r1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3f dz(0, 0, half);
    add_triangle(m, radius * r0 - dz, radius * r1 - dz, radius * r1 + dz, r0, r1, r1);
    add_triangle(m, radius * r0 - dz, radius * r1 + dz, radius * r0 + dz, r0, r1, r0);
  }
  return m;
}

TriangleMesh load_mesh_file(const std::string& path) {
  Assimp::Importer importer;
  // Flat OBJs carry their own normals; GenSmoothNormals only fills in files without any.
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_GenSmoothNormals |
                                                     aiProcess_PreTransformVertices);
  if (scene == nullptr) {
    throw std::runtime_error("cannot read mesh '" + path + "': " + importer.GetErrorString());
  }
  TriangleMesh m;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* mesh = scene->mMeshes[mi];
    if (!mesh->HasNormals()) continue;
    for (unsigned fi = 0; fi < mesh->mNumFaces; ++fi) {
      const aiFace& face = mesh->mFaces[fi];
      if (face.mNumIndices != 3) continue;  // points and lines left by Triangulate
      for (unsigned k = 0; k < 3; ++k) {
        const aiVector3D& p = mesh->mVertices[face.mIndices[k]];
        const aiVector3D& n = mesh->mNormals[face.mIndices[k]];
        m.positions.insert(m.positions.end(), {p.x, p.y, p.z});
        m.normals.insert(m.normals.end(), {n.x, n.y, n.z});
      }
    }
  }
  if (m.positions.empty()) throw std::runtime_error("mesh '" + path + "' holds no triangles");
  return m;
}

IndexedMesh index_mesh(const TriangleMesh& mesh) {
  IndexedMesh out;
  std::map<std::array<float, 6>, unsigned> seen;
  out.indices.reserve(static_cast<size_t>(mesh.vertex_count()));
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const size_t i = 3 * static_cast<size_t>(v);
    const std::array<float, 6> key = {mesh.positions[i], mesh.positions[i + 1], mesh.positions[i + 2],
                                      mesh.normals[i],   mesh.normals[i + 1],   mesh.normals[i + 2]};
    auto [it, inserted] = seen.emplace(key, static_cast<unsigned>(seen.size()));
    if (inserted) {
      out.positions.insert(out.positions.end(), key.begin(), key.begin() + 3);
      out.normals.insert(out.normals.end(), key.begin() + 3, key.end());
    }
    out.indices.push_back(it->second);
  }
  return out;
}

const IndexedMesh& MeshLibrary::mesh_for(const VisualShape& shape, Eigen::Vector3f& scale) {
  if (!primitives_made_) {
    box_ = index_mesh(make_unit_box());
    cylinder_ = index_mesh(make_unit_cylinder(40));
    sphere_ = index_mesh(make_unit_sphere(24, 12));
    primitives_made_ = true;
  }
  switch (shape.kind) {
    case VisualShape::Kind::box:
      scale = shape.size;
      return box_;
    case VisualShape::Kind::cylinder:
      scale = Eigen::Vector3f(shape.size.x(), shape.size.x(), shape.size.z());
      return cylinder_;
    case VisualShape::Kind::sphere:
      scale = Eigen::Vector3f::Constant(shape.size.x());
      return sphere_;
    case VisualShape::Kind::capsule: {
      scale = Eigen::Vector3f::Ones();
      const auto key = std::make_tuple(shape.size.x(), shape.size.z());
      auto it = capsules_.find(key);
      if (it == capsules_.end()) {
        it = capsules_.emplace(key, index_mesh(make_capsule(shape.size.x(), shape.size.z(), 20, 6))).first;
      }
      return it->second;
    }
    case VisualShape::Kind::mesh:
      break;
  }
  scale = shape.mesh_scale;
  auto it = files_.find(shape.mesh_path);
  if (it == files_.end()) {
    it = files_.emplace(shape.mesh_path, std::make_unique<IndexedMesh>(index_mesh(load_mesh_file(shape.mesh_path)))).first;
  }
  return *it->second;
}

}  // namespace h2rat::sim::render
