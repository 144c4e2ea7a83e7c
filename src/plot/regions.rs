//! Axis-aligned boxes read off the affine predicates of named definitions.
//!
//! A definition that is a disjunction of one-variable predicates on an agent's planar
//! position (`x <= -0.5 | x >= 0.5 | y <= -0.5 | y >= 0.5`) is the outside of a box: an
//! **obstacle**. A conjunction of such predicates (`x >= 1.5 & x <= 2.5 & ...`) is the
//! inside of a box: a **goal**. Sides the predicates leave open are infinite.

use crate::scenario::Prepared;
use crate::stl::{Formula, Predicate};
use serde::{Deserialize, Serialize};

/// What a box means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RegionKind {
    /// Must be avoided (drawn red with a cross).
    Obstacle,
    /// Must be reached or kept (drawn green).
    Goal,
}

/// A box `[x.0, x.1] × [y.0, y.1]` in the plane of the agents' positions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// The definition it comes from.
    pub name: String,
    /// Obstacle or goal.
    pub kind: RegionKind,
    /// Horizontal extent (may be infinite).
    pub x: (f64, f64),
    /// Vertical extent (may be infinite).
    pub y: (f64, f64),
}

/// `(axis, threshold, is_lower_bound_of_alpha_true_side)`: α(v) = c v + b ≥ 0 holds for
/// `v >= −b/c` when c > 0 and for `v <= −b/c` when c < 0.
fn axis_bound(p: &Predicate, positions: &[[usize; 2]]) -> Option<(usize, f64, bool)> {
    let [(i, c)] = p.coeffs.as_slice() else {
        return None;
    };
    let axis = positions
        .iter()
        .find_map(|pos| pos.iter().position(|&j| j == *i))?;
    Some((axis, -p.constant / c, *c > 0.0))
}

fn region_of(name: &str, f: &Formula, positions: &[[usize; 2]]) -> Option<Region> {
    let (kind, parts) = match f {
        Formula::Or(cs) => (RegionKind::Obstacle, cs),
        Formula::And(cs) => (RegionKind::Goal, cs),
        _ => return None,
    };
    let mut bounds = [(f64::NEG_INFINITY, f64::INFINITY); 2];
    for c in parts {
        let Formula::Pred(p) = c else { return None };
        let (axis, v, true_above) = axis_bound(p, positions)?;
        // obstacle: the box is where every disjunct is false (the opposite side)
        let lower = match kind {
            RegionKind::Goal => true_above,
            RegionKind::Obstacle => !true_above,
        };
        let b = &mut bounds[axis];
        if lower {
            b.0 = b.0.max(v);
        } else {
            b.1 = b.1.min(v);
        }
    }
    (bounds[0].0 < bounds[0].1 && bounds[1].0 < bounds[1].1).then(|| Region {
        name: name.to_string(),
        kind,
        x: bounds[0],
        y: bounds[1],
    })
}

/// The boxes of all definitions (identical boxes, e.g. one obstacle avoided by two
/// agents, appear once, named by all their definitions: `avoid1, avoid2`).
pub fn regions(p: &Prepared) -> Vec<Region> {
    let mut out: Vec<Region> = Vec::new();
    for def in &p.spec.definitions {
        if let Some(r) = region_of(&def.name, &def.formula.nnf(), &p.positions) {
            match out
                .iter_mut()
                .find(|o| o.kind == r.kind && o.x == r.x && o.y == r.y)
            {
                Some(o) => {
                    o.name.push_str(", ");
                    o.name.push_str(&r.name);
                }
                None => out.push(r),
            }
        }
    }
    out
}
