// CGAL's Delaunay_triangulation_3 behind the cxx bridge of
// src/delaunay/native.rs.
//
// Kernel: Exact_predicates_inexact_constructions_kernel (Epick): every
// decision (orientation, in-sphere) is exact, which is all a Delaunay
// triangulation needs; no construction is ever made here. Requires
// -frounding-math for CGAL's interval filters (set in build.rs).
#include "terrane/cpp/cgal_delaunay.h"
#include "terrane/src/delaunay/native.rs.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <array>
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace terrane {
namespace cgal {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
// Vertex info: the input index of the point (what Rust calls a vertex id).
using VertexBase = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, Kernel>;
// Cell info: scratch numbering of the finite cells, rewritten by every
// export so that neighbour links can be given as indices.
using CellBase = CGAL::Triangulation_cell_base_with_info_3<
    std::uint32_t, Kernel, CGAL::Delaunay_triangulation_cell_base_3<Kernel>>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using Triangulation = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
using Point = Triangulation::Point;
using CellHandle = Triangulation::Cell_handle;

constexpr std::uint32_t kNoNeighbor = 0xFFFFFFFFu;

// Facet i of a cell as the three other vertex slots, counter-clockwise
// seen from vertex i (CGAL's vertex_triple_index order): for a positively
// oriented cell the facet's normal points towards vertex i, the reverse of
// FACET_VERTICES in src/delaunay/mesh.rs.
constexpr int kFacet[4][3] = {{1, 3, 2}, {0, 2, 3}, {0, 3, 1}, {0, 1, 2}};

// Run `body`, turning any exception into std::runtime_error, the only kind
// cxx converts into a Rust Err: CGAL reports failed preconditions with
// CGAL::Failure_exception (a std::logic_error), allocation failure is
// std::bad_alloc, and `catch (...)` keeps anything else from terminating
// the process at the FFI boundary.
template <typename F>
auto guarded(const char* what, F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("CGAL ") + what + ": " + e.what());
  } catch (...) {
    throw std::runtime_error(std::string("CGAL ") + what +
                             ": unknown C++ exception");
  }
}

Point point_at(rust::Slice<const double> xyz, std::size_t k) {
  return Point(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
}

}  // namespace

struct Delaunay::Impl {
  Triangulation tri;
};

Delaunay::Delaunay(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Delaunay::~Delaunay() = default;

std::unique_ptr<Delaunay> build(rust::Slice<const double> xyz,
                                rust::Slice<const std::uint32_t> ids) {
  return guarded("bulk insertion", [&] {
    if (xyz.size() != 3 * ids.size()) {
      throw std::invalid_argument("coordinate array length " +
                                  std::to_string(xyz.size()) + " is not 3 x " +
                                  std::to_string(ids.size()) + " ids");
    }
    std::vector<std::pair<Point, std::uint32_t>> items;
    items.reserve(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
      items.emplace_back(point_at(xyz, k), ids[k]);
    }
    auto impl = std::make_unique<Delaunay::Impl>();
    // The range insertion of (point, info) pairs sorts the points along a
    // space-filling curve first (CGAL::spatial_sort), then inserts them
    // with the previous vertex as the location hint.
    impl->tri.insert(items.begin(), items.end());
    if (impl->tri.number_of_vertices() != ids.size()) {
      throw std::logic_error(
          std::to_string(ids.size()) + " distinct points gave " +
          std::to_string(impl->tri.number_of_vertices()) +
          " vertices: the input had duplicates the Rust side did not merge");
    }
    if (impl->tri.dimension() != 3) {
      throw std::logic_error("the points span dimension " +
                             std::to_string(impl->tri.dimension()) +
                             ", not 3");
    }
    return std::make_unique<Delaunay>(std::move(impl));
  });
}

std::uint32_t insert(Delaunay& tri, double x, double y, double z,
                     std::uint32_t id) {
  return guarded("insertion", [&] {
    Triangulation& t = tri.impl().tri;
    const Point p(x, y, z);
    Triangulation::Locate_type lt;
    int li = 0;
    int lj = 0;
    // Locate first so that a duplicate is recognised (CGAL would return
    // the existing vertex anyway) and the walk is not repeated.
    const CellHandle c = t.locate(p, lt, li, lj);
    if (lt == Triangulation::VERTEX) {
      return c->vertex(li)->info();
    }
    const auto v = t.insert(p, lt, c, li, lj);
    v->info() = id;
    return id;
  });
}

void move_vertex(Delaunay& tri, double ox, double oy, double oz, double x,
                 double y, double z) {
  guarded("move", [&] {
    Triangulation& t = tri.impl().tri;
    Triangulation::Vertex_handle v;
    if (!t.is_vertex(Point(ox, oy, oz), v)) {
      throw std::logic_error("no vertex at the old position");
    }
    // Removal then insertion, both with CGAL's symbolic perturbation, so
    // the result is the Delaunay triangulation of the moved points.
    const auto moved = t.move_if_no_collision(v, Point(x, y, z));
    if (moved != v) {
      throw std::logic_error("another vertex lies at the new position");
    }
    if (t.dimension() != 3) {
      throw std::logic_error("the points no longer span a volume");
    }
    return 0;
  });
}

namespace {

// The facet opposite slot `i` of the finite cell `c`, as input indices in
// kFacet order.
std::array<std::uint32_t, 4> facet_ids(CellHandle c, int i) {
  return {c->vertex(kFacet[i][0])->info(), c->vertex(kFacet[i][1])->info(),
          c->vertex(kFacet[i][2])->info(), kNoNeighbor};
}

}  // namespace

LocateAnswer locate(const Delaunay& tri, double x, double y, double z) {
  return guarded("point location", [&] {
    const Triangulation& t = tri.impl().tri;
    Triangulation::Locate_type lt;
    int li = 0;
    int lj = 0;
    const CellHandle c = t.locate(Point(x, y, z), lt, li, lj);
    LocateAnswer out;
    out.vertices = {kNoNeighbor, kNoNeighbor, kNoNeighbor, kNoNeighbor};
    switch (lt) {
      case Triangulation::VERTEX:
        out.kind = LocateKind::Vertex;
        out.vertices[0] = c->vertex(li)->info();
        break;
      case Triangulation::EDGE:
        // Both end points are finite even when `c` is an infinite cell.
        out.kind = LocateKind::Edge;
        out.vertices[0] = c->vertex(li)->info();
        out.vertices[1] = c->vertex(lj)->info();
        break;
      case Triangulation::FACET: {
        // On a hull facet CGAL may answer with the infinite cell behind
        // it; the facet itself is finite, so read it from the finite side.
        CellHandle cell = c;
        int slot = li;
        if (t.is_infinite(cell)) {
          const CellHandle inner = cell->neighbor(slot);
          slot = inner->index(cell);
          cell = inner;
        }
        out.kind = LocateKind::Facet;
        out.vertices = facet_ids(cell, slot);
        break;
      }
      case Triangulation::CELL:
        out.kind = LocateKind::Cell;
        for (int k = 0; k < 4; ++k) {
          out.vertices[k] = c->vertex(k)->info();
        }
        break;
      case Triangulation::OUTSIDE_CONVEX_HULL: {
        // `c` is an infinite cell whose finite facet the query sees. In
        // kFacet order of the infinite cell, that facet is counter-clockwise
        // seen from the infinite vertex: its normal points out of the hull,
        // towards the query.
        const int inf = c->index(t.infinite_vertex());
        out.kind = LocateKind::OutsideHull;
        out.vertices = facet_ids(c, inf);
        break;
      }
      case Triangulation::OUTSIDE_AFFINE_HULL:
        // Impossible in dimension 3, which `build` guarantees.
        throw std::logic_error("query outside the affine hull of a 3D triangulation");
    }
    return out;
  });
}

CellArrays cells(const Delaunay& tri) {
  return guarded("cell export", [&] {
    const Triangulation& t = tri.impl().tri;
    const std::size_t n = t.number_of_finite_cells();
    std::uint32_t next = 0;
    for (const CellHandle c : t.finite_cell_handles()) {
      c->info() = next++;
    }
    CellArrays out;
    out.tetrahedra.reserve(4 * n);
    out.neighbors.reserve(4 * n);
    for (const CellHandle c : t.finite_cell_handles()) {
      for (int i = 0; i < 4; ++i) {
        out.tetrahedra.push_back(c->vertex(i)->info());
        const CellHandle nb = c->neighbor(i);
        out.neighbors.push_back(t.is_infinite(nb) ? kNoNeighbor : nb->info());
      }
    }
    return out;
  });
}

}  // namespace cgal
}  // namespace terrane
