// OpenMesh's decimater behind the cxx bridge of src/native/openmesh.rs.
//
// Decimation is a sequence of halfedge collapses chosen by
// OpenMesh::Decimater::DecimaterT. Two modules decide:
//
// * ModQuadricT (non-binary, no bound) orders the collapses by the
//   Garland-Heckbert quadric error, so flat regions go first;
// * ModToleranceT (below, binary) vetoes every collapse after which some
//   original vertex would be farther than the tolerance from the surface:
//   vertically (height fields, DEMs) or in 3D.
//
// OpenMesh's own ModHausdorffT is not used: it accepts any point against a
// degenerate triangle, redistributes points into faces whose vertices the
// decimater does not re-evaluate (so later collapses can break the bound),
// and measures no vertical error.
#include "terrane/cpp/openmesh_decimate.h"
#include "terrane/src/native/openmesh.rs.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModBaseT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace terrane {
namespace openmesh {

namespace {

// Double precision points: the default Vec3f would cost seven digits.
struct Traits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using Mesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;
using Vec3 = OpenMesh::Vec3d;

// Exact plan-view orientation (CGAL's filtered predicate), so that the
// height-field test never accepts a fold-over because of rounding.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
int plan_orientation(const Vec3& a, const Vec3& b, const Vec3& c) {
  const auto o = CGAL::orientation(Kernel::Point_2(a[0], a[1]),
                                   Kernel::Point_2(b[0], b[1]),
                                   Kernel::Point_2(c[0], c[1]));
  return o == CGAL::LEFT_TURN ? 1 : (o == CGAL::RIGHT_TURN ? -1 : 0);
}

double cross2(const Vec3& u, const Vec3& v) { return u[0] * v[1] - u[1] * v[0]; }

// Squared distance from p to the triangle (a, b, c): the closest point is
// found by classifying p against the Voronoi regions of the triangle's
// vertices, edges and interior (Ericson, Real-Time Collision Detection,
// 5.1.5). NaN for a degenerate triangle, which then accepts nothing.
double squared_distance_to_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                    const Vec3& c) {
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const Vec3 ap = p - a;
  const double d1 = ab | ap;
  const double d2 = ac | ap;
  if (d1 <= 0.0 && d2 <= 0.0) return ap.sqrnorm();
  const Vec3 bp = p - b;
  const double d3 = ab | bp;
  const double d4 = ac | bp;
  if (d3 >= 0.0 && d4 <= d3) return bp.sqrnorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    return (ap - ab * (d1 / (d1 - d3))).sqrnorm();
  }
  const Vec3 cp = p - c;
  const double d5 = ab | cp;
  const double d6 = ac | cp;
  if (d6 >= 0.0 && d5 <= d6) return cp.sqrnorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    return (ap - ac * (d2 / (d2 - d6))).sqrnorm();
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return (bp - (c - b) * w).sqrnorm();
  }
  const double denom = va + vb + vc;
  if (!(denom > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return (ap - ab * (vb / denom) - ac * (vc / denom)).sqrnorm();
}

// Binary decimation module: a collapse is legal only if every original
// vertex that the collapse affects stays within the tolerance of one of
// the new faces. Invariant: every original vertex that is no longer a mesh
// vertex (a "sample") is stored on exactly one face, and lies within the
// tolerance of that face.
template <class MeshT>
class ModToleranceT : public OpenMesh::Decimater::ModBaseT<MeshT> {
 public:
  DECIMATING_MODULE(ModToleranceT, MeshT, Tolerance);

  explicit ModToleranceT(MeshT& mesh) : Base(mesh, true), mesh_(mesh) {
    mesh_.add_property(samples_);
  }
  ~ModToleranceT() override { mesh_.remove_property(samples_); }

  // `orientation` is the plan-view orientation every face keeps in
  // vertical mode (+1 or -1); ignored otherwise.
  void configure(double tolerance, bool vertical, int orientation) {
    // Shrink the bound by a relative 1e-9 so that a caller re-measuring the
    // error with other rounding still finds it within `tolerance`.
    tolerance_ = tolerance * (1.0 - 1e-9);
    vertical_ = vertical;
    orientation_ = orientation;
  }

  std::size_t violations() const { return violations_; }

  void initialize() override {
    for (const auto fh : mesh_.faces()) mesh_.property(samples_, fh).clear();
    violations_ = 0;
  }

  float collapse_priority(const CollapseInfo& ci) override {
    // The decimater asks this for every outgoing halfedge of every vertex
    // it re-evaluates: reuse the buffers instead of allocating each time.
    after_.clear();
    for (auto vf = mesh_.cvf_iter(ci.v0); vf.is_valid(); ++vf) {
      const auto fh = *vf;
      if (fh == ci.fl || fh == ci.fr) continue;  // these two disappear
      const auto before = corners(fh, ci, false);
      const auto moved = corners(fh, ci, true);
      if (!shape_ok(before, moved)) return Base::ILLEGAL_COLLAPSE;
      after_.push_back(moved);
    }
    if (!covered(ci.p0)) return Base::ILLEGAL_COLLAPSE;
    for (auto vf = mesh_.cvf_iter(ci.v0); vf.is_valid(); ++vf) {
      for (const Vec3& s : mesh_.property(samples_, *vf)) {
        if (!covered(s)) return Base::ILLEGAL_COLLAPSE;
      }
    }
    return Base::LEGAL_COLLAPSE;
  }

  // Remember the faces around v0 before the collapse: they are the only
  // ones that change, and the decimater re-evaluates exactly their
  // vertices afterwards (the one-ring of v0), so samples may only move
  // into them.
  void preprocess_collapse(const CollapseInfo& ci) override {
    pending_.clear();
    survivors_.clear();
    for (auto vf = mesh_.cvf_iter(ci.v0); vf.is_valid(); ++vf) {
      auto& stored = mesh_.property(samples_, *vf);
      pending_.insert(pending_.end(), stored.begin(), stored.end());
      stored.clear();
      if (*vf != ci.fl && *vf != ci.fr) survivors_.push_back(*vf);
    }
    pending_.push_back(ci.p0);
  }

  void postprocess_collapse(const CollapseInfo&) override {
    for (const Vec3& s : pending_) {
      typename Mesh::FaceHandle best;
      double best_error = std::numeric_limits<double>::infinity();
      for (const auto fh : survivors_) {
        const double e = error(s, corners_now(fh));
        if (e < best_error) {
          best_error = e;
          best = fh;
        }
      }
      // collapse_priority() accepted this collapse with the same faces and
      // the same measure, so a sample outside the bound is a logic error;
      // count it rather than throw through OpenMesh's loop.
      if (!best.is_valid() || !(best_error <= tolerance_)) {
        ++violations_;
        if (!best.is_valid()) continue;
      }
      mesh_.property(samples_, best).push_back(s);
    }
    pending_.clear();
    survivors_.clear();
  }

 private:
  // Some face in after_ (the faces as the collapse under test would leave
  // them) is within the tolerance of the original vertex `s`.
  bool covered(const Vec3& s) const {
    for (const auto& tri : after_) {
      if (error(s, tri) <= tolerance_) return true;
    }
    return false;
  }

  std::array<Vec3, 3> corners_now(typename Mesh::FaceHandle fh) const {
    std::array<Vec3, 3> out;
    int k = 0;
    for (auto fv = mesh_.cfv_iter(fh); fv.is_valid() && k < 3; ++fv) {
      out[k++] = mesh_.point(*fv);
    }
    return out;
  }

  // The face's corners, with v0 moved onto v1 when `moved`.
  std::array<Vec3, 3> corners(typename Mesh::FaceHandle fh,
                              const CollapseInfo& ci, bool moved) const {
    std::array<Vec3, 3> out;
    int k = 0;
    for (auto fv = mesh_.cfv_iter(fh); fv.is_valid() && k < 3; ++fv) {
      out[k++] = (moved && *fv == ci.v0) ? ci.p1 : mesh_.point(*fv);
    }
    return out;
  }

  // A moved face must stay a proper triangle facing the same way: in plan
  // view for height fields (so the result is still a height field), by
  // its normal otherwise (no fold-over).
  bool shape_ok(const std::array<Vec3, 3>& before,
                const std::array<Vec3, 3>& after) const {
    if (vertical_) {
      return plan_orientation(after[0], after[1], after[2]) == orientation_;
    }
    const Vec3 n0 = (before[1] - before[0]) % (before[2] - before[0]);
    const Vec3 n1 = (after[1] - after[0]) % (after[2] - after[0]);
    return (n0 | n1) > 0.0;
  }

  // Error of the original vertex `s` against a triangle: its vertical
  // distance if the triangle covers it in plan view (infinity otherwise),
  // or its 3D distance.
  double error(const Vec3& s, const std::array<Vec3, 3>& t) const {
    if (!vertical_) {
      return std::sqrt(squared_distance_to_triangle(s, t[0], t[1], t[2]));
    }
    // Exact plan-view bounding-box rejection before the predicates.
    for (int axis = 0; axis < 2; ++axis) {
      const double lo = std::min({t[0][axis], t[1][axis], t[2][axis]});
      const double hi = std::max({t[0][axis], t[1][axis], t[2][axis]});
      if (s[axis] < lo || s[axis] > hi) {
        return std::numeric_limits<double>::infinity();
      }
    }
    const int o = orientation_;
    if (plan_orientation(t[0], t[1], s) * o < 0 ||
        plan_orientation(t[1], t[2], s) * o < 0 ||
        plan_orientation(t[2], t[0], s) * o < 0) {
      return std::numeric_limits<double>::infinity();
    }
    const Vec3 ab = t[1] - t[0];
    const Vec3 ac = t[2] - t[0];
    const Vec3 as = s - t[0];
    const double area = cross2(ab, ac);
    if (area == 0.0) return std::numeric_limits<double>::infinity();
    const double lb = cross2(as, ac) / area;
    const double lc = cross2(ab, as) / area;
    const double z = t[0][2] + lb * ab[2] + lc * ac[2];
    return std::fabs(s[2] - z);
  }

  MeshT& mesh_;
  OpenMesh::FPropHandleT<std::vector<Vec3>> samples_;
  double tolerance_ = 0.0;
  bool vertical_ = false;
  int orientation_ = 1;
  std::size_t violations_ = 0;
  std::vector<std::array<Vec3, 3>> after_;
  std::vector<Vec3> pending_;
  std::vector<typename Mesh::FaceHandle> survivors_;
};

Decimated run(rust::Slice<const double> xyz,
              rust::Slice<const std::uint32_t> triangles, double max_error,
              bool vertical_only, std::int32_t orientation) {
  if (xyz.size() % 3 != 0 || triangles.size() % 3 != 0) {
    throw std::invalid_argument("array lengths are not multiples of 3");
  }
  if (!(max_error >= 0.0) || !std::isfinite(max_error)) {
    throw std::invalid_argument("the error bound must be finite and >= 0");
  }
  if (vertical_only && orientation != 1 && orientation != -1) {
    throw std::invalid_argument("plan orientation must be +1 or -1");
  }
  const std::size_t n = xyz.size() / 3;
  Mesh mesh;
  OpenMesh::VPropHandleT<std::uint32_t> origin;
  mesh.add_property(origin);
  std::vector<Mesh::VertexHandle> handles;
  handles.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto vh = mesh.add_vertex(Vec3(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]));
    mesh.property(origin, vh) = static_cast<std::uint32_t>(k);
    handles.push_back(vh);
  }
  for (std::size_t t = 0; t < triangles.size() / 3; ++t) {
    std::array<Mesh::VertexHandle, 3> corner;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = triangles[3 * t + k];
      if (v >= n) {
        throw std::invalid_argument("triangle " + std::to_string(t) +
                                    " names vertex " + std::to_string(v) +
                                    " of " + std::to_string(n));
      }
      corner[k] = handles[v];
    }
    if (!mesh.add_face(corner[0], corner[1], corner[2]).is_valid()) {
      throw std::invalid_argument(
          "triangle " + std::to_string(t) +
          " makes the surface non-manifold (OpenMesh rejected it)");
    }
  }

  using Decimater = OpenMesh::Decimater::DecimaterT<Mesh>;
  Decimater decimater(mesh);
  OpenMesh::Decimater::ModQuadricT<Mesh>::Handle quadric;
  ModToleranceT<Mesh>::Handle tolerance;
  decimater.add(quadric);
  decimater.add(tolerance);
  decimater.module(quadric).unset_max_err();
  decimater.module(tolerance).configure(max_error, vertical_only, orientation);
  if (!decimater.initialize()) {
    throw std::logic_error("OpenMesh decimater rejected its modules");
  }
  decimater.decimate();
  if (decimater.module(tolerance).violations() != 0) {
    throw std::logic_error(
        std::to_string(decimater.module(tolerance).violations()) +
        " original vertices ended outside the error bound");
  }
  mesh.garbage_collection();

  // Number the vertices still used by a face in ascending input order.
  // Numbering by the stored input index, not by OpenMesh's handles, keeps
  // the result independent of how garbage collection reorders vertices.
  constexpr std::uint32_t kUnused = 0xFFFFFFFFu;
  std::vector<std::uint32_t> compact(n, kUnused);
  for (const auto fh : mesh.faces()) {
    for (const auto vh : mesh.fv_range(fh)) compact[mesh.property(origin, vh)] = 0;
  }
  Decimated out;
  std::uint32_t next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (compact[k] != kUnused) {
      compact[k] = next++;
      out.kept.push_back(static_cast<std::uint32_t>(k));
    }
  }
  out.triangles.reserve(3 * mesh.n_faces());
  for (const auto fh : mesh.faces()) {
    for (const auto vh : mesh.fv_range(fh)) {
      out.triangles.push_back(compact[mesh.property(origin, vh)]);
    }
  }
  return out;
}

}  // namespace

Decimated decimate(rust::Slice<const double> xyz,
                   rust::Slice<const std::uint32_t> triangles,
                   double max_error, bool vertical_only,
                   std::int32_t plan_orientation_sign) {
  // Turn every exception into std::runtime_error, the only kind cxx maps
  // to a Rust Err; `catch (...)` keeps anything else from terminating the
  // process at the FFI boundary.
  try {
    return run(xyz, triangles, max_error, vertical_only, plan_orientation_sign);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("OpenMesh decimation: ") + e.what());
  } catch (...) {
    throw std::runtime_error("OpenMesh decimation: unknown C++ exception");
  }
}

}  // namespace openmesh
}  // namespace terrane
