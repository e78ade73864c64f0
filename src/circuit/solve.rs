//! Per-face solver: place → order/route → verify, looping with bounded retries. A face that
//! fails goes back to the placer with a new seed; after `tries_per_count` failures at one
//! count it drops a module; at zero modules the chain only passes through. Every face ends
//! with a valid layout or a named error.

use glam::DVec2;

use super::chain::{FaceTask, Outside};
use super::module::Module;
use super::order::{self, Item, ModGeom, OrderProblem, TermGeom};
use super::place::{self, PlaceInput, Rect};
use super::verify;
use crate::geom::rotate as rot;
use crate::rules::DesignRules;

#[derive(Clone, Debug)]
pub struct SolveOptions {
    pub seed: u64,
    pub spacing: Option<f64>,
    /// Placer attempts at the same count before one module is dropped (paper: 1).
    pub tries_per_count: usize,
    /// Skip ordering, routing and verification (quick look at densities).
    pub place_only: bool,
    pub grow: f64,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            seed: 1,
            spacing: None,
            tries_per_count: 3,
            place_only: false,
            grow: 0.2,
        }
    }
}

/// The solved face.
#[derive(Clone, Debug)]
pub struct FaceLayout {
    pub face: usize,
    /// Module rectangles with their final angle (flips applied), in tour order is `tour`.
    pub modules: Vec<Rect>,
    pub connector: Option<Rect>,
    /// Cycle of terminals and modules; `Item::Term(0)` first.
    pub tour: Vec<Item>,
    /// links[k]: trace polyline from tour[k]'s exit to tour[k+1]'s entry.
    pub links: Vec<Vec<DVec2>>,
    /// Largest module count ever placed on this face.
    pub max_placed: usize,
    pub router_failures: usize,
    pub verifier_failures: usize,
    /// CPU seconds spent placing, ordering/routing and verifying this face.
    pub seconds: [f64; 3],
}

#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    #[error(
        "face {face}: the connector ({w} x {h} mm) does not fit; choose a larger --connector-face or scale the mesh up"
    )]
    ConnectorDoesNotFit { face: usize, w: f64, h: f64 },
    #[error("face {face}: even with no modules the chain cannot be routed through its hinges")]
    Unroutable { face: usize },
}

/// Where a module's vias land for a rectangle (module frame: origin lower-left, y up).
pub(crate) fn module_geom(m: &Module, r: &Rect) -> ModGeom {
    let half = DVec2::new(m.size[0], m.size[1]) / 2.0;
    let p = |q: [f64; 2]| r.centre + rot(DVec2::new(q[0], q[1]) - half, r.angle);
    ModGeom {
        centre: r.centre,
        din: p(m.din),
        dout: p(m.dout),
        gnd: m.gnd.map(p),
    }
}

/// Connector pins (sheet): DIN, DOUT, and the other pads (VCC, GND) as obstacles — taken
/// from the very instance the board will get, so router and board cannot disagree.
pub(crate) fn connector_pins(c: &Module, r: &Rect) -> (DVec2, DVec2, Vec<DVec2>) {
    let roles = super::module::Roles {
        vcc: "VCC".into(),
        gnd: "GND".into(),
        din: "DIN".into(),
        dout: "DOUT".into(),
    };
    let inst = c.instantiate(r.centre, r.angle, &roles, 1);
    let mut others = Vec::new();
    for f in &inst.footprints {
        if let Some(fp) = crate::kicad::footprint::get(&f.footprint) {
            for (num, pos) in crate::kicad::footprint::pad_positions(fp, f.at, f.angle) {
                let net = f.pad_nets.get(&num).map(String::as_str).unwrap_or("");
                if net == "VCC" || net == "GND" {
                    others.push(pos);
                }
            }
        }
    }
    (inst.din, inst.dout, others)
}

/// The routing problem of a face.
fn order_problem<'a>(
    ctx: &Ctx,
    mods: &'a [ModGeom],
    terms: &'a [TermGeom],
    obstacles: &'a [(DVec2, f64)],
    task: &FaceTask,
) -> OrderProblem<'a> {
    OrderProblem {
        mods,
        terms,
        obstacles,
        rules: ctx.rules,
        via_radius: ctx.via_radius,
        face: Some(task.trimmed),
    }
}

/// What every step of a face's solution reads: the rules, the module's via radius and the
/// connector.
struct Ctx<'a> {
    rules: DesignRules,
    via_radius: f64,
    connector: &'a Module,
}

/// A routed alternative: score, tour, terminals, obstacles and the connector it assumed.
type Routed = (
    order::Score,
    Vec<Item>,
    Vec<TermGeom>,
    Vec<(DVec2, f64)>,
    Option<Rect>,
);

/// Every trace point keeps the copper-to-edge clearance: `inset` is the rules' trace edge
/// inset (edge clearance + half the trace width).
fn inside_face(links: &[Vec<DVec2>], face: &[DVec2; 3], inset: f64) -> bool {
    let Some(t) = crate::geom::offset_triangle(*face, [inset; 3]) else {
        return false;
    };
    links.iter().all(|l| {
        // the stubs reach the hinge on purpose: only interior points are checked
        l.iter()
            .skip(1)
            .take(l.len().saturating_sub(2))
            .all(|&p| crate::geom::in_convex(p, &t))
    })
}

/// How far the traces run straight out of the connector's pin row before turning.
pub(crate) const CONNECTOR_STUB: f64 = 2.2;

/// Solve one face: place, route (both connector turns), verify; on failure place again with a
/// new seed, dropping a module after `tries_per_count` failures at one count. Trace width
/// and the clearances the router and the ground verifier work to are the run's `rules`.
pub(crate) fn layout_face(
    task: &FaceTask,
    module: &Module,
    connector: &Module,
    opts: &SolveOptions,
    rules: &DesignRules,
) -> Result<FaceLayout, SolveError> {
    let ctx = Ctx {
        rules: *rules,
        via_radius: module.via[0] / 2.0,
        connector,
    };
    // the counters and timings so far; the geometry is filled in by the successful attempt
    let mut stats = FaceLayout {
        face: task.face,
        modules: Vec::new(),
        connector: None,
        tour: Vec::new(),
        links: Vec::new(),
        max_placed: 0,
        router_failures: 0,
        verifier_failures: 0,
        seconds: [0.0; 3],
    };
    let mut count: Option<usize> = None;
    let mut at_count = 0usize;
    let mut attempt = 0u64;
    loop {
        attempt += 1;
        let inp = place_input(task, module, connector, opts, count, attempt);
        let t = crate::clock::Instant::now();
        let out = place::place(&inp);
        stats.seconds[0] += t.elapsed().as_secs_f64();
        stats.max_placed = stats.max_placed.max(out.max_tried);
        let mut rects = out.rects;
        let conn = if task.connector {
            if rects.is_empty() {
                return Err(SolveError::ConnectorDoesNotFit {
                    face: task.face,
                    w: connector.size[0],
                    h: connector.size[1],
                });
            }
            Some(rects.remove(0))
        } else {
            None
        };
        let n = rects.len();
        if opts.place_only {
            return Ok(FaceLayout {
                modules: rects,
                connector: conn,
                ..stats
            });
        }
        let t_route = crate::clock::Instant::now();
        let mods: Vec<ModGeom> = rects.iter().map(|r| module_geom(module, r)).collect();
        let Some((score, tour, terms, obstacles, conn)) = route_best(&ctx, task, &mods, conn)
        else {
            return Err(SolveError::Unroutable { face: task.face });
        };
        let prob = order_problem(&ctx, &mods, &terms, &obstacles, task);
        let routed = final_links(&prob, &tour, score, task);
        stats.seconds[1] += t_route.elapsed().as_secs_f64();
        let t_verify = crate::clock::Instant::now();
        let mut ok = false;
        match &routed {
            None => stats.router_failures += 1,
            Some(links) => {
                if ground_connected(&ctx, task, &mods, &tour, conn.as_ref(), links) {
                    ok = true;
                } else {
                    stats.verifier_failures += 1;
                }
            }
        }
        stats.seconds[2] += t_verify.elapsed().as_secs_f64();
        if let (true, Some(links)) = (ok, routed) {
            let (modules, tour) = apply_flips(&rects, &tour);
            return Ok(FaceLayout {
                modules,
                connector: conn,
                tour,
                links,
                ..stats
            });
        }
        if n == 0 {
            return Err(SolveError::Unroutable { face: task.face });
        }
        at_count += 1;
        if at_count >= opts.tries_per_count {
            count = Some(n - 1);
            at_count = 0;
        } else {
            count = Some(n);
        }
    }
}

/// The placer input of one attempt: a fresh seed per (face, attempt), the count forced after
/// a failure.
fn place_input(
    task: &FaceTask,
    module: &Module,
    connector: &Module,
    opts: &SolveOptions,
    count: Option<usize>,
    attempt: u64,
) -> PlaceInput {
    PlaceInput {
        domain: task.domain,
        spread_domain: task.untrimmed,
        size: DVec2::new(module.size[0], module.size[1]),
        grow: opts.grow,
        extra: task
            .connector
            .then(|| DVec2::new(connector.size[0], connector.size[1])),
        spacing: opts.spacing,
        seed: opts
            .seed
            .wrapping_mul(crate::geom::GOLDEN_GAMMA)
            .wrapping_add((task.face as u64) << 20)
            .wrapping_add(attempt),
        count,
    }
}

/// Route the modules with the connector both ways round (its pins are in a row, the better
/// side wins: fewer crossings + violations, then shorter). Returns the best alternative.
fn route_best(ctx: &Ctx, task: &FaceTask, mods: &[ModGeom], conn: Option<Rect>) -> Option<Routed> {
    let flips: &[bool] = if conn.is_some() {
        &[false, true]
    } else {
        &[false]
    };
    let mut best: Option<Routed> = None;
    for &flip in flips {
        let c = conn.map(|mut c| {
            if flip {
                c.angle += std::f64::consts::PI;
            }
            c
        });
        let (terms, obstacles) = terminals(ctx, task, c.as_ref());
        let (tour, score) = order::order_tour(&order_problem(ctx, mods, &terms, &obstacles, task));
        let key = (score.crossings + score.violations, score.length);
        if best
            .as_ref()
            .is_none_or(|b| key < (b.0.crossings + b.0.violations, b.0.length))
        {
            best = Some((score, tour, terms, obstacles, c));
        }
    }
    best
}

/// The chain's terminals on this face (the hinge crossings, or the connector's pins with a
/// stub) and the obstacles (the face's, plus the connector's other pads).
fn terminals(ctx: &Ctx, task: &FaceTask, c: Option<&Rect>) -> (Vec<TermGeom>, Vec<(DVec2, f64)>) {
    let mut obstacles: Vec<(DVec2, f64)> = task.obstacles.clone();
    let terms: Vec<TermGeom> = task
        .terminals
        .iter()
        .map(|t| match (t.outside, c) {
            (Outside::Connector, Some(c)) => {
                let (din, dout, others) = connector_pins(ctx.connector, c);
                let reach = ctx.connector.pad_reach();
                obstacles.extend(others.into_iter().map(|p| (p, reach)));
                // leave the pin row at right angles, toward the face's middle,
                // so the trace clears the neighbouring pins
                let centre = (task.trimmed[0] + task.trimmed[1] + task.trimmed[2]) / 3.0;
                let along = (dout - din).normalize_or_zero();
                let mut side = along.perp();
                if side.dot(centre - c.centre) < 0.0 {
                    side = -side;
                }
                let out = CONNECTOR_STUB;
                TermGeom {
                    entry: dout + side * out,
                    exit: din + side * out,
                    entry_stub: Some(dout),
                    exit_stub: Some(din),
                    boundary: false,
                    pad_r: Some(reach),
                }
            }
            _ => TermGeom {
                entry: t.arrive.at,
                exit: t.depart.at,
                entry_stub: t.arrive.edge,
                exit_stub: t.depart.edge,
                boundary: true,
                pad_r: None,
            },
        })
        .collect();
    (terms, obstacles)
}

/// The trace polylines of a routed tour, None when the route is not clean: near-misses
/// without crossings are bent around their vias, if that leaves no violation and stays
/// inside the face.
fn final_links(
    prob: &OrderProblem,
    tour: &[Item],
    score: order::Score,
    task: &FaceTask,
) -> Option<Vec<Vec<DVec2>>> {
    let inset = prob.rules.trace_edge_inset();
    let links = prob.links(tour);
    if score.crossings == 0 && score.violations == 0 {
        return Some(links);
    }
    if score.crossings == 0 {
        let d = prob.detoured(tour, &links);
        let s2 = prob.score_links(tour, &d);
        if s2.crossings == 0 && s2.violations == 0 && inside_face(&d, &task.trimmed, inset) {
            return Some(d);
        }
    }
    None
}

/// The verifier: ground plane connectivity from geometry alone (the vias and the connector's
/// pads are holes, the modules' ground pads and the hinge entries anchors).
fn ground_connected(
    ctx: &Ctx,
    task: &FaceTask,
    mods: &[ModGeom],
    tour: &[Item],
    conn: Option<&Rect>,
    links: &[Vec<DVec2>],
) -> bool {
    let mut holes: Vec<(DVec2, f64)> = Vec::new();
    let mut anchors: Vec<DVec2> = task.gnd_entries.clone();
    for it in tour {
        let Item::Mod(m, f) = *it else { continue };
        let g = if f { mods[m].flipped() } else { mods[m] };
        holes.push((g.din, ctx.via_radius));
        holes.push((g.dout, ctx.via_radius));
        anchors.extend(g.gnd);
    }
    if let Some(c) = conn {
        let (din, dout, _) = connector_pins(ctx.connector, c);
        holes.push((din, ctx.connector.pad_reach()));
        holes.push((dout, ctx.connector.pad_reach()));
    }
    let r = &ctx.rules;
    let vi = verify::Input {
        face: task.trimmed,
        plane_inset: r.plane_inset(),
        traces: links,
        trace_width: r.trace_width,
        clearance: r.clearance,
        holes: &holes,
        anchors: &anchors,
        min_width: r.zone_min_thickness,
    };
    verify::verify(&vi).is_ok()
}

/// Apply the router's flips to the rectangles (so the board shows what the router chose) and
/// clear them from the tour.
fn apply_flips(rects: &[Rect], tour: &[Item]) -> (Vec<Rect>, Vec<Item>) {
    let mut modules = rects.to_vec();
    for it in tour {
        if let Item::Mod(m, true) = *it {
            modules[m].angle += std::f64::consts::PI;
        }
    }
    let tour = tour
        .iter()
        .map(|it| match *it {
            Item::Mod(m, _) => Item::Mod(m, false),
            t => t,
        })
        .collect();
    (modules, tour)
}

#[cfg(test)]
mod tests;
