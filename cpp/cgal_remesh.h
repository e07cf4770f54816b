// C++ side of the CGAL isotropic-remeshing bridge (src/native/remesh.rs).
//
// Only cgal_remesh.cc parses CGAL; this header and the cxx-generated
// bridge code see plain slices and the shared result struct.
#pragma once

#include "rust/cxx.h"

#include <cstdint>

namespace terrane {
namespace cgal_remesh {

// Shared with Rust; defined by the generated bridge header.
struct Remeshed;

// Remesh the triangle surface (`xyz`: 3 coordinates per vertex,
// `triangles`: 3 vertex indices per face, an oriented 2-manifold with or
// without boundary) with CGAL's isotropic remeshing to edges of about
// `target`, in `iterations` rounds. Border edges and border vertices, and
// the vertices listed in `fixed`, are kept exactly; every other vertex ends
// on the input surface. Faces keep the input orientation. Each connected
// component is remeshed (and projected) on its own.
//
// The result lists, for each output vertex, its input index if it is an
// input vertex at its input position, or -1. Throws std::runtime_error
// (and only that) on failure; cxx turns it into an Err on the Rust side.
Remeshed remesh_patch(rust::Slice<const double> xyz,
                      rust::Slice<const std::uint32_t> triangles,
                      rust::Slice<const std::uint32_t> fixed, double target,
                      std::uint32_t iterations);

}  // namespace cgal_remesh
}  // namespace terrane
