// C++ side of the TetGen bridge (src/native/tetgen.rs).
//
// TetGen reports failures by `throw int` (TETLIBRARY build); the shim turns
// every exception into std::runtime_error, which cxx maps to a Rust Err.
#pragma once

#include "rust/cxx.h"

#include <cstdint>

namespace terrane {
namespace tetgen {

// Delaunay tetrahedralisation of the points `xyz` (3 * n coordinates): four
// input indices per tetrahedron, in TetGen's vertex order. The caller must
// pass at least four distinct, pairwise different, non-co-planar points:
// Debian's TetGen keeps its assertions, so degenerate input aborts.
rust::Vec<std::uint32_t> delaunay_tetrahedra(rust::Slice<const double> xyz);

}  // namespace tetgen
}  // namespace terrane
