//! Building the demo data set from its [`Geology`](super::Geology): the
//! map, the sections, the drill holes and the faults as observations, and
//! the project files (`project.toml`, PLine/TSurf/ASC/CSV) that
//! `io::read_project` reads back to the same data.

use super::*;

/// What a polyline is drawn on, for the "above on the left" rule.
#[derive(Clone, Copy)]
enum Drawn {
    Map,
    Section { toward_viewer: DVec3 },
}

/// The data set with the files it is written as.
pub(super) struct Built {
    pub(super) data: GeoData,
    pub(super) files: Vec<(String, String)>,
    pub(super) project: (String, String),
}

/// The radial extent `(inner, outer)` of a fault surface at elevation z.
type Reach = Box<dyn Fn(f64) -> (f64, f64)>;

/// One `[[sources]]` entry as TOML lines (without the header).
struct SourceToml {
    comment: String,
    lines: Vec<String>,
}

/// Collects objects per GOCAD file, with the line each object starts at
/// (what the reader puts in provenance).
#[derive(Default)]
struct GocadFile {
    text: String,
    lines: u64,
}

impl GocadFile {
    fn push(&mut self, o: &GocadObject) -> u64 {
        let start = self.lines + 1;
        let t = write_gocad(std::slice::from_ref(o));
        self.lines += t.lines().count() as u64;
        self.text.push_str(&t);
        start
    }
}

struct Builder {
    res: f64,
    geo: Geology,
    table: FormationTable,
    data: GeoData,
    sources: Vec<SourceToml>,
    map: GocadFile,
    section_files: Vec<GocadFile>,
    faults_pl: GocadFile,
    faults_ts: GocadFile,
}

fn q(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn f(v: f64) -> String {
    // `{:?}` keeps a decimal point (TOML floats) and every digit.
    format!("{v:?}")
}

impl Builder {
    fn new(res: f64) -> Builder {
        let table = formations();
        Builder {
            res,
            geo: Geology::new(res),
            data: GeoData {
                formations: table.clone(),
                extent: Some(extent()),
                ..GeoData::default()
            },
            table,
            sources: Vec::new(),
            map: GocadFile::default(),
            section_files: (0..9).map(|_| GocadFile::default()).collect(),
            faults_pl: GocadFile::default(),
            faults_ts: GocadFile::default(),
        }
    }

    fn id(&self, name: &str) -> FormationId {
        self.table.id(name).expect("a demo unit")
    }

    /// Registers a source: its `SourceInfo`, and the TOML describing it.
    fn source(
        &mut self,
        format: &str,
        path: &str,
        uncertainty: f64,
        comment: String,
        extra: Vec<String>,
    ) -> SourceId {
        let id = SourceId(self.data.sources.len() as u32);
        self.data.sources.push(SourceInfo {
            path: path.to_string(),
            format: format.to_string(),
            step: Some(self.res),
            uncertainty,
            delta: None,
            adaptive: None,
            k: None,
            kappa: None,
            shift: None,
        });
        let mut lines = vec![format!("format = {}", q(format))];
        if format != "drillholes" {
            lines.push(format!("path = {}", q(path)));
        }
        lines.extend(extra);
        lines.push(format!("step = {}", f(self.res)));
        if uncertainty > 0.0 {
            lines.push(format!("uncertainty = {}", f(uncertainty)));
        }
        self.sources.push(SourceToml { comment, lines });
        id
    }

    /// Orients a polyline (local coordinates) so that `above` is on its
    /// left, by probing the geology beside its middle segment.
    fn orient(&self, mut line: Vec<DVec3>, above: &str, drawn: Drawn) -> Vec<DVec3> {
        let s = (line.len() - 1) / 2;
        let (a, b) = (line[s], line[s + 1]);
        let d = b - a;
        let left = match drawn {
            Drawn::Map => DVec3::Z.cross(DVec3::new(d.x, d.y, 0.0)).normalize(),
            Drawn::Section { toward_viewer: k } => k.cross(d - k * d.dot(k)).normalize(),
        };
        let mut probe = (a + b) * 0.5 + left * 40.0;
        if let Drawn::Map = drawn {
            probe.z = self.geo.local_elevation(probe.truncate()) - 1.0;
        }
        if self.geo.unit_at(ORIGIN + probe) != Some(above) {
            line.reverse();
        }
        line
    }

    /// A trace object: written to a GOCAD file (dips as vertex properties)
    /// and pushed to the data with a source of its own.
    #[allow(clippy::too_many_arguments)]
    fn trace(
        &mut self,
        file: Option<usize>,
        name: String,
        contact: Option<(&'static str, &'static str)>,
        section: Option<&Section>,
        lines: Vec<Vec<DVec3>>,
        dips: Option<Vec<Vec<TraceDip>>>,
        uncertainty: f64,
        comment: String,
    ) {
        let lines: Vec<Vec<DVec3>> = lines
            .into_iter()
            .map(|l| l.into_iter().map(|p| round3(ORIGIN + p)).collect())
            .collect();
        let mut o = GocadObject::new(GocadKind::PLine, name.clone());
        if dips.is_some() {
            o.properties = vec!["dip".into(), "dip_direction".into()];
        }
        for (k, l) in lines.iter().enumerate() {
            let mut chain = Vec::new();
            for (i, p) in l.iter().enumerate() {
                chain.push(o.vertices.len() as u32);
                o.vertices.push(*p);
                if let Some(d) = &dips {
                    let d = d[k][i];
                    o.vertex_properties.push(vec![d.dip, d.dip_direction]);
                }
            }
            o.polylines.push(chain);
        }
        let (gfile, path) = match (file, contact) {
            (Some(s), _) => (
                &mut self.section_files[s],
                format!("sections/section_{}.pl", s + 1),
            ),
            (None, Some(_)) => (&mut self.map, "map/contacts.pl".to_string()),
            (None, None) => (&mut self.faults_pl, "map/faults.pl".to_string()),
        };
        let line = gfile.push(&o);
        let mut extra = vec![format!("objects = [{}]", q(&name))];
        let kind = match contact {
            Some((a, b)) => {
                extra.push("role = \"contact-trace\"".into());
                extra.push(format!("above = {}", q(a)));
                extra.push(format!("below = {}", q(b)));
                TraceKind::Contact(Contact::new(self.id(a), self.id(b)).expect("distinct units"))
            }
            None => {
                extra.push("role = \"fault-trace\"".into());
                TraceKind::Fault
            }
        };
        let support = match section {
            Some(s) => {
                let (a, b) = (s.start + ORIGIN.truncate(), s.end + ORIGIN.truncate());
                extra.push("support = \"section\"".into());
                extra.push(format!(
                    "section = [[{}, {}], [{}, {}]]",
                    f(a.x),
                    f(a.y),
                    f(b.x),
                    f(b.y)
                ));
                Support::Section { start: a, end: b }
            }
            None => {
                // Vertices already lie on the DEM: no second draping.
                extra.push("support = \"map\"".into());
                extra.push("drape = false".into());
                Support::Map
            }
        };
        let src = self.source("gocad", &path, uncertainty, comment, extra);
        let dips = match dips {
            Some(d) => d
                .into_iter()
                .map(|l| l.into_iter().map(Some).collect())
                .collect(),
            None => lines.iter().map(|l| vec![None; l.len()]).collect(),
        };
        self.data.traces.push(Trace {
            name: name.clone(),
            kind,
            support,
            polylines: lines,
            dips,
            uncertainty,
            provenance: Provenance {
                source: Some(src),
                ..Provenance::object(path, name, line)
            },
        });
    }

    fn topography(&mut self) {
        let path = "dem.asc";
        let src = self.source(
            "asc",
            path,
            0.0,
            "The topography: an ESRI ASCII grid, triangulated (no decimation)".into(),
            vec!["role = \"topography\"".into()],
        );
        let mesh = self
            .geo
            .dem
            .triangulate()
            .expect("a grid of at least 3 × 3");
        self.data.surfaces.push(InterpretedSurface {
            name: "dem".into(),
            kind: SurfaceKind::Topography,
            mesh,
            provenance: Provenance {
                file: path.into(),
                line: None,
                object: Some("dem".into()),
                source: Some(src),
            },
        });
    }

    /// Map traces of the three band contacts, each split where a fault
    /// offsets it, and of the granite outcrop.
    fn map_contacts(&mut self) {
        for (k, &(inner, outer, r0)) in CONTACTS.iter().enumerate() {
            let gap = 150.0 / r0;
            let cut = match k {
                1 => Some(F1_THETA.to_radians()),
                0 => Some(F2_THETA.to_radians()),
                _ => None,
            };
            let (lo, hi) = (50f64.to_radians(), 130f64.to_radians());
            let spans = match cut {
                Some(c) => vec![(lo, c - gap), (c + gap, hi)],
                None => vec![(lo, hi)],
            };
            let mut lines = Vec::new();
            for (a, b) in spans {
                let n = (((b - a) * r0 / self.res).ceil() as usize).max(1);
                let mut run: Vec<DVec3> = Vec::new();
                for i in 0..=n {
                    let t = a + (b - a) * i as f64 / n as f64;
                    let p = self
                        .geo
                        .drape(|z| CENTRE + radial(t) * contact_radius(k, t, z));
                    if in_box(p.truncate(), 200.0) {
                        run.push(p);
                    } else if run.len() >= 2 {
                        lines.push(std::mem::take(&mut run));
                    } else {
                        run.clear();
                    }
                }
                if run.len() >= 2 {
                    lines.push(run);
                }
            }
            let lines = lines
                .into_iter()
                .map(|l| self.orient(l, inner, Drawn::Map))
                .collect();
            self.trace(
                None,
                format!("map_contact_{}", k + 1),
                Some((inner, outer)),
                None,
                lines,
                None,
                0.0,
                format!("Map contact: {inner} (inner, hanging wall) | {outer}"),
            );
        }
        // The granite outcrop: a closed trace.
        let tg = GRANITE_THETA.to_radians();
        let (u, s) = (radial(tg), DVec2::new(-tg.sin(), tg.cos()));
        let (_, a, b) = granite_section(0.0);
        let perimeter = PI * (3.0 * (a + b) - ((3.0 * a + b) * (a + 3.0 * b)).sqrt());
        // The ends of the long axis curve tightly (radius b²/a ≈ 900 m):
        // vertices four per step, so that pairs at ±δ stay on their side.
        let n = ((4.0 * perimeter / self.res).ceil() as usize).max(36);
        let mut ring: Vec<DVec3> = (0..n)
            .map(|i| {
                let phi = 2.0 * PI * i as f64 / n as f64;
                self.geo.drape(|z| {
                    let (c, a, b) = granite_section(z);
                    c + s * (a * phi.cos()) + u * (b * phi.sin())
                })
            })
            .collect();
        ring.push(ring[0]);
        let ring = self.orient(ring, GRANITE, Drawn::Map);
        self.trace(
            None,
            "map_granite".into(),
            Some((GRANITE, SAINT_MALO)),
            None,
            vec![ring],
            None,
            0.0,
            "Map contact: the granite outcrop, a closed trace".into(),
        );
    }

    /// Contact traces of the nine sections.
    fn sections(&mut self) {
        for (si, sec) in sections().iter().enumerate() {
            let u = radial(sec.theta);
            let (r_out, r_in) = ((sec.start - CENTRE).length(), (sec.end - CENTRE).length());
            let dir = (sec.end - sec.start).normalize().extend(0.0);
            let drawn = Drawn::Section {
                toward_viewer: dir.cross(DVec3::Z),
            };
            let dip_direction = round_to(azimuth(-u), 1.0) % 360.0;
            let res = self.res;
            for (k, &(inner, outer, _)) in CONTACTS.iter().enumerate() {
                let top = self
                    .geo
                    .drape(|z| CENTRE + u * contact_radius(k, sec.theta, z));
                let at = |z: f64| (CENTRE + u * contact_radius(k, sec.theta, z)).extend(z);
                let inside = |p: DVec3| {
                    let r = (p.truncate() - CENTRE).length();
                    r >= r_in && r <= r_out
                };
                let column = |from: f64, to: f64| -> Vec<f64> {
                    let n = (((from - to) / res).ceil() as usize).max(1);
                    (0..=n)
                        .map(|i| from + (to - from) * i as f64 / n as f64)
                        .collect()
                };
                let shallow: Vec<DVec3> = std::iter::once(top)
                    .chain(column(top.z, Z_PRECISE).into_iter().skip(1).map(at))
                    .take_while(|p| inside(*p))
                    .collect();
                if shallow.len() < 2 {
                    continue;
                }
                let dips: Vec<TraceDip> = shallow
                    .iter()
                    .map(|p| TraceDip {
                        dip: round_to((1.0 / cot_dip(k, -p.z)).atan().to_degrees(), 1.0),
                        dip_direction,
                    })
                    .collect();
                let line = self.orient(shallow, inner, drawn);
                // `orient` may reverse the line: keep dips parallel (they
                // vary with depth only, so reverse them alike).
                let dips = if line[0].z < line[line.len() - 1].z {
                    dips.into_iter().rev().collect()
                } else {
                    dips
                };
                self.trace(
                    Some(si),
                    format!("s{}_contact_{}", si + 1, k + 1),
                    Some((inner, outer)),
                    Some(sec),
                    vec![line],
                    Some(vec![dips]),
                    0.0,
                    format!(
                        "Section {}: {inner} | {outer}, with dips, surface to {} m",
                        si + 1,
                        Z_PRECISE
                    ),
                );
                // A few uncertain contacts at depth (sections 2, 4, 6, 8).
                if si % 2 == 1 && k >= 1 {
                    let deep: Vec<DVec3> = column(Z_PRECISE, Z_DEEP)
                        .into_iter()
                        .map(at)
                        .take_while(|p| inside(*p))
                        .collect();
                    if deep.len() >= 2 {
                        let line = self.orient(deep, inner, drawn);
                        self.trace(
                            Some(si),
                            format!("s{}_contact_{}_deep", si + 1, k + 1),
                            Some((inner, outer)),
                            Some(sec),
                            vec![line],
                            None,
                            DEEP_UNCERTAINTY,
                            format!(
                                "Section {}: {inner} | {outer} below {} m, uncertain",
                                si + 1,
                                Z_PRECISE
                            ),
                        );
                    }
                }
            }
            self.granite_walls(si, sec, drawn);
        }
    }

    /// The granite's walls where a section cuts the stock.
    fn granite_walls(&mut self, si: usize, sec: &Section, drawn: Drawn) {
        let u = radial(sec.theta);
        let tg = GRANITE_THETA.to_radians();
        let (ug, sg) = (radial(tg), DVec2::new(-tg.sin(), tg.cos()));
        // Radii where the section line meets the stock's ellipse at z.
        let roots = |z: f64| -> Option<[f64; 2]> {
            let (c, a, b) = granite_section(z);
            let w = CENTRE - c;
            let (ws, wu, us, uu) = (w.dot(sg) / a, w.dot(ug) / b, u.dot(sg) / a, u.dot(ug) / b);
            let qa = us * us + uu * uu;
            let qb = 2.0 * (ws * us + wu * uu);
            let qc = ws * ws + wu * wu - 1.0;
            let disc = qb * qb - 4.0 * qa * qc;
            (disc > 0.0).then(|| {
                let s = disc.sqrt();
                [(-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa)]
            })
        };
        if roots(0.0).is_none() {
            return;
        }
        let mut walls = Vec::new();
        for side in 0..2 {
            let top = self.geo.drape(|z| {
                let r = roots(z).or(roots(0.0)).expect("cut at the surface")[side];
                CENTRE + u * r
            });
            let n = (((top.z - Z_PRECISE) / self.res).ceil() as usize).max(1);
            let mut wall = vec![top];
            for i in 1..=n {
                let z = top.z + (Z_PRECISE - top.z) * i as f64 / n as f64;
                match roots(z) {
                    Some(r) => wall.push((CENTRE + u * r[side]).extend(z)),
                    None => break,
                }
            }
            if wall.len() >= 2 {
                walls.push(self.orient(wall, GRANITE, drawn));
            }
        }
        if walls.is_empty() {
            return;
        }
        self.trace(
            Some(si),
            format!("s{}_granite", si + 1),
            Some((GRANITE, SAINT_MALO)),
            Some(sec),
            walls,
            None,
            0.0,
            format!("Section {}: the walls of the granite stock", si + 1),
        );
    }

    /// The two faults: a fault surface each (one TSurf file) and a map
    /// trace each.
    fn faults(&mut self) {
        let f1 = F1_THETA.to_radians();
        let f2 = F2_THETA.to_radians();
        let specs: [(&str, f64, f64, Reach); 2] = [
            (
                "F1",
                f1,
                Z_BOTTOM + 200.0,
                Box::new(move |z| (unfaulted_radius(0, f1, z), unfaulted_radius(2, f1, z))),
            ),
            (
                "F2",
                f2,
                F2_TIP,
                Box::new(move |z| {
                    let r = unfaulted_radius(0, f2, z);
                    (r - F2_REACH.0, r + F2_REACH.1)
                }),
            ),
        ];
        let mut traces = Vec::new();
        let mut objects = Vec::new();
        for (name, theta, z_bottom, reach) in &specs {
            let u = radial(*theta);
            // Both faults stay 200 m inside the box's southern side, which
            // the inward-dipping contacts approach at depth.
            let r_box = (200.0 - CENTRE.y) / theta.sin();
            let point = |s: f64, z: f64| {
                let (a, b) = reach(z);
                let a = a.max(r_box);
                CENTRE + u * (a + s * (b - a))
            };
            let (a, b) = reach(0.0);
            let ni = (((b - a) / self.res).ceil() as usize).max(1) + 1;
            let nj = (((-z_bottom) / self.res).ceil() as usize).max(1) + 1;
            let mut mesh = TriSurface::default();
            let mut top_row = Vec::new();
            for i in 0..ni {
                let s = i as f64 / (ni - 1) as f64;
                let top = self.geo.drape(|z| point(s, z));
                top_row.push(top);
                for j in 0..nj {
                    let t = j as f64 / (nj - 1) as f64;
                    let z = z_bottom + t * (top.z - z_bottom);
                    let p = if j + 1 == nj {
                        top
                    } else {
                        point(s, z).extend(z)
                    };
                    mesh.vertices.push(round3(ORIGIN + p));
                }
            }
            for i in 0..ni - 1 {
                for j in 0..nj - 1 {
                    let v = |i: usize, j: usize| (i * nj + j) as u32;
                    mesh.triangles.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                    mesh.triangles.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
                }
            }
            let mut o = GocadObject::new(GocadKind::TSurf, *name);
            o.geological_type = Some("fault".into());
            o.vertices = mesh.vertices.clone();
            o.triangles = mesh.triangles.clone();
            let line = self.faults_ts.push(&o);
            objects.push((name.to_string(), mesh, line));
            traces.push((name.to_string(), top_row));
        }
        let path = "faults.ts";
        let src = self.source(
            "gocad",
            path,
            0.0,
            "Fault surfaces: F1 cuts the migmatites and the metavolcanics from contact to contact; F2 dies out inside the units and at 3 km depth".into(),
            vec!["role = \"fault\"".into()],
        );
        for (name, mesh, line) in objects {
            self.data.surfaces.push(InterpretedSurface {
                name: name.clone(),
                kind: SurfaceKind::Fault,
                mesh,
                provenance: Provenance {
                    source: Some(src),
                    ..Provenance::object(path, name, line)
                },
            });
        }
        for (name, row) in traces {
            self.trace(
                None,
                format!("{name}_trace"),
                None,
                None,
                vec![row],
                None,
                0.0,
                format!("Map trace of fault {name}"),
            );
        }
    }

    /// Two drill holes: `SB-1` vertical across the migmatite/metavolcanic
    /// contact, `SB-2` inclined and curving out of the granite.
    fn drill_holes(&mut self) -> [(String, String); 3] {
        let holes = [
            ("SB-1", 86.0, 41_800.0, vec![], 1_500.0),
            (
                "SB-2",
                101.0,
                39_500.0,
                vec![(0.0, 349.0, -55.0), (1_500.0, 352.0, -50.0)],
                1_500.0,
            ),
        ];
        let (mut collars, mut surveys, mut intervals) = (
            String::from("hole_id,x,y,z\n"),
            String::from("hole_id,depth,azimuth,dip\n"),
            String::from("hole_id,from,to,formation\n"),
        );
        let (cfile, sfile, ifile) = (
            "drillholes/collars.csv",
            "drillholes/surveys.csv",
            "drillholes/intervals.csv",
        );
        let src = self.source(
            "drillholes",
            cfile,
            0.0,
            "Drill holes: collars, surveys (minimum curvature), lithology logs".into(),
            vec![
                format!("collars = {}", q(cfile)),
                format!("surveys = {}", q(sfile)),
                format!("intervals = {}", q(ifile)),
            ],
        );
        let (mut cl, mut il) = (1u64, 1u64);
        for (id, theta, r, survey, td) in holes {
            let t = f64::to_radians(theta);
            let xy = CENTRE + radial(t) * r;
            let xy = round2(xy + ORIGIN.truncate()) - ORIGIN.truncate();
            let collar = ORIGIN + xy.extend(round_to(self.geo.local_elevation(xy), 0.01));
            cl += 1;
            let _ = writeln!(collars, "{id},{},{},{}", collar.x, collar.y, collar.z);
            let survey: Vec<SurveyStation> = survey
                .into_iter()
                .map(|(depth, azimuth, dip)| SurveyStation {
                    depth,
                    azimuth,
                    dip,
                })
                .collect();
            for s in &survey {
                let _ = writeln!(surveys, "{id},{},{},{}", s.depth, s.azimuth, s.dip);
            }
            let mut hole = DrillHole {
                id: id.to_string(),
                collar,
                survey,
                intervals: Vec::new(),
                provenance: Provenance {
                    object: Some(id.to_string()),
                    source: Some(src),
                    ..Provenance::line(cfile, cl)
                },
            };
            // Log: walk down the hole, bisect each change of unit to 1 cm.
            let unit = |h: &DrillHole, md: f64| self.geo.unit_at(h.position_at(md));
            let mut runs: Vec<(f64, &'static str)> = Vec::new();
            let mut md = 0.5;
            let mut current = unit(&hole, md).expect("collar below the DEM");
            runs.push((0.0, current));
            while md < td {
                let next = (md + 1.0).min(td);
                let u = unit(&hole, next).expect("hole below the DEM");
                if u != current {
                    let (mut lo, mut hi) = (md, next);
                    while hi - lo > 0.005 {
                        let mid = 0.5 * (lo + hi);
                        if unit(&hole, mid) == Some(current) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    runs.push((round_to(0.5 * (lo + hi), 0.01), u));
                    current = u;
                }
                md = next;
            }
            for (k, &(from, name)) in runs.iter().enumerate() {
                let to = runs.get(k + 1).map(|r| r.0).unwrap_or(td);
                il += 1;
                let _ = writeln!(intervals, "{id},{from},{to},{name}");
                hole.intervals.push(Interval {
                    from,
                    to,
                    formation: self.id(name),
                    provenance: Provenance {
                        object: Some(id.to_string()),
                        source: Some(src),
                        ..Provenance::line(ifile, il)
                    },
                });
            }
            self.data.drill_holes.push(hole);
        }
        [
            (cfile.to_string(), collars),
            (sfile.to_string(), surveys),
            (ifile.to_string(), intervals),
        ]
    }

    /// Field measurements of foliation in the four band units (GemPy CSV).
    fn orientations(&mut self) -> (String, String) {
        let path = "orientations.csv";
        let src = self.source(
            "gempy",
            path,
            0.0,
            "Field measurements of foliation (GemPy orientations)".into(),
            vec![],
        );
        let mut text = String::from("X,Y,Z,azimuth,dip,polarity,formation\n");
        let mut line = 1u64;
        // (unit, contact whose dip it shares, radial offset from it).
        let bands: [(&str, usize, f64); 4] = [
            (ORDOVICIAN, 0, -1_500.0),
            (SAINT_MALO, 1, -2_000.0),
            (LANVOLLON, 2, -2_500.0),
            (PENTEVRIAN, 2, 2_500.0),
        ];
        for (unit, k, offset) in bands {
            for theta in [65.0, 78.0, 92.0, 106.0, 118.0] {
                let t = f64::to_radians(theta);
                let xy = CENTRE + radial(t) * (contact_radius(k, t, 200.0) + offset);
                if !in_box(xy, 500.0) {
                    continue;
                }
                let p = round3(ORIGIN + xy.extend(self.geo.local_elevation(xy)));
                let dip = round_to((1.0 / cot_dip(k, 0.0)).atan().to_degrees(), 1.0);
                let az = round_to(azimuth(-radial(t)), 1.0) % 360.0;
                line += 1;
                let _ = writeln!(text, "{},{},{},{az},{dip},1,{unit}", p.x, p.y, p.z);
                self.data.orientations.push(Orientation {
                    position: p,
                    attitude: Attitude::from_dip_direction(dip, az, Polarity::Normal)
                        .expect("dip and azimuth in range"),
                    target: OrientationTarget::Formation(self.id(unit)),
                    provenance: Provenance {
                        source: Some(src),
                        ..Provenance::line(path, line)
                    },
                });
            }
        }
        (path.to_string(), text)
    }

    fn dem_text(&self) -> String {
        let g = &self.geo.dem;
        let mut t = format!(
            "ncols {}\nnrows {}\nxllcenter {}\nyllcenter {}\n",
            g.ncols, g.nrows, g.origin[0], g.origin[1]
        );
        if g.spacing[0] == g.spacing[1] {
            let _ = writeln!(t, "cellsize {}", g.spacing[0]);
        } else {
            let _ = writeln!(t, "dx {}\ndy {}", g.spacing[0], g.spacing[1]);
        }
        t.push_str("NODATA_value -9999\n");
        for j in (0..g.nrows).rev() {
            let row: Vec<String> = (0..g.ncols)
                .map(|i| g.values[j * g.ncols + i].expect("no NODATA").to_string())
                .collect();
            t.push_str(&row.join(" "));
            t.push('\n');
        }
        t
    }

    fn project_text(&self) -> String {
        let mut t = String::new();
        let _ = writeln!(
            t,
            "# terrane demo: a synthetic arcuate belt inspired by the Cadomian example of\n# Courrioux et al. (2001, §4). Generated by `terrane demo --write-project`\n# (terrane::demo::cadomian) at a step of {} m. Every key is documented in\n# docs/project-file.md.\n",
            self.res
        );
        let _ = writeln!(
            t,
            "[project]\nname = \"Cadomian demo\"\ncrs = {}\nunits = \"m\"\n",
            q(CRS)
        );
        let b = extent().bounds;
        let _ = writeln!(
            t,
            "[extent]\nmin = [{}, {}, {}]\nmax = [{}, {}, {}]\n",
            f(b.min.x),
            f(b.min.y),
            f(b.min.z),
            f(b.max.x),
            f(b.max.y),
            f(b.max.z)
        );
        let o = options(self.res);
        let _ = writeln!(
            t,
            "[discretize]\nexterior_step = {}\n",
            f(o.exterior_step.expect("set by options"))
        );
        let _ = writeln!(t, "# Formations, youngest first (densities in kg/m³).");
        for (_, fm) in self.table.iter() {
            let _ = writeln!(t, "[[formations]]\nname = {}", q(&fm.name));
            if fm.kind != FormationKind::Formation {
                let _ = writeln!(t, "kind = {}", q(&fm.kind.to_string()));
            }
            let _ = writeln!(t, "color = {}", q(&fm.color.to_hex()));
            if let Some(d) = fm.density {
                let _ = writeln!(t, "density = {}", f(d));
            }
            t.push('\n');
        }
        for s in &self.sources {
            let _ = writeln!(t, "# {}\n[[sources]]", s.comment);
            for l in &s.lines {
                let _ = writeln!(t, "{l}");
            }
            t.push('\n');
        }
        t
    }
}

/// Builds the data and its files. Source order (and so observation order)
/// is the order the project lists them in, so reading the project back
/// gives the same vectors.
pub(super) fn build(res: f64) -> Built {
    let mut b = Builder::new(res);
    b.topography();
    b.map_contacts();
    b.sections();
    b.faults();
    let holes = b.drill_holes();
    let orientations = b.orientations();
    let mut files = vec![("dem.asc".to_string(), b.dem_text())];
    files.push(("map/contacts.pl".into(), std::mem::take(&mut b.map.text)));
    files.push((
        "map/faults.pl".into(),
        std::mem::take(&mut b.faults_pl.text),
    ));
    for (i, s) in b.section_files.iter_mut().enumerate() {
        files.push((
            format!("sections/section_{}.pl", i + 1),
            std::mem::take(&mut s.text),
        ));
    }
    files.push(("faults.ts".into(), std::mem::take(&mut b.faults_ts.text)));
    files.extend(holes);
    files.push(orientations);
    let project = (PROJECT_FILE.to_string(), b.project_text());
    Built {
        data: b.data,
        files,
        project,
    }
}
