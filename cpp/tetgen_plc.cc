// TetGen 1.5 (Debian's libtet) PLC meshing behind the cxx bridge of
// src/native/tetgen_plc.rs.
#include "terrane/cpp/tetgen_plc.h"
#include "terrane/src/native/tetgen_plc.rs.h"

// TETLIBRARY (set in build.rs) makes terminatetetgen() throw instead of
// calling exit().
#include <tetgen.h>

#include "tetgen_codes.h"

#include <chrono>
#include <climits>
#include <cstdint>
#include <functional>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

namespace terrane {
namespace tetgen_plc {

namespace {

void check_index(int v, std::size_t n, const char* what) {
  if (v < 0 || static_cast<std::size_t>(v) >= n) {
    throw std::logic_error(std::string("TetGen returned ") + what + " vertex " +
                           std::to_string(v) + " of " + std::to_string(n));
  }
}

// TetGen's output as plain vectors: built in the child, sent through the
// pipe, turned into the bridge's PlcMesh in the parent.
struct Raw {
  std::vector<double> points;
  std::vector<std::uint32_t> tets;
  std::vector<double> tet_attributes;
  std::vector<std::uint32_t> faces;
  std::vector<std::int32_t> face_markers;
};

void write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) ::_exit(3);  // the parent reports a short message
    p += k;
    n -= static_cast<std::size_t>(k);
  }
}

template <typename T>
void send(int fd, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  write_all(fd, &n, sizeof n);
  if (n > 0) write_all(fd, v.data(), n * sizeof(T));
}

// Reads vectors back from the child's bytes, checking every length.
struct Reader {
  const std::vector<char>& buf;
  std::size_t at = 0;
  template <typename T>
  std::vector<T> take() {
    std::uint64_t n = 0;
    if (buf.size() - at < sizeof n) throw std::logic_error("truncated TetGen output");
    std::memcpy(&n, buf.data() + at, sizeof n);
    at += sizeof n;
    if (n > (buf.size() - at) / sizeof(T)) throw std::logic_error("truncated TetGen output");
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n > 0) std::memcpy(v.data(), buf.data() + at, n * sizeof(T));
    at += n * sizeof(T);
    return v;
  }
};

const char* signal_name(int sig) {
  switch (sig) {
    case SIGSEGV:
      return "SIGSEGV, a segmentation fault";
    case SIGABRT:
      return "SIGABRT, a failed assertion or abort";
    case SIGBUS:
      return "SIGBUS";
    case SIGFPE:
      return "SIGFPE";
    case SIGKILL:
      return "SIGKILL, killed (out of memory?)";
    default:
      return "a signal";
  }
}

}  // namespace

// Runs `work` in a forked child and returns its result. Debian's TetGen
// keeps its assertions (abort()) and, on some inputs that pass every
// check made before it is called, corrupts its memory pools (SIGSEGV
// after tetrahedralize returns): in a child, that kills only the child,
// and the caller gets an exception. The child touches nothing of the
// parent's state: it computes, writes its bytes to the pipe and _exits
// (no destructors, no atexit handlers, no flushed stdio of the parent).
// The parent reads until end of file before waiting, so a result larger
// than the pipe buffer cannot dead-lock. With `limit_ms` > 0 the parent
// waits for the child's bytes at most that long and then kills it:
// TetGen 1.5's refinement need not terminate on some inputs, and a
// caller must get an error in bounded time rather than a hung process.
Raw run_guarded(const std::function<Raw()>& work, std::uint64_t limit_ms) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    std::uint8_t ok = 1;
    Raw r;
    std::string err;
    try {
      r = work();
    } catch (int code) {
      ok = 0;
      err = "TetGen error " + std::to_string(code) + ": " + terrane::describe_tetgen_code(code);
    } catch (const std::exception& e) {
      ok = 0;
      err = std::string("TetGen: ") + e.what();
    } catch (...) {
      ok = 0;
      err = "TetGen: unknown C++ exception";
    }
    write_all(fds[1], &ok, 1);
    if (ok) {
      send(fds[1], r.points);
      send(fds[1], r.tets);
      send(fds[1], r.tet_attributes);
      send(fds[1], r.faces);
      send(fds[1], r.face_markers);
    } else {
      send(fds[1], std::vector<char>(err.begin(), err.end()));
    }
    ::close(fds[1]);
    ::_exit(0);
  }
  ::close(fds[1]);
  int status = 0;
  const auto reap = [&] {
    while (::waitpid(pid, &status, 0) < 0) {
      if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
  };
  const auto stop = [&](const std::string& why) {
    ::kill(pid, SIGKILL);
    ::close(fds[0]);
    reap();
    throw std::runtime_error(why);
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(limit_ms);
  std::vector<char> buf;
  char chunk[1 << 16];
  for (;;) {
    int wait_ms = -1;
    if (limit_ms > 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            deadline - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) {
        std::ostringstream seconds;
        seconds << static_cast<double>(limit_ms) / 1000.0;
        stop("TetGen did not finish within its time limit of " + seconds.str() +
             " s and was stopped (its refinement need not end on inputs with small angles: "
             "a lower quality bound, a Steiner cap, a remeshed boundary or a longer limit)");
      }
      wait_ms = static_cast<int>(std::min<long long>(left, INT_MAX));
    }
    pollfd ready{fds[0], POLLIN, 0};
    const int n = ::poll(&ready, 1, wait_ms);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) stop(std::string("poll: ") + std::strerror(errno));
    if (n == 0) continue;  // the deadline, checked above
    const ssize_t k = ::read(fds[0], chunk, sizeof chunk);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) break;
    buf.insert(buf.end(), chunk, chunk + k);
  }
  ::close(fds[0]);
  reap();
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    throw std::runtime_error("TetGen crashed (signal " + std::to_string(sig) + ", " +
                             signal_name(sig) + ") on this PLC; nothing was returned");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || buf.empty()) {
    throw std::runtime_error("TetGen's child process failed (exit status " +
                             std::to_string(WEXITSTATUS(status)) + ")");
  }
  Reader rd{buf};
  rd.at = 1;
  if (buf[0] == 0) {
    const std::vector<char> msg = rd.take<char>();
    throw std::runtime_error(std::string(msg.begin(), msg.end()));
  }
  Raw r;
  r.points = rd.take<double>();
  r.tets = rd.take<std::uint32_t>();
  r.tet_attributes = rd.take<double>();
  r.faces = rd.take<std::uint32_t>();
  r.face_markers = rd.take<std::int32_t>();
  return r;
}

namespace {

template <typename T>
rust::Vec<T> to_rust(const std::vector<T>& v) {
  rust::Vec<T> out;
  out.reserve(v.size());
  for (const T& x : v) out.push_back(x);
  return out;
}

}  // namespace

Raw mesh_in_child(rust::Slice<const double> xyz,
                           rust::Slice<const std::uint32_t> facet_offsets,
                           rust::Slice<const std::uint32_t> facet_vertices,
                           rust::Slice<const double> regions,
                           rust::Str switches) {
  {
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
    Raw m;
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
  }
}

PlcMesh tetrahedralize_plc(rust::Slice<const double> xyz,
                           rust::Slice<const std::uint32_t> facet_offsets,
                           rust::Slice<const std::uint32_t> facet_vertices,
                           rust::Slice<const double> regions,
                           rust::Str switches, std::uint64_t limit_ms) {
  // The slices stay valid in the child: fork copies the address space.
  const Raw r = run_guarded(
      [&] { return mesh_in_child(xyz, facet_offsets, facet_vertices, regions, switches); },
      limit_ms);
  PlcMesh m;
  m.points = to_rust(r.points);
  m.tets = to_rust(r.tets);
  m.tet_attributes = to_rust(r.tet_attributes);
  m.faces = to_rust(r.faces);
  m.face_markers = to_rust(r.face_markers);
  return m;
}

void crash_guarded_child_for_tests(std::int32_t kind, std::uint64_t limit_ms) {
  run_guarded([kind]() -> Raw {
    if (kind == 0) {
      // A real invalid write, like TetGen's: raise(SIGSEGV) would only
      // run the Rust runtime's stack-overflow handler and return.
      volatile int* volatile p = nullptr;
      *p = 1;
    }
    if (kind == 1) std::abort();
    if (kind == 2) throw 2;
    if (kind == 3) {
      for (;;) ::pause();  // a refinement that never ends
    }
    return Raw{};
  }, limit_ms);
}

}  // namespace tetgen_plc
}  // namespace terrane
