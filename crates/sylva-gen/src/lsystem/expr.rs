//! Arithmetic expressions of module arguments, conditions and parameters.

use rand::Rng;

/// Where a name in an expression refers to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Var {
    /// The i-th formal parameter of the production's predecessor.
    Formal(usize),
    /// The i-th grammar parameter (`param` line).
    Param(usize),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Pow,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Func {
    Sin,
    Cos,
    Tan,
    Sqrt,
    Abs,
    Exp,
    Ln,
    Floor,
    Ceil,
    Round,
    Min,
    Max,
    Pow,
    Clamp,
    Uniform,
}

impl Func {
    fn from_name(name: &str) -> Option<(Func, usize)> {
        Some(match name {
            "sin" => (Func::Sin, 1),
            "cos" => (Func::Cos, 1),
            "tan" => (Func::Tan, 1),
            "sqrt" => (Func::Sqrt, 1),
            "abs" => (Func::Abs, 1),
            "exp" => (Func::Exp, 1),
            "ln" => (Func::Ln, 1),
            "floor" => (Func::Floor, 1),
            "ceil" => (Func::Ceil, 1),
            "round" => (Func::Round, 1),
            "min" => (Func::Min, 2),
            "max" => (Func::Max, 2),
            "pow" => (Func::Pow, 2),
            "clamp" => (Func::Clamp, 3),
            "uniform" => (Func::Uniform, 2),
            _ => return None,
        })
    }
}

/// An expression tree with names resolved.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Expr {
    Num(f64),
    Var(Var),
    Neg(Box<Expr>),
    Not(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    Call(Func, Vec<Expr>),
}

fn truth(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

impl Expr {
    /// Evaluates with the formal arguments and parameter values; `uniform` draws from `rng`.
    pub(crate) fn eval(&self, formals: &[f64], params: &[f64], rng: &mut impl Rng) -> f64 {
        match self {
            Expr::Num(v) => *v,
            Expr::Var(Var::Formal(i)) => formals[*i],
            Expr::Var(Var::Param(i)) => params[*i],
            Expr::Neg(e) => -e.eval(formals, params, rng),
            Expr::Not(e) => truth(e.eval(formals, params, rng) == 0.0),
            Expr::Bin(op, a, b) => {
                let x = a.eval(formals, params, rng);
                // Short-circuit logic, so a guarded expression is not evaluated.
                match op {
                    BinOp::And => return truth(x != 0.0 && b.eval(formals, params, rng) != 0.0),
                    BinOp::Or => return truth(x != 0.0 || b.eval(formals, params, rng) != 0.0),
                    _ => {}
                }
                let y = b.eval(formals, params, rng);
                match op {
                    BinOp::Add => x + y,
                    BinOp::Sub => x - y,
                    BinOp::Mul => x * y,
                    BinOp::Div => x / y,
                    BinOp::Rem => x % y,
                    BinOp::Pow => x.powf(y),
                    BinOp::Lt => truth(x < y),
                    BinOp::Le => truth(x <= y),
                    BinOp::Gt => truth(x > y),
                    BinOp::Ge => truth(x >= y),
                    BinOp::Eq => truth(x == y),
                    BinOp::Ne => truth(x != y),
                    BinOp::And | BinOp::Or => unreachable!("handled above"),
                }
            }
            Expr::Call(f, args) => {
                let mut v = [0.0f64; 3];
                for (slot, a) in v.iter_mut().zip(args) {
                    *slot = a.eval(formals, params, rng);
                }
                match f {
                    Func::Sin => v[0].sin(),
                    Func::Cos => v[0].cos(),
                    Func::Tan => v[0].tan(),
                    Func::Sqrt => v[0].sqrt(),
                    Func::Abs => v[0].abs(),
                    Func::Exp => v[0].exp(),
                    Func::Ln => v[0].ln(),
                    Func::Floor => v[0].floor(),
                    Func::Ceil => v[0].ceil(),
                    Func::Round => v[0].round(),
                    Func::Min => v[0].min(v[1]),
                    Func::Max => v[0].max(v[1]),
                    Func::Pow => v[0].powf(v[1]),
                    Func::Clamp => v[0].max(v[1]).min(v[2]),
                    Func::Uniform => v[0] + (v[1] - v[0]) * rng.random::<f64>(),
                }
            }
        }
    }
}

/// A parse failure at a byte offset of the line.
#[derive(Debug)]
pub(crate) struct ParseError {
    pub(crate) at: usize,
    pub(crate) message: String,
}

/// Deepest nesting of an expression: parentheses, function calls, unary signs and `**`
/// chains while parsing, and the height of the expression tree (so that evaluating and
/// dropping it cannot overflow the stack either).
pub(crate) const MAX_EXPR_DEPTH: usize = 256;

/// A parsed sub-expression and the height of its tree.
type Parsed = Result<(Expr, usize), ParseError>;

/// A cursor over one line of grammar text.
pub(crate) struct Cursor<'a> {
    pub(crate) src: &'a str,
    pub(crate) pos: usize,
    /// Current nesting of the recursive-descent parser (see [`MAX_EXPR_DEPTH`]).
    depth: usize,
}

impl<'a> Cursor<'a> {
    pub(crate) fn new(src: &'a str, pos: usize) -> Self {
        Cursor { src, pos, depth: 0 }
    }

    pub(crate) fn skip_ws(&mut self) {
        while let Some(c) = self.peek() {
            if c.is_whitespace() {
                self.pos += c.len_utf8();
            } else {
                break;
            }
        }
    }

    pub(crate) fn peek(&self) -> Option<char> {
        self.src[self.pos..].chars().next()
    }

    pub(crate) fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += c.len_utf8();
        Some(c)
    }

    /// Consumes `s` (after whitespace) if it comes next.
    pub(crate) fn eat(&mut self, s: &str) -> bool {
        self.skip_ws();
        if self.src[self.pos..].starts_with(s) {
            self.pos += s.len();
            true
        } else {
            false
        }
    }

    pub(crate) fn error<T>(&self, message: impl Into<String>) -> Result<T, ParseError> {
        Err(ParseError {
            at: self.pos,
            message: message.into(),
        })
    }

    pub(crate) fn expect(&mut self, s: &str) -> Result<(), ParseError> {
        if self.eat(s) {
            Ok(())
        } else {
            let found = self
                .peek()
                .map_or("the end of the line".into(), |c| format!("`{c}`"));
            self.error(format!("expected `{s}`, found {found}"))
        }
    }

    /// An identifier `[A-Za-z_][A-Za-z0-9_]*`, if one comes next.
    pub(crate) fn ident(&mut self) -> Option<&'a str> {
        self.skip_ws();
        let start = self.pos;
        let rest = &self.src[start..];
        let mut end = 0;
        for (i, c) in rest.char_indices() {
            let ok = c == '_' || c.is_ascii_alphabetic() || (i > 0 && c.is_ascii_digit());
            if !ok {
                break;
            }
            end = i + c.len_utf8();
        }
        if end == 0 {
            return None;
        }
        self.pos += end;
        Some(&rest[..end])
    }

    /// Parses an expression; `lookup` resolves names.
    pub(crate) fn expr(
        &mut self,
        lookup: &dyn Fn(&str) -> Option<Var>,
    ) -> Result<Expr, ParseError> {
        self.nested(lookup).map(|(e, _)| e)
    }

    fn too_deep<T>(&self) -> Result<T, ParseError> {
        self.error(format!(
            "the expression is nested deeper than {MAX_EXPR_DEPTH} levels (parentheses, \
             operators, signs or calls); simplify it"
        ))
    }

    /// An error when a tree of height `h` is too deep.
    fn check_height(&self, h: usize) -> Result<(), ParseError> {
        if h > MAX_EXPR_DEPTH {
            return self.too_deep();
        }
        Ok(())
    }

    /// A full expression one nesting level down, with the depth guard around it.
    fn nested(&mut self, lookup: &dyn Fn(&str) -> Option<Var>) -> Parsed {
        self.depth += 1;
        if self.depth > MAX_EXPR_DEPTH {
            self.depth -= 1;
            return self.too_deep();
        }
        let r = self.binary(0, lookup);
        self.depth -= 1;
        r
    }

    /// A unary expression one nesting level down (after a sign or `**`), depth-guarded.
    fn nested_unary(&mut self, lookup: &dyn Fn(&str) -> Option<Var>) -> Parsed {
        self.depth += 1;
        if self.depth > MAX_EXPR_DEPTH {
            self.depth -= 1;
            return self.too_deep();
        }
        let r = self.unary(lookup);
        self.depth -= 1;
        r
    }

    fn binary(&mut self, level: usize, lookup: &dyn Fn(&str) -> Option<Var>) -> Parsed {
        // Precedence levels, loosest first.
        const LEVELS: [&[(&str, BinOp)]; 5] = [
            &[("||", BinOp::Or)],
            &[("&&", BinOp::And)],
            &[
                ("<=", BinOp::Le),
                (">=", BinOp::Ge),
                ("==", BinOp::Eq),
                ("!=", BinOp::Ne),
                ("<", BinOp::Lt),
                (">", BinOp::Gt),
            ],
            &[("+", BinOp::Add), ("-", BinOp::Sub)],
            &[("*", BinOp::Mul), ("/", BinOp::Div), ("%", BinOp::Rem)],
        ];
        if level == LEVELS.len() {
            return self.unary(lookup);
        }
        let (mut lhs, mut height) = self.binary(level + 1, lookup)?;
        'outer: loop {
            self.skip_ws();
            for (tok, op) in LEVELS[level] {
                // `*` must not swallow the power operator `**`.
                if *tok == "*" && self.src[self.pos..].starts_with("**") {
                    continue;
                }
                if self.src[self.pos..].starts_with(tok) {
                    self.pos += tok.len();
                    let (rhs, h) = self.binary(level + 1, lookup)?;
                    height = height.max(h) + 1;
                    self.check_height(height)?;
                    lhs = Expr::Bin(*op, Box::new(lhs), Box::new(rhs));
                    continue 'outer;
                }
            }
            return Ok((lhs, height));
        }
    }

    fn unary(&mut self, lookup: &dyn Fn(&str) -> Option<Var>) -> Parsed {
        self.skip_ws();
        if self.src[self.pos..].starts_with("!=") {
            return self.error("expected an expression, found `!=`");
        }
        if self.eat("-") {
            let (e, h) = self.nested_unary(lookup)?;
            self.check_height(h + 1)?;
            return Ok((Expr::Neg(Box::new(e)), h + 1));
        }
        if self.eat("+") {
            return self.nested_unary(lookup);
        }
        if self.eat("!") {
            let (e, h) = self.nested_unary(lookup)?;
            self.check_height(h + 1)?;
            return Ok((Expr::Not(Box::new(e)), h + 1));
        }
        let (base, hb) = self.primary(lookup)?;
        if self.eat("**") {
            let (exp, he) = self.nested_unary(lookup)?;
            let h = hb.max(he) + 1;
            self.check_height(h)?;
            return Ok((Expr::Bin(BinOp::Pow, Box::new(base), Box::new(exp)), h));
        }
        Ok((base, hb))
    }

    fn primary(&mut self, lookup: &dyn Fn(&str) -> Option<Var>) -> Parsed {
        self.skip_ws();
        let start = self.pos;
        match self.peek() {
            Some(c) if c.is_ascii_digit() || c == '.' => {
                let rest = &self.src[start..];
                let mut end = 0;
                let bytes = rest.as_bytes();
                while end < bytes.len() {
                    let b = bytes[end];
                    let exp_sign = (b == b'+' || b == b'-')
                        && end > 0
                        && matches!(bytes[end - 1], b'e' | b'E');
                    if b.is_ascii_digit() || b == b'.' || b == b'e' || b == b'E' || exp_sign {
                        end += 1;
                    } else {
                        break;
                    }
                }
                match rest[..end].parse::<f64>() {
                    Ok(v) => {
                        self.pos += end;
                        Ok((Expr::Num(v), 1))
                    }
                    Err(_) => self.error(format!("`{}` is not a number", &rest[..end])),
                }
            }
            Some('(') => {
                self.bump();
                let e = self.nested(lookup)?;
                self.expect(")")?;
                Ok(e)
            }
            Some(c) if c.is_ascii_alphabetic() || c == '_' => {
                let name = self.ident().expect("an identifier starts here");
                self.skip_ws();
                if self.peek() == Some('(') {
                    let Some((f, arity)) = Func::from_name(name) else {
                        self.pos = start;
                        return self.error(format!(
                            "unknown function `{name}` (known: sin cos tan sqrt abs exp ln floor \
                             ceil round min max pow clamp uniform)"
                        ));
                    };
                    self.bump();
                    let mut args = Vec::new();
                    let mut height = 0;
                    if !self.eat(")") {
                        loop {
                            let (a, h) = self.nested(lookup)?;
                            height = height.max(h);
                            args.push(a);
                            if self.eat(")") {
                                break;
                            }
                            self.expect(",")?;
                        }
                    }
                    if args.len() != arity {
                        self.pos = start;
                        return self.error(format!(
                            "`{name}` takes {arity} argument(s), got {}",
                            args.len()
                        ));
                    }
                    self.check_height(height + 1)?;
                    return Ok((Expr::Call(f, args), height + 1));
                }
                if name == "pi" {
                    return Ok((Expr::Num(std::f64::consts::PI), 1));
                }
                match lookup(name) {
                    Some(v) => Ok((Expr::Var(v), 1)),
                    None => {
                        self.pos = start;
                        self.error(format!(
                            "unknown name `{name}` (not a parameter of this module or a `param`)"
                        ))
                    }
                }
            }
            Some(c) => self.error(format!("expected an expression, found `{c}`")),
            None => self.error("expected an expression, found the end of the line"),
        }
    }
}
