//! Rule (c): interpreted surfaces (Fig. 2c of Courrioux et al. 2001).
//!
//! "Surfaces representing an interface are discretized in their interior
//! and the points are then duplicated on each side of the interface
//! according to the local normal at the surface" (§3.1). The surface is
//! refined by longest-edge bisection until no edge exceeds the step (its
//! vertices are kept, the new ones lie on it), and every vertex gives a
//! pair at ±δ along the interpolated vertex normal. The normals are turned
//! so that their mean points up: the formation `above` is on top (a
//! vertical surface keeps the orientation of its triangles).
//!
//! ```
//! use terrane::data::{Contact, Formation, GeoData, InterpretedSurface, Provenance, SurfaceKind, TriSurface};
//! use terrane::discretize::{discretize, Config};
//! use glam::DVec3;
//! let mut data = GeoData::default();
//! let a = data.formations.insert(Formation::new("A")).unwrap();
//! let b = data.formations.insert(Formation::new("B")).unwrap();
//! data.surfaces.push(InterpretedSurface {
//!     name: "top_b".into(),
//!     kind: SurfaceKind::Interface(Contact::new(a, b).unwrap()),
//!     // Wound clockwise seen from above: the rule still puts A on top.
//!     mesh: TriSurface { vertices: vec![DVec3::ZERO, DVec3::Y, DVec3::X], triangles: vec![[0, 1, 2]] },
//!     provenance: Provenance::object("h.ts", "top_b", 1),
//! });
//! let cfg = Config { step: Some(10.0), delta: Some(0.25), exterior: false, ..Config::default() };
//! let d = discretize(&data, &cfg).unwrap();
//! assert_eq!(d.sites.len(), 6);
//! assert_eq!((d.sites[0].position, d.sites[0].formation), (DVec3::new(0.0, 0.0, 0.25), a));
//! assert_eq!((d.sites[1].position, d.sites[1].formation), (DVec3::new(0.0, 0.0, -0.25), b));
//! ```

use glam::DVec3;
use std::sync::Arc;

use super::map::MapColouring;
use super::patch::SampleMesh;
use super::{Ctx, DiscretizeError, Element, Link, Rule, Sampling, Side, Site, Token};
use crate::data::{FormationId, InterpretedSurface, Provenance, SurfaceKind};

/// Parameters of the surface rule.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Turn normals so that their mean points up (`above` on top); when
    /// false, the triangles' winding (right-hand rule) gives the `above`
    /// side.
    pub above_up: bool,
}

impl Default for Config {
    fn default() -> Config {
        Config { above_up: true }
    }
}

/// The formation on the negative side of a sampled surface.
#[derive(Clone)]
pub(crate) enum Minus {
    /// One formation.
    Fixed(FormationId),
    /// The formation the geological map shows at (x, y); none where the
    /// map says nothing.
    Map(Arc<MapColouring>),
}

/// A surface sampled for pairs: interfaces, the DEM, fault surfaces.
pub(crate) struct SurfaceElement {
    pub name: String,
    pub provenance: Provenance,
    pub plus: FormationId,
    pub minus: Minus,
    pub rule: Rule,
    pub mesh: SampleMesh,
    pub sampling: Sampling,
    pub min_len: f64,
}

impl SurfaceElement {
    /// Samples `s` at the step of its source.
    pub fn new(
        ctx: &Ctx,
        s: &InterpretedSurface,
        plus: FormationId,
        minus: Minus,
        rule: Rule,
    ) -> Result<SurfaceElement, DiscretizeError> {
        if s.mesh.vertices.iter().any(|v| !v.is_finite()) {
            return Err(DiscretizeError::NotFinite {
                provenance: s.provenance.clone(),
                field: "vertex",
            });
        }
        let sampling = ctx.sampling(&s.provenance, 0.0)?;
        let mut mesh = SampleMesh::from_surface(&s.mesh, ctx.cfg.surface.above_up);
        mesh.refine_to(sampling.step);
        Ok(SurfaceElement {
            name: s.name.clone(),
            provenance: s.provenance.clone(),
            plus,
            minus,
            rule,
            mesh,
            sampling,
            min_len: sampling.min_spacing(ctx.cfg.max_refinements),
        })
    }
}

impl Element for SurfaceElement {
    fn emit(&self, _ctx: &Ctx) -> (Vec<Site>, Vec<Link>) {
        let used = self.mesh.used();
        let mut sites = Vec::new();
        let mut index: Vec<[Option<usize>; 2]> = vec![[None, None]; self.mesh.vertices.len()];
        let d = self.sampling.delta;
        for (v, &p) in self.mesh.vertices.iter().enumerate() {
            if !used[v] {
                continue;
            }
            let n = self.mesh.normals[v];
            let n = if n.length() > 1e-12 {
                n.normalize()
            } else {
                DVec3::Z
            };
            let below = match &self.minus {
                Minus::Fixed(f) => Some(*f),
                Minus::Map(m) => m.formation_at(p.x, p.y),
            };
            index[v][0] = Some(sites.len());
            sites.push(Site {
                position: p + n * d,
                formation: self.plus,
                rule: self.rule,
                observation: self.provenance.clone(),
                side: Some(Side::Plus),
            });
            if let Some(f) = below {
                index[v][1] = Some(sites.len());
                sites.push(Site {
                    position: p - n * d,
                    formation: f,
                    rule: self.rule,
                    observation: self.provenance.clone(),
                    side: Some(Side::Minus),
                });
            }
        }
        let mut links = Vec::new();
        for (v, ix) in index.iter().enumerate() {
            if let [Some(a), Some(b)] = *ix {
                links.push(Link {
                    a,
                    b,
                    token: Token::Vertex(v as u32),
                    across: true,
                    alt: None,
                });
            }
        }
        for (a, b) in self.mesh.edges() {
            let opposite = self.mesh.opposite(a, b);
            for s in 0..2usize {
                let (ia, ib) = (index[a as usize], index[b as usize]);
                if let (Some(x), Some(y)) = (ia[s], ib[s]) {
                    let alt = opposite
                        .and_then(|(c, d)| Some((index[c as usize][s]?, index[d as usize][s]?)));
                    links.push(Link {
                        a: x,
                        b: y,
                        token: Token::Edge(a, b),
                        across: false,
                        alt,
                    });
                }
            }
        }
        (sites, links)
    }

    fn refine(&mut self, _ctx: &Ctx, failing: &[Token]) -> bool {
        let mut edges: Vec<(u32, u32)> = Vec::new();
        let all = self.mesh.edges();
        for t in failing {
            match *t {
                Token::Edge(a, b) => edges.push((a, b)),
                // Halving the step around a pair: every edge at the vertex.
                Token::Vertex(v) => edges.extend(all.iter().filter(|e| e.0 == v || e.1 == v)),
                _ => {}
            }
        }
        edges.sort_unstable();
        edges.dedup();
        let mut changed = false;
        for (a, b) in edges {
            if self.mesh.has_edge(a, b) && self.mesh.length(a, b) * 0.5 >= self.min_len {
                self.mesh.bisect(a, b);
                changed = true;
            }
        }
        changed
    }

    fn adaptive(&self) -> bool {
        self.sampling.adaptive
    }

    fn label(&self) -> (String, Provenance) {
        (self.name.clone(), self.provenance.clone())
    }
}

/// Elements of every interface surface.
pub(crate) fn elements(ctx: &Ctx, out: &mut Vec<Box<dyn Element>>) -> Result<(), DiscretizeError> {
    for s in &ctx.data.surfaces {
        if let SurfaceKind::Interface(c) = s.kind {
            ctx.check_formation(c.above, &s.provenance)?;
            ctx.check_formation(c.below, &s.provenance)?;
            out.push(Box::new(SurfaceElement::new(
                ctx,
                s,
                c.above,
                Minus::Fixed(c.below),
                Rule::Surface,
            )?));
        }
    }
    Ok(())
}
