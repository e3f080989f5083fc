//! The 3D turtle: walks a word and emits stem prisms and leaf blades.

use super::blade::{push_blade, Blade};
use super::Word;
use crate::{Error, Result};
use glam::{DVec3, Vec3};
use sylva_scene::Mesh;

/// Defaults and materials of the turtle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurtleOptions {
    /// Length of `F` and `f` without an argument (m).
    pub step_m: f64,
    /// Angle of `+ - & ^ \ /` without an argument (degrees).
    pub angle_deg: f64,
    /// Initial stem diameter (m); `!(w)` changes it; 0 draws nothing.
    pub width_m: f64,
    /// Sides of the prism that approximates a stem segment.
    pub stem_sides: usize,
    /// Pieces of a leaf blade along its midrib.
    pub leaf_segments: usize,
    /// Blade base width fraction when `L` has no fourth argument.
    pub leaf_base_fraction: f64,
    /// Material of stem triangles.
    pub stem_material: u32,
    /// Material of leaf triangles.
    pub leaf_material: u32,
}

impl Default for TurtleOptions {
    /// Step 1 m, 90°, no width, hexagonal stems, 10 blade pieces, base fraction 0.3,
    /// materials 0 (stem) and 1 (leaf).
    fn default() -> Self {
        TurtleOptions {
            step_m: 1.0,
            angle_deg: 90.0,
            width_m: 0.0,
            stem_sides: 6,
            leaf_segments: 10,
            leaf_base_fraction: 0.3,
            stem_material: 0,
            leaf_material: 1,
        }
    }
}

/// What the turtle drew.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TurtleOutput {
    /// Stems and leaves in the object frame (the turtle starts at the origin heading +z).
    pub mesh: Mesh,
    /// The turtle's position after each `F` or `f`, in order (m).
    pub nodes: Vec<[f64; 3]>,
    /// Number of leaf blades drawn.
    pub blades: usize,
}

#[derive(Clone, Copy)]
struct State {
    pos: DVec3,
    h: DVec3,
    l: DVec3,
    u: DVec3,
    width: f64,
}

/// Rotates `a` towards `b` by `angle` (radians) in their plane: returns (a', b').
fn rot(a: DVec3, b: DVec3, angle: f64) -> (DVec3, DVec3) {
    let (s, c) = angle.sin_cos();
    (a * c + b * s, b * c - a * s)
}

/// Interprets `word` with a turtle. The frame starts with heading H = +z, left L = +y and
/// up U = H × L = −x. Symbols (angles in degrees, lengths in m):
/// `F(l)` draw a stem prism and move, `f(l)` move, `+(a)`/`-(a)` turn left/right about U,
/// `&(a)`/`^(a)` pitch down/up about L, `\(a)`/`/(a)` roll left/right about H, `|` turn
/// around, `$` roll so L is horizontal, `[`/`]` push/pop the state, `!(w)` set the stem
/// diameter, `L(length, width[, curvature[, base]])` draw a leaf blade from the current
/// position along H (see [`Blade`]); other letters are ignored.
///
/// # Errors
/// A wrong argument count for a turtle symbol, a non-finite argument, a negative width or
/// blade size, or an unbalanced `]`.
pub fn interpret(word: &Word, opts: &TurtleOptions) -> Result<TurtleOutput> {
    let mut st = State {
        pos: DVec3::ZERO,
        h: DVec3::Z,
        l: DVec3::Y,
        u: DVec3::Z.cross(DVec3::Y),
        width: opts.width_m,
    };
    // Saved states with the module that opened each branch.
    let mut stack: Vec<(State, usize)> = Vec::new();
    let mut out = TurtleOutput::default();
    out.mesh.name = "lsystem".into();
    for (i, m) in word.0.iter().enumerate() {
        let bad = |msg: String| {
            Error::Invalid(format!(
                "L-system module {} `{}` (position {}): {msg}",
                i + 1,
                m.symbol,
                i + 1
            ))
        };
        if let Some(a) = m.args.iter().find(|a| !a.is_finite()) {
            return Err(bad(format!("argument {a} is not finite")));
        }
        let arg_or = |default: f64| -> Result<f64> {
            match m.args.len() {
                0 => Ok(default),
                1 => Ok(m.args[0]),
                n => Err(bad(format!("takes at most 1 argument, got {n}"))),
            }
        };
        let angle = || arg_or(opts.angle_deg).map(f64::to_radians);
        match m.symbol {
            'F' | 'f' => {
                let len = arg_or(opts.step_m)?;
                let end = st.pos + st.h * len;
                if m.symbol == 'F' && st.width > 0.0 && len != 0.0 {
                    push_prism(&mut out.mesh, st.pos, end, st.l, st.u, st.width / 2.0, opts);
                }
                st.pos = end;
                out.nodes.push(st.pos.to_array());
            }
            '+' => (st.h, st.l) = rot(st.h, st.l, angle()?),
            '-' => (st.h, st.l) = rot(st.h, st.l, -angle()?),
            '&' => (st.h, st.u) = pitch_down(st.h, st.u, angle()?),
            '^' => (st.h, st.u) = pitch_down(st.h, st.u, -angle()?),
            '/' => (st.l, st.u) = rot(st.l, st.u, angle()?),
            '\\' => (st.l, st.u) = rot(st.l, st.u, -angle()?),
            '|' => {
                arg_or(0.0)?;
                st.h = -st.h;
                st.l = -st.l;
            }
            '$' => {
                let l = DVec3::Z.cross(st.h);
                if l.length() > 1e-12 {
                    st.l = l.normalize();
                    st.u = st.h.cross(st.l);
                }
            }
            '[' => stack.push((st, i)),
            ']' => {
                st = stack
                    .pop()
                    .ok_or_else(|| bad("`]` without a matching `[`".into()))?
                    .0
            }
            '!' => {
                if m.args.len() != 1 || m.args[0] < 0.0 {
                    return Err(bad("`!(w)` takes one width >= 0".into()));
                }
                st.width = m.args[0];
            }
            'L' => {
                if !(2..=4).contains(&m.args.len()) {
                    return Err(bad(format!(
                        "`L(length, width[, curvature[, base]])` takes 2 to 4 arguments, got {}",
                        m.args.len()
                    )));
                }
                let blade = Blade {
                    length: m.args[0],
                    width: m.args[1],
                    curvature_deg: m.args.get(2).copied().unwrap_or(0.0),
                    base_fraction: m.args.get(3).copied().unwrap_or(opts.leaf_base_fraction),
                };
                if blade.length < 0.0
                    || blade.width < 0.0
                    || !(0.0..=1.0).contains(&blade.base_fraction)
                {
                    return Err(bad(
                        "blade length and width must be >= 0 and base in [0, 1]".into(),
                    ));
                }
                if blade.length > 0.0 && blade.width > 0.0 {
                    push_blade(
                        &mut out.mesh,
                        &blade,
                        st.pos,
                        st.h,
                        st.l,
                        st.u,
                        opts.leaf_segments,
                        opts.leaf_material,
                    );
                    out.blades += 1;
                }
            }
            _ => {}
        }
    }
    if let Some((_, first)) = stack.first() {
        return Err(Error::Invalid(format!(
            "{} `[` without a matching `]` (the first is L-system module {}): the word ends \
             inside a branch",
            stack.len(),
            first + 1
        )));
    }
    Ok(out)
}

/// Pitches the heading towards −U by `angle`: returns (H', U').
fn pitch_down(h: DVec3, u: DVec3, angle: f64) -> (DVec3, DVec3) {
    let (h2, minus_u) = rot(h, -u, angle);
    (h2, -minus_u)
}

/// A prism of `sides` around the segment a → b with radius `r`, outward-facing, no caps.
fn push_prism(
    mesh: &mut Mesh,
    a: DVec3,
    b: DVec3,
    l: DVec3,
    u: DVec3,
    r: f64,
    opts: &TurtleOptions,
) {
    let n = opts.stem_sides.max(3);
    let base = mesh.positions.len() as u32;
    let f = |p: DVec3| Vec3::new(p.x as f32, p.y as f32, p.z as f32);
    for k in 0..n {
        let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        let d = r * (t.cos() * l + t.sin() * u);
        mesh.positions.push(f(a + d));
        mesh.positions.push(f(b + d));
    }
    // Winding chosen so normals point outward whichever way (l, u) turn about a → b.
    let axis = b - a;
    let outward = l.cross(u).dot(axis) > 0.0;
    for k in 0..n as u32 {
        let k1 = (k + 1) % n as u32;
        let (a0, b0, a1, b1) = (
            base + 2 * k,
            base + 2 * k + 1,
            base + 2 * k1,
            base + 2 * k1 + 1,
        );
        let (t1, t2) = if outward {
            ([a0, a1, b0], [b0, a1, b1])
        } else {
            ([a0, b0, a1], [b0, b1, a1])
        };
        mesh.triangles.push(t1);
        mesh.triangles.push(t2);
        mesh.materials
            .extend([opts.stem_material, opts.stem_material]);
    }
}
