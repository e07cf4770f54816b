//! Build script: compiles the C++ shims in `cpp/` and links CGAL, TetGen and
//! OpenMesh for the default `native` build. With `--features pure-rust` it
//! returns before doing anything, so no C++ compiler or system library is
//! needed.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let pure = std::env::var_os("CARGO_FEATURE_PURE_RUST").is_some();
    let native = std::env::var_os("CARGO_FEATURE_NATIVE").is_some();
    // `pure-rust` wins over `native`: then nothing is compiled or linked.
    if native && !pure {
        #[cfg(feature = "native")]
        native_build::run();
    }
}

#[cfg(feature = "native")]
mod native_build {
    use std::path::Path;

    /// One system library the native build needs: a header to find and the
    /// Debian package that provides it.
    struct Requirement {
        what: &'static str,
        header: &'static str,
        package: &'static str,
    }

    const REQUIREMENTS: &[Requirement] = &[
        Requirement {
            what: "CGAL",
            header: "CGAL/Delaunay_triangulation_3.h",
            package: "libcgal-dev",
        },
        Requirement {
            what: "GMP",
            header: "gmp.h",
            package: "libgmp-dev",
        },
        Requirement {
            what: "MPFR",
            header: "mpfr.h",
            package: "libmpfr-dev",
        },
        Requirement {
            what: "TetGen",
            header: "tetgen.h",
            package: "libtet1.5-dev",
        },
        Requirement {
            what: "OpenMesh",
            header: "OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh",
            package: "libopenmesh-dev",
        },
    ];

    fn include_dirs() -> Vec<String> {
        let mut dirs = vec!["/usr/include".to_string(), "/usr/local/include".to_string()];
        if let Ok(extra) = std::env::var("TERRANE_INCLUDE_DIRS") {
            dirs.extend(extra.split(':').filter(|s| !s.is_empty()).map(String::from));
        }
        dirs
    }

    /// Where the compiler looks anyway: the include dirs plus Debian's
    /// multiarch directory (`/usr/include/x86_64-linux-gnu`, home of
    /// `gmp.h`). Only used to check for headers, never passed as `-I`.
    fn header_search_dirs() -> Vec<String> {
        let mut dirs = include_dirs();
        let target = std::env::var("TARGET").unwrap_or_default();
        let parts: Vec<&str> = target.split('-').collect();
        if let [arch, _vendor, "linux", env] = parts.as_slice() {
            dirs.push(format!("/usr/include/{arch}-linux-{env}"));
        }
        dirs
    }

    fn check_requirements() {
        let dirs = header_search_dirs();
        for req in REQUIREMENTS {
            let found = dirs.iter().any(|d| Path::new(d).join(req.header).exists());
            if !found {
                panic!(
                    "\n\nterrane: {} was not found (no {} under {}); install it with \
                     `sudo apt-get install {}`, or build without native back ends with \
                     `cargo build --features pure-rust`.\n",
                    req.what,
                    req.header,
                    dirs.join(", "),
                    req.package
                );
            }
        }
    }

    pub fn run() {
        check_requirements();
        let shims = [
            "cpp/cgal_delaunay.cc",
            "cpp/tetgen_mesh.cc",
            "cpp/tetgen_plc.cc",
            "cpp/openmesh_decimate.cc",
            "cpp/cgal_remesh.cc",
        ];
        let bridges = [
            "src/delaunay/native.rs",
            "src/native/tetgen.rs",
            "src/native/tetgen_plc.rs",
            "src/native/openmesh.rs",
            "src/native/remesh.rs",
        ];
        let mut build = cxx_build::bridges(bridges);
        build
            .files(shims)
            .include("cpp")
            .std("c++17")
            .flag_if_supported("-frounding-math")
            .flag_if_supported("-Wno-unused-parameter")
            .define("TETLIBRARY", None)
            .opt_level(2);
        // CGAL's own release configuration: its assertions are compiled out
        // (input is validated in Rust before it reaches C++), as they would be
        // in any CGAL program built for speed; benchmarks compare against
        // that, not against a checked build. Debug builds keep them.
        if std::env::var("PROFILE").as_deref() == Ok("release") {
            build.define("CGAL_NDEBUG", None).opt_level(3);
        }
        for dir in include_dirs() {
            build.include(dir);
        }
        build.compile("terrane_native");
        for f in shims.iter().chain(bridges.iter()) {
            println!("cargo:rerun-if-changed={f}");
        }
        println!("cargo:rerun-if-changed=cpp");
        println!("cargo:rerun-if-env-changed=TERRANE_INCLUDE_DIRS");
        for lib in ["tet", "OpenMeshCore", "OpenMeshTools", "gmp", "mpfr"] {
            println!("cargo:rustc-link-lib={lib}");
        }
    }
}
