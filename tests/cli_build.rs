//! `terrane build`: a project to a model directory, then `validate` and
//! `export` on it; bad input exits 1 with a one-line message.

#[path = "support/cli.rs"]
mod cli;
use cli::terrane;

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    cli::scratch("cli-build", name)
}

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn build_writes_a_valid_model_and_its_boundary() {
    let out = scratch("ok");
    let o = terrane(&[
        "build",
        &data("project.toml"),
        "-o",
        &out.display().to_string(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{}{}",
        stdout,
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("topology: valid"), "{stdout}");
    assert!(stdout.contains("Granite"), "{stdout}");
    assert!(out.join("model.bin").is_file());
    // Appended raw binary after an XML header.
    let vtu = std::fs::read(out.join("boundary.vtu")).unwrap();
    let has = |w: &str| vtu.windows(w.len()).any(|x| x == w.as_bytes());
    assert!(has("UnstructuredGrid") && has("\"formation\""));
    // The saved model loads and validates on its own.
    let v = terrane(&["validate", &out.display().to_string()]);
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn build_rejects_bad_input_with_one_line() {
    let out = scratch("bad");
    let o = terrane(&[
        "build",
        "no/such/project.toml",
        "-o",
        &out.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("no/such/project.toml"), "{err}");
    assert!(!out.exists(), "nothing written for a failed build");
    let o = terrane(&[
        "build",
        &data("project.toml"),
        "--backend",
        "magic",
        "-o",
        &out.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown back end `magic`"));
}

/// `terrane locate` on a built model: every site that kept its own colour
/// is located in its own formation, a point outside the box is `outside`,
/// and bad input exits 1 naming the file and line.
#[test]
fn locate_gives_each_site_its_own_formation() {
    use terrane::data::FormationKind;
    let out = scratch("locate");
    let o = terrane(&[
        "build",
        &data("project.toml"),
        "-o",
        &out.display().to_string(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let file = terrane::model_file::load_model_dir(&out).unwrap();
    let b = file.bounds();
    let inside = |p: glam::DVec3| (0..3).all(|k| p[k] > b.min[k] && p[k] < b.max[k]);
    let mut csv = String::from("id,x,y,z\n");
    let mut want = Vec::new();
    for (i, s) in file.sites().iter().enumerate() {
        let kind = file.formations().get(s.formation).unwrap().kind;
        if kind == FormationKind::Formation && inside(s.position) && want.len() < 200 {
            csv.push_str(&format!(
                "s{i},{},{},{}\n",
                s.position.x, s.position.y, s.position.z
            ));
            want.push(file.formations().get(s.formation).unwrap().name.clone());
        }
    }
    assert!(!want.is_empty());
    csv.push_str(&format!("far,{},{},{}\n", b.max.x + 1e4, b.min.y, b.min.z));
    let pts = out.join("points.csv");
    std::fs::write(&pts, csv).unwrap();
    let res = out.join("located.csv");
    let o = terrane(&[
        "locate",
        &out.display().to_string(),
        &pts.display().to_string(),
        "-o",
        &res.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&res).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("id,x,y,z,formation,region,distance,site")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), want.len() + 1);
    for (r, w) in rows.iter().zip(&want) {
        assert_eq!(r[4], w, "{r:?}");
        // The site itself is its own nearest site.
        assert_eq!(r[6].parse::<f64>().unwrap(), 0.0, "{r:?}");
        assert_ne!(r[5], "0", "a formation site is in a region: {r:?}");
    }
    assert_eq!(rows.last().unwrap()[4], "outside");
    // A malformed points file: exit 1, one line naming file and line.
    std::fs::write(&pts, "x,y,z\n1,2,3\n1,2\n").unwrap();
    let o = terrane(&[
        "locate",
        &out.display().to_string(),
        &pts.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("points.csv:3"), "{err}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// `terrane section`: a map and a vertical section of a built model are
/// PNGs whose plot pixels carry the formations' colours; `build` draws the
/// overview; a plane outside the box exits 1.
#[test]
fn section_draws_formation_colours() {
    let out = scratch("section");
    let o = terrane(&[
        "build",
        &data("project.toml"),
        "-o",
        &out.display().to_string(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.join("overview.png").is_file(),
        "build draws the overview"
    );
    let file = terrane::model_file::load_model_dir(&out).unwrap();
    let colours: Vec<[u8; 3]> = file.formations().iter().map(|(_, f)| f.color.0).collect();
    let c = file.bounds().center();
    // The project's layers are flat-lying: a horizontal slice may cut one.
    for (plane, png, least) in [
        ("map".to_string(), "map.png", 2),
        (format!("y={}", c.y), "sec.png", 2),
        (format!("z={}", c.z), "slice.png", 1),
    ] {
        let p = out.join(png);
        let o = terrane(&[
            "section",
            &out.display().to_string(),
            "--plane",
            &plane,
            "-o",
            &p.display().to_string(),
        ]);
        assert!(
            o.status.success(),
            "{plane}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&p).unwrap()));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        let px: Vec<[u8; 3]> = buf[..info.buffer_size()]
            .chunks(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let shown = colours
            .iter()
            .filter(|c| px.iter().filter(|p| p == c).count() > 200)
            .count();
        assert!(shown >= least, "{plane}: {shown} formation colours drawn");
    }
    let o = terrane(&[
        "section",
        &out.display().to_string(),
        "--plane",
        &format!("x={}", file.bounds().max.x + 1e5),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("misses the model box"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// Runs `terrane build PROJECT -o OUT --smooth --no-overview`, asserts it
/// succeeded with every site honoured and no self-intersection, and
/// returns the written model.
fn build_smoothed(project: &str, out: &Path) -> terrane::model_file::ModelFile {
    let o_dir = out.display().to_string();
    let o = terrane(&["build", project, "-o", &o_dir, "--smooth", "--no-overview"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("(100.00%), self-intersections: 0"),
        "{stdout}"
    );
    terrane::model_file::load_model_dir(out).unwrap()
}

/// `terrane build --smooth` writes the smoothed model and its report;
/// `terrane smooth` does the same for a saved raw model; a bad method is
/// a one-line user error. On the demo's data at its small resolution (the
/// tests/data project is `build_smooth_succeeds_on_the_example_project`).
#[test]
fn build_smooth_and_smooth_write_the_smoothed_model() {
    let proj = scratch("smooth-project");
    let res = terrane::demo::cadomian::SMALL_RESOLUTION.to_string();
    let p = proj.display().to_string();
    let o = terrane(&["demo", "--write-project", &p, "--resolution", &res]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let project = proj.join("project.toml").display().to_string();
    let out = scratch("smooth");
    let file = build_smoothed(&project, &out);
    let t = &file.model().topology();
    assert!(
        t.faces().all(|f| t.face_loops(f)[0].len() == 3),
        "smoothed faces are triangles"
    );
    let raw = scratch("smooth-raw");
    let r_dir = raw.display().to_string();
    let o = terrane(&["build", &project, "-o", &r_dir, "-q", "--no-overview"]);
    assert!(o.status.success());
    let sm = raw.join("smoothed").display().to_string();
    let o = terrane(&[
        "smooth", &r_dir, "--method", "taubin", "--sweeps", "20", "-o", &sm,
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("smoothing: "), "{stdout}");
    assert!(raw.join("smoothed/model.bin").is_file());
    let o = terrane(&["smooth", &r_dir, "--method", "magic"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unknown smoothing `magic`"), "{err}");
    for d in [&out, &raw, &proj] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// `terrane build --smooth` on the example project (faults, a map, drill
/// holes, surfaces, points: every reader) writes the smoothed model. It
/// used to end with 3 self-intersections and exit 2 (issue 16, item 5).
#[test]
fn build_smooth_succeeds_on_the_example_project() {
    let out = scratch("smooth-example");
    let file = build_smoothed(&data("project.toml"), &out);
    file.model().validate().unwrap();
    std::fs::remove_dir_all(&out).unwrap();
}
