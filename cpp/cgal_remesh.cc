// CGAL's isotropic remeshing behind the cxx bridge of src/native/remesh.rs.
//
// The input is first built as one CGAL::Surface_mesh, so that every error
// names an input triangle or vertex: a triangle that Surface_mesh::add_face
// refuses (an edge already bounding two triangles, or bounding one in the
// same direction: a repeated or inconsistently oriented triangle) and a
// vertex whose triangles form more than one fan are rejected. Each
// connected component is then copied into its own Surface_mesh and
// remeshed with Polygon_mesh_processing::isotropic_remeshing: split long
// edges, collapse short ones, flip for valence, tangential relaxation and
// projection onto the input component. The border edges are constrained
// and protected (neither split nor collapsed), and the border vertices and
// the caller's fixed vertices are in the vertex_is_constrained_map.
//
// CGAL 5.5's remesher does not pass its vertex_is_constrained_map to its
// own relaxation step: a constrained interior vertex is moved (Debian's
// 5.5.1, checked on a grid with one constrained interior vertex, which
// moved by 0.18 in three rounds to target 0.25); splitting, collapsing
// and projecting do honour the map. So each round is one remeshing call
// with number_of_relaxation_steps(0) and do_project(false), followed by
// CGAL's public tangential_relaxation() with the same constraint maps and
// by the projection onto an AABB tree of the component's input triangles:
// the remesher's own sequence of steps, with the constrained vertices held.
//
// Kernel: Exact_predicates_inexact_constructions_kernel (the remesher
// supports no exact-constructions kernel). Requires -frounding-math for
// the interval filters (set in build.rs).
#include "terrane/cpp/cgal_remesh.h"
#include "terrane/src/native/remesh.rs.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/tangential_relaxation.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace terrane {
namespace cgal_remesh {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Vertex = Mesh::Vertex_index;
using Face = Mesh::Face_index;
using Edge = Mesh::Edge_index;
using Triangles = std::vector<Triangle>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
namespace PMP = CGAL::Polygon_mesh_processing;

// Input index of a vertex that the remeshing inserted. Surface_mesh resets
// every property of a recycled element to the property's default, so a
// new vertex that reuses the slot of a removed one reads -1 too.
constexpr std::int64_t kNew = -1;

std::string triangle_name(rust::Slice<const std::uint32_t> triangles,
                          std::size_t t) {
  return "triangle " + std::to_string(t) + " (" +
         std::to_string(triangles[3 * t]) + ", " +
         std::to_string(triangles[3 * t + 1]) + ", " +
         std::to_string(triangles[3 * t + 2]) + ")";
}

// One remeshed connected component: its live vertices (position, and the
// input index of an input vertex still at its input position, or kNew),
// and its faces as indices into them.
struct Piece {
  std::vector<Point> points;
  std::vector<std::int64_t> input;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

// Remesh the component made of the faces `part` of `whole` (whose vertex k
// is input vertex k) in a mesh of its own.
Piece remesh_component(const Mesh& whole, const std::vector<Face>& part,
                       const std::vector<bool>& fixed, double target,
                       std::uint32_t iterations) {
  Mesh mesh;
  auto input = mesh.add_property_map<Vertex, std::int64_t>("v:input", kNew).first;
  auto constrained = mesh.add_property_map<Vertex, bool>("v:constrained", false).first;
  auto border = mesh.add_property_map<Edge, bool>("e:constrained", false).first;

  // Copy the faces with their orientation; keep the non-degenerate input
  // triangles for the projection (CGAL's remesher skips degenerate ones too).
  std::vector<Vertex> local(whole.num_vertices(), Mesh::null_vertex());
  Triangles originals;
  originals.reserve(part.size());
  for (const Face f : part) {
    std::array<Vertex, 3> corner;
    std::size_t k = 0;
    for (const Vertex w : whole.vertices_around_face(whole.halfedge(f))) {
      if (k == 3) throw std::logic_error("a face of the input has more than 3 vertices");
      Vertex& v = local[w.idx()];
      if (v == Mesh::null_vertex()) {
        v = mesh.add_vertex(whole.point(w));
        input[v] = static_cast<std::int64_t>(w.idx());
        constrained[v] = fixed[w.idx()];
      }
      corner[k++] = v;
    }
    if (k != 3) throw std::logic_error("a face of the input has fewer than 3 vertices");
    if (mesh.add_face(corner[0], corner[1], corner[2]) == Mesh::null_face()) {
      throw std::logic_error("copying a connected component of the input failed");
    }
    const Triangle t(mesh.point(corner[0]), mesh.point(corner[1]), mesh.point(corner[2]));
    if (!t.is_degenerate()) originals.push_back(t);
  }
  if (originals.empty()) {
    throw std::invalid_argument(
        "every triangle of a connected component has zero area (collinear "
        "corners), so there is no surface to remesh it onto");
  }

  // Border edges and their vertices are constrained. With protected
  // constraints CGAL requires them no longer than 4/3 of the target (its
  // precondition, compiled out in release builds, where the remesher
  // would otherwise split around them without end).
  const double high = 4. / 3. * target;
  for (const Edge e : mesh.edges()) {
    if (!mesh.is_border(e)) continue;
    border[e] = true;
    const Vertex a = mesh.vertex(e, 0);
    const Vertex b = mesh.vertex(e, 1);
    constrained[a] = true;
    constrained[b] = true;
    if (high * high < CGAL::squared_distance(mesh.point(a), mesh.point(b))) {
      throw std::invalid_argument(
          "the border edge between vertices " + std::to_string(input[a]) +
          " and " + std::to_string(input[b]) +
          " is longer than 4/3 of the target edge length, which CGAL "
          "cannot remesh around while keeping it");
    }
  }
  std::size_t pinned = 0;
  for (const Vertex v : mesh.vertices()) pinned += constrained[v] ? 1 : 0;

  Tree tree(originals.cbegin(), originals.cend());
  tree.accelerate_distance_queries();

  // Never called (do_project(false)); passing a projection functor spares
  // the remesher the AABB tree it would build of each round's input.
  const auto unused_projection = [&mesh](Vertex v) { return mesh.point(v); };
  for (std::uint32_t round = 0; round < iterations; ++round) {
    PMP::isotropic_remeshing(faces(mesh), target, mesh,
                             CGAL::parameters::number_of_iterations(1)
                                 .edge_is_constrained_map(border)
                                 .vertex_is_constrained_map(constrained)
                                 .protect_constraints(true)
                                 .number_of_relaxation_steps(0)
                                 .do_project(false)
                                 .projection_functor(unused_projection));
    PMP::tangential_relaxation(vertices(mesh), mesh,
                               CGAL::parameters::number_of_iterations(1)
                                   .edge_is_constrained_map(border)
                                   .vertex_is_constrained_map(constrained));
    for (const Vertex v : mesh.vertices()) {
      if (constrained[v] || mesh.is_isolated(v)) continue;
      mesh.point(v) = tree.closest_point(mesh.point(v));
    }
    // Compact the arrays (the property maps follow their elements), so
    // that the next round starts from a mesh without removed elements.
    mesh.collect_garbage();
  }

  Piece piece;
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> number(mesh.num_vertices(), kNone);
  std::size_t still_pinned = 0;
  for (const Vertex v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    std::int64_t id = input[v];
    if (id != kNew && mesh.point(v) != whole.point(Vertex(static_cast<Mesh::size_type>(id)))) {
      id = kNew;  // an input vertex that relaxation moved
    }
    if (constrained[v] && id != kNew) ++still_pinned;
    number[v.idx()] = static_cast<std::uint32_t>(piece.points.size());
    piece.points.push_back(mesh.point(v));
    piece.input.push_back(id);
  }
  if (still_pinned != pinned) {
    throw std::logic_error(std::to_string(pinned - still_pinned) +
                           " constrained vertices were moved or removed");
  }
  piece.faces.reserve(mesh.number_of_faces());
  for (const Face f : mesh.faces()) {
    std::array<std::uint32_t, 3> corner;
    std::size_t k = 0;
    for (const Vertex v : mesh.vertices_around_face(mesh.halfedge(f))) {
      if (k == 3 || number[v.idx()] == kNone) {
        throw std::logic_error("the remeshed surface has a face that is not a triangle");
      }
      corner[k++] = number[v.idx()];
    }
    if (k != 3) throw std::logic_error("the remeshed surface has a face that is not a triangle");
    piece.faces.push_back(corner);
  }
  return piece;
}

Remeshed run(rust::Slice<const double> xyz,
             rust::Slice<const std::uint32_t> triangles,
             rust::Slice<const std::uint32_t> fixed, double target,
             std::uint32_t iterations) {
  if (xyz.size() % 3 != 0 || triangles.size() % 3 != 0) {
    throw std::invalid_argument("array lengths are not multiples of 3");
  }
  if (!(target > 0.0) || !std::isfinite(target)) {
    throw std::invalid_argument("the target edge length must be finite and > 0");
  }
  const std::size_t n = xyz.size() / 3;
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("too many vertices for 32-bit indices");
  }

  // The whole input, vertex k being input vertex k.
  Mesh whole;
  std::vector<Vertex> handles;
  handles.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double x = xyz[3 * k];
    const double y = xyz[3 * k + 1];
    const double z = xyz[3 * k + 2];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      throw std::invalid_argument("vertex " + std::to_string(k) +
                                  " has a non-finite coordinate");
    }
    handles.push_back(whole.add_vertex(Point(x, y, z)));
  }
  for (std::size_t t = 0; t < triangles.size() / 3; ++t) {
    std::array<Vertex, 3> corner;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::uint32_t v = triangles[3 * t + k];
      if (v >= n) {
        throw std::invalid_argument(triangle_name(triangles, t) + " names vertex " +
                                    std::to_string(v) + " of " + std::to_string(n));
      }
      corner[k] = handles[v];
    }
    if (corner[0] == corner[1] || corner[1] == corner[2] || corner[0] == corner[2]) {
      throw std::invalid_argument(triangle_name(triangles, t) + " repeats a vertex");
    }
    if (whole.add_face(corner[0], corner[1], corner[2]) == Mesh::null_face()) {
      throw std::invalid_argument(
          triangle_name(triangles, t) +
          " cannot join the surface: one of its edges already bounds two "
          "triangles (non-manifold edge) or one triangle in the same "
          "direction (a repeated triangle or inconsistent orientation), or it "
          "would give a vertex more than one fan of triangles");
    }
  }
  // One linear pass (is_non_manifold_vertex() is linear per vertex).
  std::vector<Mesh::Halfedge_index> pinched;
  PMP::non_manifold_vertices(whole, std::back_inserter(pinched));
  if (!pinched.empty()) {
    Vertex first = whole.target(pinched.front());
    for (const auto h : pinched) first = std::min(first, whole.target(h));
    throw std::invalid_argument(
        "vertex " + std::to_string(first.idx()) +
        " is non-manifold: its triangles form more than one fan (surfaces "
        "touching at a single vertex); split it into one vertex per fan");
  }
  std::vector<bool> pinned(n, false);
  for (const std::uint32_t f : fixed) {
    if (f >= n) {
      throw std::invalid_argument("fixed vertex " + std::to_string(f) + " is not one of the " +
                                  std::to_string(n) + " vertices");
    }
    if (whole.is_isolated(handles[f])) {
      throw std::invalid_argument("fixed vertex " + std::to_string(f) +
                                  " is used by no triangle");
    }
    pinned[f] = true;
  }

  auto component = whole.add_property_map<Face, std::size_t>("f:component", 0).first;
  const std::size_t count = PMP::connected_components(whole, component);
  std::vector<std::vector<Face>> groups(count);
  for (const Face f : whole.faces()) groups.at(component[f]).push_back(f);
  std::vector<Piece> pieces;
  pieces.reserve(count);
  for (const auto& group : groups) {
    pieces.push_back(remesh_component(whole, group, pinned, target, iterations));
  }

  // Number the output: the kept input vertices in input order, then the
  // new vertices component by component.
  struct Kept {
    std::int64_t input;
    std::size_t piece;
    std::size_t local;
  };
  std::vector<Kept> kept;
  std::size_t total = 0;
  std::vector<std::vector<std::uint32_t>> number(pieces.size());
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    total += pieces[p].points.size();
    number[p].resize(pieces[p].points.size());
    for (std::size_t l = 0; l < pieces[p].input.size(); ++l) {
      if (pieces[p].input[l] != kNew) kept.push_back({pieces[p].input[l], p, l});
    }
  }
  if (total > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error("the remeshed surface has too many vertices for 32-bit indices");
  }
  std::sort(kept.begin(), kept.end(),
            [](const Kept& a, const Kept& b) { return a.input < b.input; });

  Remeshed out;
  out.xyz.reserve(3 * total);
  out.input.reserve(total);
  std::uint32_t next = 0;
  const auto emit = [&](const Point& p, std::int64_t id) {
    out.xyz.push_back(p.x());
    out.xyz.push_back(p.y());
    out.xyz.push_back(p.z());
    out.input.push_back(id);
    return next++;
  };
  for (const Kept& k : kept) {
    number[k.piece][k.local] = emit(pieces[k.piece].points[k.local], k.input);
  }
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    for (std::size_t l = 0; l < pieces[p].points.size(); ++l) {
      if (pieces[p].input[l] == kNew) number[p][l] = emit(pieces[p].points[l], kNew);
    }
  }
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    for (const auto& f : pieces[p].faces) {
      for (const std::uint32_t c : f) out.triangles.push_back(number[p][c]);
    }
  }
  return out;
}

}  // namespace

Remeshed remesh_patch(rust::Slice<const double> xyz,
                      rust::Slice<const std::uint32_t> triangles,
                      rust::Slice<const std::uint32_t> fixed, double target,
                      std::uint32_t iterations) {
  // Turn every exception (CGAL's failures are std::logic_error subclasses)
  // into std::runtime_error for cxx; `catch (...)` keeps anything else from
  // terminating the process at the FFI boundary.
  try {
    return run(xyz, triangles, fixed, target, iterations);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("CGAL isotropic remeshing: ") + e.what());
  } catch (...) {
    throw std::runtime_error("CGAL isotropic remeshing: unknown C++ exception");
  }
}

}  // namespace cgal_remesh
}  // namespace terrane
