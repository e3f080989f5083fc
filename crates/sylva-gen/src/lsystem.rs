//! L-systems: parametric, stochastic, bracketed, context-free grammars and a 3D turtle.
//!
//! The grammar syntax is documented in `lsystems/README.md`. [`Grammar::parse`] reads the
//! text, [`Grammar::expand`] rewrites the axiom (seeded, within [`Limits`]) into a [`Word`], and
//! [`interpret`] walks the word with a turtle that draws stems as prisms and leaves as curved,
//! tapering blades.

mod blade;
mod expand;
mod expr;
mod grammar;
mod turtle;

pub use blade::{blade_width, Blade};
pub use grammar::Grammar;
pub use turtle::{interpret, TurtleOptions, TurtleOutput};

/// One module of a derived word: a symbol and its evaluated arguments.
#[derive(Clone, Debug, PartialEq)]
pub struct Module {
    /// The symbol (a letter or a turtle symbol).
    pub symbol: char,
    /// The argument values.
    pub args: Vec<f64>,
}

/// A derived string of modules.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Word(pub Vec<Module>);

impl std::fmt::Display for Word {
    /// Writes the word as grammar text, e.g. `F(1)[+(90)F(0.5)]A(2)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for m in &self.0 {
            write!(f, "{}", m.symbol)?;
            if !m.args.is_empty() {
                write!(f, "(")?;
                for (i, a) in m.args.iter().enumerate() {
                    if i > 0 {
                        write!(f, ",")?;
                    }
                    write!(f, "{a}")?;
                }
                write!(f, ")")?;
            }
        }
        Ok(())
    }
}

/// Bounds on an expansion, so a runaway grammar is an error rather than an out-of-memory crash.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// The most modules a word may hold.
    pub max_symbols: usize,
    /// The most rewriting steps (`iterations:` above this is an error).
    pub max_iterations: usize,
}

impl Default for Limits {
    /// One million modules, 64 iterations.
    fn default() -> Self {
        Limits {
            max_symbols: 1_000_000,
            max_iterations: 64,
        }
    }
}

#[cfg(test)]
mod tests;
