// The messages of the codes TetGen passes to terminatetetgen() (see
// tetgen.h), shared by the Delaunay and the PLC shims.
#pragma once

#include <string>

namespace terrane {

inline std::string describe_tetgen_code(int code) {
  switch (code) {
    case 1:
      return "out of memory";
    case 2:
      return "internal error (a TetGen bug, or input it cannot handle)";
    case 3:
      return "a self-intersection was detected in the input";
    case 4:
      return "a very small input feature size was detected (tolerance -T)";
    case 5:
      return "two very close input facets were detected";
    case 10:
      return "an input error was detected";
    default:
      return "unknown error";
  }
}

}  // namespace terrane
