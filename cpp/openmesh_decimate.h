// C++ side of the OpenMesh bridge (src/native/openmesh.rs).
#pragma once

#include "rust/cxx.h"

#include <cstdint>

namespace terrane {
namespace openmesh {

// Shared with Rust; defined by the generated bridge header.
struct Decimated;

// Decimate the triangle surface (`xyz`: 3 coordinates per vertex,
// `triangles`: 3 vertex indices per face) by halfedge collapses, as far as
// the error bound allows. The result names the surviving vertices by their
// input index (collapses never move a vertex). With `vertical_only`, the
// surface must be a height field whose faces all have the plan-view
// orientation `plan_orientation` (+1 counter-clockwise, -1 clockwise).
// Throws std::runtime_error on failure.
Decimated decimate(rust::Slice<const double> xyz,
                   rust::Slice<const std::uint32_t> triangles,
                   double max_error, bool vertical_only,
                   std::int32_t plan_orientation);

}  // namespace openmesh
}  // namespace terrane
