// C++ side of the CGAL Delaunay bridge (src/delaunay/native.rs).
//
// The triangulation lives behind a pointer to an implementation so that
// neither this header nor the cxx-generated bridge code has to parse CGAL:
// only cgal_delaunay.cc does. Every function may throw std::runtime_error
// (and only that); cxx turns it into an Err on the Rust side.
#pragma once

#include "rust/cxx.h"

#include <cstdint>
#include <memory>

namespace terrane {
namespace cgal {

// Shared with Rust; defined by the generated bridge header.
struct LocateAnswer;
struct CellArrays;

// A CGAL Delaunay_triangulation_3 whose vertices carry input indices.
class Delaunay {
 public:
  struct Impl;
  explicit Delaunay(std::unique_ptr<Impl> impl);
  ~Delaunay();
  Delaunay(const Delaunay&) = delete;
  Delaunay& operator=(const Delaunay&) = delete;

  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

// Bulk insertion: `xyz` holds 3 * n coordinates of pairwise distinct points,
// `ids[k]` the input index stored on the k-th point's vertex.
std::unique_ptr<Delaunay> build(rust::Slice<const double> xyz,
                                rust::Slice<const std::uint32_t> ids);

// Insert one point; returns the input index of the vertex that represents
// it: `id` for a new vertex, the existing vertex's index for a duplicate.
std::uint32_t insert(Delaunay& tri, double x, double y, double z,
                     std::uint32_t id);

// Move the vertex at (ox, oy, oz) to (x, y, z), keeping its info. Throws
// when no vertex is at the old position, another vertex is at the new one,
// or the triangulation would lose its third dimension.
void move_vertex(Delaunay& tri, double ox, double oy, double oz, double x,
                 double y, double z);

// Exact point location, vertices given as input indices.
LocateAnswer locate(const Delaunay& tri, double x, double y, double z);

// Finite cells and their neighbours as flat arrays (4 entries per cell).
CellArrays cells(const Delaunay& tri);

}  // namespace cgal
}  // namespace terrane
