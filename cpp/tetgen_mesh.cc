// TetGen 1.5 (Debian's libtet) behind the cxx bridge of src/native/tetgen.rs.
#include "terrane/cpp/tetgen_mesh.h"
#include "terrane/src/native/tetgen.rs.h"

// TETLIBRARY (set in build.rs) makes terminatetetgen() throw instead of
// calling exit(), and declares the char* overload of tetrahedralize().
#include <tetgen.h>

#include "tetgen_codes.h"

#include <climits>
#include <exception>
#include <stdexcept>
#include <string>

namespace terrane {
namespace tetgen {

rust::Vec<std::uint32_t> delaunay_tetrahedra(rust::Slice<const double> xyz) {
  try {
    if (xyz.size() % 3 != 0) {
      throw std::invalid_argument("coordinate array length " +
                                  std::to_string(xyz.size()) +
                                  " is not a multiple of 3");
    }
    const std::size_t n = xyz.size() / 3;
    if (n > static_cast<std::size_t>(INT_MAX / 3)) {
      throw std::invalid_argument(std::to_string(n) +
                                  " points exceed TetGen's int indices");
    }
    tetgenio in;
    tetgenio out;
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(n);
    // tetgenio's destructor releases its arrays with delete[].
    in.pointlist = new REAL[xyz.size()];
    for (std::size_t k = 0; k < xyz.size(); ++k) {
      in.pointlist[k] = xyz[k];
    }
    // Q: quiet. z: number output from 0. J: keep every input vertex, so
    // the output numbering is the input numbering. F: no hull face or edge
    // lists, only tetrahedra are wanted. No 'p': a plain Delaunay
    // tetrahedralisation of the point set. tetrahedralize() wants a
    // mutable string.
    char switches[] = "QzJF";
    ::tetrahedralize(switches, &in, &out);
    if (out.numberofcorners != 4) {
      throw std::logic_error("TetGen returned " +
                             std::to_string(out.numberofcorners) +
                             "-node tetrahedra, expected 4");
    }
    const std::size_t count = static_cast<std::size_t>(out.numberoftetrahedra);
    rust::Vec<std::uint32_t> tets;
    tets.reserve(4 * count);
    for (std::size_t k = 0; k < 4 * count; ++k) {
      const int v = out.tetrahedronlist[k];
      if (v < 0 || static_cast<std::size_t>(v) >= n) {
        throw std::logic_error("TetGen returned vertex " + std::to_string(v) +
                               " for " + std::to_string(n) + " points");
      }
      tets.push_back(static_cast<std::uint32_t>(v));
    }
    return tets;
  } catch (int code) {
    // TetGen's own error channel (terminatetetgen() under TETLIBRARY).
    throw std::runtime_error("TetGen error " + std::to_string(code) + ": " +
                             terrane::describe_tetgen_code(code));
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("TetGen: ") + e.what());
  } catch (...) {
    throw std::runtime_error("TetGen: unknown C++ exception");
  }
}

}  // namespace tetgen
}  // namespace terrane
