//! Rewriting: parameters, axiom and parallel application of productions, seeded.

use super::expr::Expr;
use super::grammar::{Grammar, ModuleTemplate};
use super::{Limits, Module, Word};
use crate::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

impl Grammar {
    /// Parameter values in declaration order, with `overrides` replacing declared values
    /// (later declarations see the overridden values).
    ///
    /// # Errors
    /// An override naming no declared parameter, or a non-finite value.
    pub fn param_values(&self, overrides: &[(&str, f64)], rng: &mut impl Rng) -> Result<Vec<f64>> {
        for (name, v) in overrides {
            if !self.params.iter().any(|(p, _)| p == name) {
                return Err(Error::Invalid(format!(
                    "{}: no parameter `{name}` to set (declared: {})",
                    self.name,
                    self.param_names().collect::<Vec<_>>().join(", ")
                )));
            }
            if !v.is_finite() {
                return Err(Error::Invalid(format!(
                    "{}: parameter `{name}` = {v} is not finite",
                    self.name
                )));
            }
        }
        let mut values = Vec::with_capacity(self.params.len());
        for (name, e) in &self.params {
            let v = match overrides.iter().find(|(n, _)| n == name) {
                Some((_, v)) => *v,
                None => e.eval(&[], &values, rng),
            };
            values.push(v);
        }
        Ok(values)
    }

    /// Derives the word: the axiom rewritten `iterations:` times, each step applying to every
    /// module the first production that matches it (same symbol and argument count, condition
    /// true). When that production has a weight `->(w)`, one of all the matching weighted
    /// productions is chosen with probability ∝ weight, from `ChaCha8Rng::seed_from_u64(seed)`.
    /// Modules without a matching production are copied.
    ///
    /// # Errors
    /// Unknown overrides, a non-finite or negative `iterations:`, more iterations or modules
    /// than `limits` allow.
    pub fn expand(&self, overrides: &[(&str, f64)], seed: u64, limits: &Limits) -> Result<Word> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let params = self.param_values(overrides, &mut rng)?;
        let n = self.iterations.eval(&[], &params, &mut rng);
        if !n.is_finite() || n < 0.0 {
            return Err(Error::Invalid(format!(
                "{}: iterations = {n} is not a count",
                self.name
            )));
        }
        if n.fract() != 0.0 {
            return Err(Error::Invalid(format!(
                "{}: iterations = {n} is not a whole number",
                self.name
            )));
        }
        if n > limits.max_iterations as f64 {
            return Err(Error::Invalid(format!(
                "{}: {n} iterations exceed the limit of {} (max depth)",
                self.name, limits.max_iterations
            )));
        }
        let mut word = Vec::new();
        self.instantiate(&self.axiom, &[], &params, &mut rng, &mut word, limits, 0)?;
        for step in 1..=n as usize {
            let mut next = Vec::with_capacity(word.len());
            for m in &word {
                match self.choose(m, &params, &mut rng)? {
                    Some(p) => {
                        let succ = &self.productions[p].successor;
                        self.instantiate(
                            succ, &m.args, &params, &mut rng, &mut next, limits, step,
                        )?;
                    }
                    None => {
                        push(&mut next, m.clone(), limits, &self.name, step)?;
                    }
                }
            }
            word = next;
        }
        Ok(Word(word))
    }

    /// The production that rewrites `m`, if one matches.
    ///
    /// # Errors
    /// A matching weighted production whose weight is not a positive finite number (NaN, 0
    /// or negative), naming its line.
    fn choose(&self, m: &Module, params: &[f64], rng: &mut ChaCha8Rng) -> Result<Option<usize>> {
        let matches = |p: &super::grammar::Production, rng: &mut ChaCha8Rng| {
            p.symbol == m.symbol
                && p.arity == m.args.len()
                && p.condition
                    .as_ref()
                    .is_none_or(|c| c.eval(&m.args, params, rng) != 0.0)
        };
        let Some(first) = self.productions.iter().position(|p| matches(p, rng)) else {
            return Ok(None);
        };
        if self.productions[first].weight.is_none() {
            return Ok(Some(first));
        }
        let mut weighted: Vec<(usize, f64)> = Vec::new();
        for (i, p) in self.productions.iter().enumerate() {
            if let Some(we) = &p.weight {
                if matches(p, rng) {
                    let w = we.eval(&m.args, params, rng);
                    if !(w.is_finite() && w > 0.0) {
                        return Err(Error::Grammar {
                            source_name: self.name.clone(),
                            line: p.line,
                            column: 1,
                            message: format!(
                                "the weight of this production is {w} for module `{}`{:?}: a \
                                 weight must be a positive number",
                                m.symbol, m.args
                            ),
                        });
                    }
                    weighted.push((i, w));
                }
            }
        }
        let total: f64 = weighted.iter().map(|(_, w)| w).sum();
        let mut u = rng.random::<f64>() * total;
        for &(i, w) in &weighted {
            if u < w {
                return Ok(Some(i));
            }
            u -= w;
        }
        Ok(Some(weighted.last().expect("at least the first").0))
    }

    #[allow(clippy::too_many_arguments)]
    fn instantiate(
        &self,
        templates: &[ModuleTemplate],
        formals: &[f64],
        params: &[f64],
        rng: &mut ChaCha8Rng,
        out: &mut Vec<Module>,
        limits: &Limits,
        step: usize,
    ) -> Result<()> {
        for t in templates {
            let args = t
                .args
                .iter()
                .map(|e: &Expr| e.eval(formals, params, rng))
                .collect();
            push(
                out,
                Module {
                    symbol: t.symbol,
                    args,
                },
                limits,
                &self.name,
                step,
            )?;
        }
        Ok(())
    }
}

fn push(out: &mut Vec<Module>, m: Module, limits: &Limits, name: &str, step: usize) -> Result<()> {
    if out.len() >= limits.max_symbols {
        return Err(Error::Invalid(format!(
            "{name}: the word grew past the limit of {} modules at iteration {step} (raise it \
             with `limits: {{max_lsystem_modules: N}}` in the experiment)",
            limits.max_symbols
        )));
    }
    out.push(m);
    Ok(())
}
