// TetGen 1.5 (Debian's libtet) PLC meshing behind the cxx bridge of
// src/native/tetgen_plc.rs.
#include "terrane/cpp/tetgen_plc.h"
#include "terrane/src/native/tetgen_plc.rs.h"

// TETLIBRARY (set in build.rs) makes terminatetetgen() throw instead of
// calling exit().
#include <tetgen.h>

#include "tetgen_codes.h"

#include <climits>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

namespace terrane {
namespace tetgen_plc {

namespace {

void check_index(int v, std::size_t n, const char* what) {
  if (v < 0 || static_cast<std::size_t>(v) >= n) {
    throw std::logic_error(std::string("TetGen returned ") + what + " vertex " +
                           std::to_string(v) + " of " + std::to_string(n));
  }
}

}  // namespace

PlcMesh tetrahedralize_plc(rust::Slice<const double> xyz,
                           rust::Slice<const std::uint32_t> facet_offsets,
                           rust::Slice<const std::uint32_t> facet_vertices,
                           rust::Slice<const double> regions,
                           rust::Str switches) {
  try {
    if (xyz.size() % 3 != 0 || regions.size() % 5 != 0 ||
        facet_offsets.empty()) {
      throw std::invalid_argument("malformed PLC arrays");
    }
    const std::size_t n = xyz.size() / 3;
    const std::size_t nf = facet_offsets.size() - 1;
    if (n > static_cast<std::size_t>(INT_MAX / 3) ||
        nf > static_cast<std::size_t>(INT_MAX)) {
      throw std::invalid_argument("the PLC exceeds TetGen's int indices");
    }
    if (facet_offsets[nf] != facet_vertices.size()) {
      throw std::invalid_argument("facet offsets do not end at the vertex count");
    }
    tetgenio in;
    tetgenio out;
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(n);
    // tetgenio's destructor releases its arrays with delete[].
    in.pointlist = new REAL[xyz.size()];
    for (std::size_t k = 0; k < xyz.size(); ++k) in.pointlist[k] = xyz[k];
    in.numberoffacets = static_cast<int>(nf);
    in.facetlist = new tetgenio::facet[nf];
    in.facetmarkerlist = new int[nf];
    for (std::size_t f = 0; f < nf; ++f) {
      tetgenio::facet& fa = in.facetlist[f];
      tetgenio::init(&fa);
      fa.numberofpolygons = 1;
      fa.polygonlist = new tetgenio::polygon[1];
      tetgenio::polygon& p = fa.polygonlist[0];
      tetgenio::init(&p);
      const std::uint32_t a = facet_offsets[f], b = facet_offsets[f + 1];
      if (b < a + 3) throw std::invalid_argument("a facet has fewer than 3 vertices");
      p.numberofvertices = static_cast<int>(b - a);
      p.vertexlist = new int[b - a];
      for (std::uint32_t k = a; k < b; ++k) {
        if (facet_vertices[k] >= n) throw std::invalid_argument("facet vertex out of range");
        p.vertexlist[k - a] = static_cast<int>(facet_vertices[k]);
      }
      in.facetmarkerlist[f] = static_cast<int>(f + 1);
    }
    in.numberofregions = static_cast<int>(regions.size() / 5);
    if (in.numberofregions > 0) {
      in.regionlist = new REAL[regions.size()];
      for (std::size_t k = 0; k < regions.size(); ++k) in.regionlist[k] = regions[k];
    }
    std::string sw(switches.data(), switches.size());
    std::vector<char> buf(sw.begin(), sw.end());
    buf.push_back('\0');
    ::tetrahedralize(buf.data(), &in, &out);

    if (out.numberofcorners != 4) {
      throw std::logic_error("TetGen returned " + std::to_string(out.numberofcorners) +
                             "-node tetrahedra, expected 4");
    }
    PlcMesh m;
    const std::size_t np = static_cast<std::size_t>(out.numberofpoints);
    m.points.reserve(3 * np);
    for (std::size_t k = 0; k < 3 * np; ++k) m.points.push_back(out.pointlist[k]);
    const std::size_t nt = static_cast<std::size_t>(out.numberoftetrahedra);
    m.tets.reserve(4 * nt);
    for (std::size_t k = 0; k < 4 * nt; ++k) {
      check_index(out.tetrahedronlist[k], np, "tetrahedron");
      m.tets.push_back(static_cast<std::uint32_t>(out.tetrahedronlist[k]));
    }
    if (out.numberoftetrahedronattributes > 0) {
      const int na = out.numberoftetrahedronattributes;
      m.tet_attributes.reserve(nt);
      for (std::size_t t = 0; t < nt; ++t) {
        m.tet_attributes.push_back(out.tetrahedronattributelist[t * na]);
      }
    }
    const std::size_t ntf = static_cast<std::size_t>(out.numberoftrifaces);
    m.faces.reserve(3 * ntf);
    m.face_markers.reserve(ntf);
    for (std::size_t k = 0; k < ntf; ++k) {
      for (int c = 0; c < 3; ++c) {
        const int v = out.trifacelist[3 * k + c];
        check_index(v, np, "face");
        m.faces.push_back(static_cast<std::uint32_t>(v));
      }
      m.face_markers.push_back(out.trifacemarkerlist ? out.trifacemarkerlist[k] : 0);
    }
    return m;
  } catch (int code) {
    throw std::runtime_error("TetGen error " + std::to_string(code) + ": " + terrane::describe_tetgen_code(code));
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("TetGen: ") + e.what());
  } catch (...) {
    throw std::runtime_error("TetGen: unknown C++ exception");
  }
}

}  // namespace tetgen_plc
}  // namespace terrane
