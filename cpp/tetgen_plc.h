// C++ side of the TetGen PLC bridge (src/native/tetgen_plc.rs): a
// constrained, quality tetrahedralisation of a multi-region piecewise
// linear complex with TetGen's `tetrahedralize` ("p" and friends).
//
// TetGen reports failures by `throw int` (TETLIBRARY build); the shim turns
// every exception into std::runtime_error, which cxx maps to a Rust Err.
// TetGen runs in a forked child process: an assertion (abort) or a crash
// inside it is an error too, never the end of the caller's process.
#pragma once

#include "rust/cxx.h"

#include <cstdint>

namespace terrane {
namespace tetgen_plc {

struct PlcMesh;

// Tetrahedralise the PLC:
// * `xyz`: 3 * n point coordinates;
// * facet f is the polygon facet_vertices[facet_offsets[f] ..
//   facet_offsets[f + 1]] (one polygon per facet, no holes), marker f + 1;
// * `regions`: 5 values per region: x, y, z of a point strictly inside,
//   the region attribute, the region's volume bound (or -1);
// * `switches`: TetGen's command line (the shim adds nothing);
// * `limit_ms`: wall-clock limit of the child in milliseconds (0: none);
//   past it the child is killed and the call throws.
// The caller must have validated the PLC: Debian's TetGen keeps its
// assertions and aborts on some degenerate input.
PlcMesh tetrahedralize_plc(rust::Slice<const double> xyz,
                           rust::Slice<const std::uint32_t> facet_offsets,
                           rust::Slice<const std::uint32_t> facet_vertices,
                           rust::Slice<const double> regions,
                           rust::Str switches, std::uint64_t limit_ms);

// Runs the child-process guard on a child that ends by kind 0: SIGSEGV,
// 1: abort(), 2: `throw 2` (as TetGen does), 3: never (killed at
// `limit_ms`); for the tests of the guard.
void crash_guarded_child_for_tests(std::int32_t kind, std::uint64_t limit_ms);

}  // namespace tetgen_plc
}  // namespace terrane
