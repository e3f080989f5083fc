//! The grammar text: `param`, `axiom:`, `iterations:` and production lines.

use super::expr::{Cursor, Expr, ParseError, Var};
use crate::{Error, Result};

/// Symbols the turtle interprets besides letters.
pub(crate) const TURTLE_SYMBOLS: &str = "+-&^\\/|[]!$";

/// A module with argument expressions (in an axiom or a successor).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ModuleTemplate {
    pub(crate) symbol: char,
    pub(crate) args: Vec<Expr>,
}

/// One production `A(x, y) : condition ->(weight) successor`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Production {
    pub(crate) symbol: char,
    pub(crate) arity: usize,
    pub(crate) condition: Option<Expr>,
    pub(crate) weight: Option<Expr>,
    pub(crate) successor: Vec<ModuleTemplate>,
    /// 1-based line of the production, for messages.
    pub(crate) line: usize,
}

/// A parsed parametric, stochastic, bracketed, context-free L-system.
#[derive(Clone, Debug, PartialEq)]
pub struct Grammar {
    pub(crate) name: String,
    pub(crate) params: Vec<(String, Expr)>,
    pub(crate) axiom: Vec<ModuleTemplate>,
    pub(crate) iterations: Expr,
    pub(crate) productions: Vec<Production>,
}

fn column(line: &str, at: usize) -> usize {
    line[..at.min(line.len())].chars().count() + 1
}

impl Grammar {
    /// Parses grammar text; `name` labels errors (a file name, say). See `lsystems/README.md`.
    ///
    /// # Errors
    /// [`Error::Grammar`] with the line and column of the first problem.
    pub fn parse(text: &str, name: &str) -> Result<Grammar> {
        let mut g = Grammar {
            name: name.to_string(),
            params: Vec::new(),
            axiom: Vec::new(),
            iterations: Expr::Num(0.0),
            productions: Vec::new(),
        };
        let mut have_axiom = false;
        let mut have_iterations = false;
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = raw.split('#').next().unwrap_or("");
            let wrap = |e: ParseError| Error::Grammar {
                source_name: name.to_string(),
                line: line_no,
                column: column(raw, e.at),
                message: e.message,
            };
            let mut c = Cursor::new(line, 0);
            c.skip_ws();
            if c.pos == line.len() {
                continue;
            }
            let start = c.pos;
            let word = c.ident();
            let params = &g.params;
            let param_lookup = |n: &str| params.iter().position(|(p, _)| p == n).map(Var::Param);
            match word {
                Some("param") if c.peek().is_some_and(char::is_whitespace) => {
                    let at = {
                        c.skip_ws();
                        c.pos
                    };
                    let Some(pname) = c.ident() else {
                        return Err(wrap(ParseError {
                            at,
                            message: "expected a parameter name after `param`".into(),
                        }));
                    };
                    if g.params.iter().any(|(p, _)| p == pname) || pname == "pi" {
                        return Err(wrap(ParseError {
                            at,
                            message: format!("parameter `{pname}` is defined twice"),
                        }));
                    }
                    c.expect("=").map_err(wrap)?;
                    let e = c.expr(&param_lookup).map_err(wrap)?;
                    end_of_line(&mut c).map_err(wrap)?;
                    g.params.push((pname.to_string(), e));
                }
                Some("axiom") if c.eat(":") => {
                    if have_axiom {
                        return Err(wrap(ParseError {
                            at: start,
                            message: "a second `axiom:` line".into(),
                        }));
                    }
                    g.axiom = modules(&mut c, &param_lookup).map_err(wrap)?;
                    have_axiom = true;
                }
                Some("iterations") if c.eat(":") => {
                    if have_iterations {
                        return Err(wrap(ParseError {
                            at: start,
                            message: "a second `iterations:` line".into(),
                        }));
                    }
                    g.iterations = c.expr(&param_lookup).map_err(wrap)?;
                    end_of_line(&mut c).map_err(wrap)?;
                    have_iterations = true;
                }
                _ => {
                    c.pos = start;
                    let p = production(line, start, &g.params, line_no).map_err(wrap)?;
                    g.productions.push(p);
                }
            }
        }
        if !have_axiom {
            return Err(Error::Grammar {
                source_name: name.to_string(),
                line: text.lines().count().max(1),
                column: 1,
                message: "the grammar has no `axiom:` line".into(),
            });
        }
        Ok(g)
    }

    /// Reads and parses a grammar file.
    ///
    /// # Errors
    /// A missing file, or [`Error::Grammar`] naming the file, line and column.
    pub fn from_file(path: &std::path::Path) -> Result<Grammar> {
        let text =
            sylva_scene::input::read_text_capped(path, sylva_scene::input::MAX_GRAMMAR_BYTES)
                .map_err(|source| Error::Io {
                    path: path.to_path_buf(),
                    source,
                })?;
        Grammar::parse(&text, &path.display().to_string())
    }

    /// The grammar's name (its file name or label), as errors give it.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Expands the grammar ([`Grammar::expand`]) and draws the word with the turtle
    /// ([`super::interpret`]); an error of the turtle names the grammar.
    ///
    /// # Errors
    /// [`Grammar::expand`]'s and [`super::interpret`]'s, the latter prefixed with the
    /// grammar's name.
    pub fn build(
        &self,
        overrides: &[(&str, f64)],
        seed: u64,
        limits: &super::Limits,
        turtle: &super::TurtleOptions,
    ) -> Result<super::TurtleOutput> {
        let word = self.expand(overrides, seed, limits)?;
        super::interpret(&word, turtle).map_err(|e| match e {
            Error::Invalid(m) => Error::Invalid(format!(
                "{}: in the word it derives ({} modules): {m}",
                self.name,
                word.0.len()
            )),
            other => other,
        })
    }

    /// The names of the grammar's parameters, in declaration order.
    pub fn param_names(&self) -> impl Iterator<Item = &str> {
        self.params.iter().map(|(n, _)| n.as_str())
    }
}

fn end_of_line(c: &mut Cursor) -> std::result::Result<(), ParseError> {
    c.skip_ws();
    match c.peek() {
        None => Ok(()),
        Some(ch) => c.error(format!("unexpected `{ch}` after the expression")),
    }
}

/// Modules up to the end of the cursor's text.
fn modules(
    c: &mut Cursor,
    lookup: &dyn Fn(&str) -> Option<Var>,
) -> std::result::Result<Vec<ModuleTemplate>, ParseError> {
    let mut out = Vec::new();
    loop {
        c.skip_ws();
        let Some(symbol) = c.peek() else {
            return Ok(out);
        };
        if !(symbol.is_ascii_alphabetic() || TURTLE_SYMBOLS.contains(symbol)) {
            return c.error(format!(
                "`{symbol}` is not a module: modules are single letters or one of {TURTLE_SYMBOLS}"
            ));
        }
        c.bump();
        let mut args = Vec::new();
        // Arguments must follow the symbol directly: `F (1)` would be ambiguous.
        if c.peek() == Some('(') {
            c.bump();
            if !c.eat(")") {
                loop {
                    args.push(c.expr(lookup)?);
                    if c.eat(")") {
                        break;
                    }
                    c.expect(",")?;
                }
            }
        }
        out.push(ModuleTemplate { symbol, args });
    }
}

fn production(
    line: &str,
    start: usize,
    params: &[(String, Expr)],
    line_no: usize,
) -> std::result::Result<Production, ParseError> {
    let Some(arrow) = line.find("->") else {
        return Err(ParseError {
            at: start,
            message: "expected `param NAME = value`, `axiom: ...`, `iterations: N` or a production `A(x) : condition -> successor`".into(),
        });
    };
    let head = &line[..arrow];
    let mut c = Cursor::new(head, start);
    let Some(symbol) = c.bump() else {
        return Err(ParseError {
            at: start,
            message: "a production needs a predecessor symbol before `->` (e.g. `A -> F A`)".into(),
        });
    };
    if !(symbol.is_ascii_alphabetic() || TURTLE_SYMBOLS.contains(symbol))
        || symbol == '['
        || symbol == ']'
    {
        return Err(ParseError {
            at: start,
            message: format!("`{symbol}` cannot be a predecessor"),
        });
    }
    let mut formals: Vec<String> = Vec::new();
    if c.peek() == Some('(') {
        c.bump();
        if !c.eat(")") {
            loop {
                c.skip_ws();
                let at = c.pos;
                let Some(name) = c.ident() else {
                    return c.error("expected a formal parameter name");
                };
                if formals.iter().any(|f| f == name) {
                    return Err(ParseError {
                        at,
                        message: format!("formal parameter `{name}` appears twice"),
                    });
                }
                formals.push(name.to_string());
                if c.eat(")") {
                    break;
                }
                c.expect(",")?;
            }
        }
    }
    let lookup = |n: &str| {
        formals
            .iter()
            .position(|f| f == n)
            .map(Var::Formal)
            .or_else(|| params.iter().position(|(p, _)| p == n).map(Var::Param))
    };
    let condition = if c.eat(":") {
        let e = c.expr(&lookup)?;
        end_of_line(&mut c)?;
        Some(e)
    } else {
        end_of_line(&mut c)?;
        None
    };
    let mut c = Cursor::new(line, arrow + 2);
    let weight = if c.peek() == Some('(') {
        c.bump();
        let e = c.expr(&lookup)?;
        c.expect(")")?;
        Some(e)
    } else {
        None
    };
    let successor = modules(&mut c, &lookup)?;
    Ok(Production {
        symbol,
        arity: formals.len(),
        condition,
        weight,
        successor,
        line: line_no,
    })
}
