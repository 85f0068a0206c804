//! Expressions of x typed by a user (see issue: metro sample).
//!
//! A target function such as `if(abs(x-0.5)<0.1, 0, (x-.5)^2)` is parsed by a
//! hand-written recursive-descent parser straight into a tree of closures, one
//! per operation, each specialised for its operator and for operands that are
//! `x` itself or a constant; [`Expr::eval`] calls the root. That is the one
//! evaluator. Measured (issue 11): up to 1.7x faster than a stack machine
//! where the arithmetic is cheap (`(x-0.5)^2`: 2.5 against 4.2 ns), the same
//! where `exp` dominates; 1.3–1.6x faster than closures that look at their
//! operands' kind on every call; 2–4x faster than a recursive `match` over an
//! enum tree.
//!
//! Constant folding is part of building the tree: a node whose operands are
//! all constants is replaced by a constant, computed by the very function the
//! node would run (and `if` with a constant condition by the chosen branch),
//! so folding never changes a result. A few rewrites are exact by
//! construction: `a^n` for a small integer constant `n` is a closure for that
//! `n` (`x^2` one multiply, `x^1` is `x`), and `a/c` is `a*(1/c)` when `c` is a
//! power of two.
//!
//! A sum or product of more than four operators (`x+x+...+x`) is one node
//! that loops over its operands, so the tree is at most 11 × [`MAX_DEPTH`]
//! calls tall whatever the length of the input: evaluating or dropping it
//! never recurses deeply. `eval` never panics.
//!
//! # Grammar (lowest precedence first)
//!
//! ```text
//! compare := sum [ ('<' | '<=' | '>' | '>=' | '==' | '!=') sum ]   non-associative
//! sum     := term  { ('+' | '-') term }                             left-associative
//! term    := unary { ('*' | '/') unary }                            left-associative
//! unary   := ('-' | '+') unary | power
//! power   := primary [ '^' unary ]                                  right-associative
//! primary := number | 'x' | 'pi' | 'e' | name '(' compare {',' compare} ')' | '(' compare ')'
//! ```
//!
//! So `-x^2` is `-(x^2)`, `2^-1` is `0.5`, `2^3^2` is `2^9`, and `a < b < c`
//! is an error (write `(a < b) < c` if that is really meant). Comparisons give
//! 1 or 0. Numbers are decimal: `3`, `.5`, `2.`, `1e-6`, `1E+300`; a literal
//! that overflows to infinity is an error. Names are case-sensitive. Functions:
//! `exp log sqrt abs sin cos` (1 argument), `min max` (2), `if(c, a, b)` (3;
//! `a` when `c != 0`, so also when `c` is NaN; only the chosen branch is
//! evaluated). Whitespace (ASCII) is allowed anywhere between tokens.
//!
//! # Arithmetic
//!
//! IEEE double semantics throughout: `log(-1)` is NaN, `1/0` is inf, and
//! `min`/`max` are [`f64::min`]/[`f64::max`] (a NaN argument is ignored).
//! `a^b` is defined as repeated multiplication when `b` is an integer with
//! `|b| <= 16` (so `x^2` is exactly `x*x`), as `exp(b)` when `a` is exactly
//! the constant `e`, and [`f64::powf`] otherwise. Constant folding evaluates
//! with the very same functions, so folding never changes a result.
//!
//! # Limits
//!
//! Inputs longer than [`MAX_LEN`] bytes and nesting deeper than [`MAX_DEPTH`]
//! (parentheses, function calls, unary signs and `^` chains all count) are
//! rejected with a [`ParseError`], so no input can overflow the parser's stack.

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

/// Longest accepted source, in bytes.
pub const MAX_LEN: usize = 10_000;
/// Deepest accepted nesting of parentheses, calls, unary signs and `^`.
pub const MAX_DEPTH: usize = 200;

/// Integer exponents up to this magnitude are computed by repeated multiplication.
const MAX_POWI: f64 = 16.0;

/// Sums and products of up to this many operators are nested binary nodes;
/// longer ones loop (see [`chain`]).
const NESTED: usize = 4;

/// The names a user may write, for error messages.
const KNOWN: &str = "x, pi, e, exp, log, sqrt, abs, sin, cos, min, max, if";

/// Why a source text is not an expression.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError {
    /// What is wrong, without the location.
    pub message: String,
    /// Byte offset in the input where the problem was found.
    pub position: usize,
}

impl fmt::Display for ParseError {
    /// One line: the message and a 1-based column. The column is the byte
    /// offset plus one; every error is found at or before the first
    /// non-ASCII character (none is a valid token), so this is also the
    /// character column.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at column {}", self.message, self.position + 1)
    }
}

impl std::error::Error for ParseError {}

fn err<T>(position: usize, message: impl Into<String>) -> Result<T, ParseError> {
    Err(ParseError {
        message: message.into(),
        position,
    })
}

// ---------------------------------------------------------------- arithmetic

/// `a^n` by binary powering (the algorithm of compiler-rt's `__powidf2`),
/// written out so that results do not depend on how the compiler lowers `powi`.
#[inline]
fn powi(mut a: f64, n: i32) -> f64 {
    let mut b = n;
    let mut r = 1.0;
    loop {
        if b & 1 != 0 {
            r *= a;
        }
        b /= 2;
        if b == 0 {
            break;
        }
        a *= a;
    }
    if n < 0 { 1.0 / r } else { r }
}

/// The small integer `b` is, if it is one (see the module documentation).
#[inline]
fn small_int(b: f64) -> Option<i32> {
    if b.abs() <= MAX_POWI && b == b.trunc() {
        Some(b as i32)
    } else {
        None
    }
}

/// The language's `a^b`.
#[inline]
fn pow(a: f64, b: f64) -> f64 {
    if let Some(n) = small_int(b) {
        powi(a, n)
    } else if a == std::f64::consts::E {
        b.exp()
    } else {
        a.powf(b)
    }
}

#[inline(always)]
fn truth(c: bool) -> f64 {
    if c { 1.0 } else { 0.0 }
}

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Min,
    Max,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl Bin {
    #[inline(always)]
    fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Bin::Add => a + b,
            Bin::Sub => a - b,
            Bin::Mul => a * b,
            Bin::Div => a / b,
            Bin::Pow => pow(a, b),
            Bin::Min => a.min(b),
            Bin::Max => a.max(b),
            Bin::Lt => truth(a < b),
            Bin::Le => truth(a <= b),
            Bin::Gt => truth(a > b),
            Bin::Ge => truth(a >= b),
            Bin::Eq => truth(a == b),
            Bin::Ne => truth(a != b),
        }
    }

    fn is_comparison(self) -> bool {
        matches!(
            self,
            Bin::Lt | Bin::Le | Bin::Gt | Bin::Ge | Bin::Eq | Bin::Ne
        )
    }
}

/// Unary functions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Un {
    Neg,
    Abs,
    Exp,
    Log,
    Sqrt,
    Sin,
    Cos,
}

impl Un {
    #[inline(always)]
    fn apply(self, a: f64) -> f64 {
        match self {
            Un::Neg => -a,
            Un::Abs => a.abs(),
            Un::Exp => a.exp(),
            Un::Log => a.ln(),
            Un::Sqrt => a.sqrt(),
            Un::Sin => a.sin(),
            Un::Cos => a.cos(),
        }
    }
}

// ---------------------------------------------------------------- the tree

/// A compiled subexpression.
type Node = Arc<dyn Fn(f64) -> f64 + Send + Sync>;

/// A subexpression as the parser builds it. Leaves are kept apart from
/// closures so that their parents can specialise for them, and fold them.
#[derive(Clone)]
enum Val {
    X,
    Const(f64),
    /// A closure and its height: how deeply calling it nests calls (>= 1).
    Node(Node, usize),
}

impl Val {
    #[inline(always)]
    fn eval(&self, x: f64) -> f64 {
        match self {
            Val::X => x,
            Val::Const(c) => *c,
            Val::Node(f, _) => f(x),
        }
    }

    fn height(&self) -> usize {
        match self {
            Val::X | Val::Const(_) => 0,
            Val::Node(_, h) => *h,
        }
    }
}

fn node(f: impl Fn(f64) -> f64 + Send + Sync + 'static, height: usize) -> Val {
    Val::Node(Arc::new(f), height)
}

/// `$f($($arg,)* op)` with `op` the function of the operator `$b`: one closure
/// type per operator, so that the operator is not dispatched at run time.
macro_rules! with_bin {
    ($b:expr, $f:ident($($arg:expr),*)) => {
        match $b {
            Bin::Add => $f($($arg,)* |p, q| Bin::Add.apply(p, q)),
            Bin::Sub => $f($($arg,)* |p, q| Bin::Sub.apply(p, q)),
            Bin::Mul => $f($($arg,)* |p, q| Bin::Mul.apply(p, q)),
            Bin::Div => $f($($arg,)* |p, q| Bin::Div.apply(p, q)),
            Bin::Pow => $f($($arg,)* |p, q| Bin::Pow.apply(p, q)),
            Bin::Min => $f($($arg,)* |p, q| Bin::Min.apply(p, q)),
            Bin::Max => $f($($arg,)* |p, q| Bin::Max.apply(p, q)),
            Bin::Lt => $f($($arg,)* |p, q| Bin::Lt.apply(p, q)),
            Bin::Le => $f($($arg,)* |p, q| Bin::Le.apply(p, q)),
            Bin::Gt => $f($($arg,)* |p, q| Bin::Gt.apply(p, q)),
            Bin::Ge => $f($($arg,)* |p, q| Bin::Ge.apply(p, q)),
            Bin::Eq => $f($($arg,)* |p, q| Bin::Eq.apply(p, q)),
            Bin::Ne => $f($($arg,)* |p, q| Bin::Ne.apply(p, q)),
        }
    };
}

/// `f(a)`; a constant is folded.
fn un(a: Val, f: impl Fn(f64) -> f64 + Send + Sync + 'static) -> Val {
    let h = a.height() + 1;
    match a {
        Val::Const(c) => Val::Const(f(c)),
        Val::X => node(f, 1),
        Val::Node(a, _) => node(move |x| f(a(x)), h),
    }
}

/// `f(a, b)`, specialised for each operand being x, a constant or a node;
/// two constants are folded.
fn bin(a: Val, b: Val, f: impl Fn(f64, f64) -> f64 + Send + Sync + 'static) -> Val {
    use Val::{Const, Node, X};
    let h = a.height().max(b.height()) + 1;
    match (a, b) {
        (Const(p), Const(q)) => Const(f(p, q)),
        (X, X) => node(move |x| f(x, x), h),
        (X, Const(c)) => node(move |x| f(x, c), h),
        (Const(c), X) => node(move |x| f(c, x), h),
        (X, Node(b, _)) => node(move |x| f(x, b(x)), h),
        (Node(a, _), X) => node(move |x| f(a(x), x), h),
        (Const(c), Node(b, _)) => node(move |x| f(c, b(x)), h),
        (Node(a, _), Const(c)) => node(move |x| f(a(x), c), h),
        (Node(a, _), Node(b, _)) => node(move |x| f(a(x), b(x)), h),
    }
}

/// `f(a)` for a function of the language.
fn unary(f: Un, a: Val) -> Val {
    match f {
        Un::Neg => un(a, |t| Un::Neg.apply(t)),
        Un::Abs => un(a, |t| Un::Abs.apply(t)),
        Un::Exp => un(a, |t| Un::Exp.apply(t)),
        Un::Log => un(a, |t| Un::Log.apply(t)),
        Un::Sqrt => un(a, |t| Un::Sqrt.apply(t)),
        Un::Sin => un(a, |t| Un::Sin.apply(t)),
        Un::Cos => un(a, |t| Un::Cos.apply(t)),
    }
}

/// `a op b`, with the exact rewrites of the module documentation.
fn binary(op: Bin, a: Val, b: Val) -> Val {
    match (op, &b) {
        (Bin::Pow, &Val::Const(c)) => match small_int(c) {
            // What `pow` computes for these exponents, bit for bit.
            Some(1) => a,
            Some(2) => un(a, |t| t * t),
            Some(n) => un(a, move |t| powi(t, n)),
            None => with_bin!(op, bin(a, b)),
        },
        // Exact when c is a power of two with a normal reciprocal.
        (Bin::Div, &Val::Const(c))
            if c.is_normal() && (1.0 / c).is_normal() && c.to_bits() & ((1 << 52) - 1) == 0 =>
        {
            with_bin!(Bin::Mul, bin(a, Val::Const(1.0 / c)))
        }
        _ => with_bin!(op, bin(a, b)),
    }
}

/// `if(c, a, b)`: `a` when `c != 0` (so also when c is NaN); only the chosen
/// branch is evaluated. A constant condition keeps just its branch.
fn select(c: Val, a: Val, b: Val) -> Val {
    let h = c.height().max(a.height()).max(b.height()) + 1;
    match c {
        Val::Const(c) => {
            if c != 0.0 {
                a
            } else {
                b
            }
        }
        c => node(
            move |x| {
                if c.eval(x) != 0.0 {
                    a.eval(x)
                } else {
                    b.eval(x)
                }
            },
            h,
        ),
    }
}

/// `first op1 r1 op2 r2 ...`, left-associative (a sum or a product): nested
/// binary nodes for up to [`NESTED`] operators and for a constant prefix
/// (`2*pi*x`), then one node that loops over the remaining operands, so that
/// `x+x+...+x` is not a tree thousands of calls tall. The loop costs about
/// 0.5 ns per operand more than nested nodes.
fn chain(first: Val, rest: Vec<(Bin, Val)>) -> Val {
    let mut acc = first;
    let mut rest = rest.into_iter();
    while let Some((op, r)) = rest.next() {
        let both_constant = matches!((&acc, &r), (Val::Const(_), Val::Const(_)));
        if both_constant || rest.len() < NESTED {
            acc = binary(op, acc, r);
            continue;
        }
        let rest: Box<[(Bin, Val)]> = std::iter::once((op, r)).chain(rest).collect();
        let h = rest
            .iter()
            .map(|(_, r)| r.height())
            .fold(acc.height(), usize::max);
        return node(
            move |x| {
                rest.iter()
                    .fold(acc.eval(x), |acc, (op, r)| op.apply(acc, r.eval(x)))
            },
            h + 1,
        );
    }
    acc
}

// ---------------------------------------------------------------- Expr

/// A compiled expression of one variable `x`. Cheap to clone (the compiled
/// closures are shared), `Send + Sync`.
#[derive(Clone)]
pub struct Expr {
    source: String,
    root: Val,
}

impl fmt::Debug for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Expr")
            .field("source", &self.source)
            .field("constant", &self.as_constant())
            .field("height", &self.root.height())
            .finish()
    }
}

impl Expr {
    /// Parses and compiles `src`.
    pub fn parse(src: &str) -> Result<Expr, ParseError> {
        if src.len() > MAX_LEN {
            return err(
                0,
                format!(
                    "expression too long ({} bytes; the limit is {MAX_LEN})",
                    src.len()
                ),
            );
        }
        let mut p = Parser {
            lex: Lexer { src, pos: 0 },
            tok: Tok::End,
            tok_pos: 0,
            depth: 0,
        };
        p.advance()?;
        if p.tok == Tok::End {
            return err(p.tok_pos, "empty expression");
        }
        let root = p.compare()?;
        match p.tok {
            Tok::End => {}
            Tok::RParen => return err(p.tok_pos, "unmatched ')'"),
            t => {
                return err(
                    p.tok_pos,
                    format!(
                        "unexpected {} after a complete expression (missing operator?)",
                        t.describe()
                    ),
                );
            }
        }
        Ok(Expr {
            source: src.to_owned(),
            root,
        })
    }

    /// The value at `x`. Never panics, never allocates.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.root.eval(x)
    }

    /// The text this expression was parsed from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The constant value, if the expression does not depend on x.
    pub fn as_constant(&self) -> Option<f64> {
        match self.root {
            Val::Const(c) => Some(c),
            _ => None,
        }
    }
}

impl FromStr for Expr {
    type Err = ParseError;
    fn from_str(s: &str) -> Result<Expr, ParseError> {
        Expr::parse(s)
    }
}

// ---------------------------------------------------------------- lexer

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok<'a> {
    Num(f64),
    Name(&'a str),
    LParen,
    RParen,
    Comma,
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Cmp(Bin),
    End,
}

impl Tok<'_> {
    fn describe(self) -> String {
        match self {
            Tok::Num(v) => format!("number {v}"),
            Tok::Name(n) => format!("'{n}'"),
            Tok::LParen => "'('".into(),
            Tok::RParen => "')'".into(),
            Tok::Comma => "','".into(),
            Tok::Plus => "'+'".into(),
            Tok::Minus => "'-'".into(),
            Tok::Star => "'*'".into(),
            Tok::Slash => "'/'".into(),
            Tok::Caret => "'^'".into(),
            Tok::Cmp(b) => format!("'{}'", cmp_symbol(b)),
            Tok::End => "end of input".into(),
        }
    }
}

fn cmp_symbol(b: Bin) -> &'static str {
    match b {
        Bin::Lt => "<",
        Bin::Le => "<=",
        Bin::Gt => ">",
        Bin::Ge => ">=",
        Bin::Eq => "==",
        _ => "!=",
    }
}

struct Lexer<'a> {
    src: &'a str,
    /// Always on a char boundary: only ASCII bytes are ever stepped over.
    pos: usize,
}

impl<'a> Lexer<'a> {
    /// The next token and its byte offset.
    fn next(&mut self) -> Result<(Tok<'a>, usize), ParseError> {
        let bytes = self.src.as_bytes();
        while self.pos < bytes.len() && bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        let Some(&c) = bytes.get(start) else {
            return Ok((Tok::End, start));
        };
        let peek = |k: usize| bytes.get(start + k).copied();
        let (tok, len) = match c {
            b'(' => (Tok::LParen, 1),
            b')' => (Tok::RParen, 1),
            b',' => (Tok::Comma, 1),
            b'+' => (Tok::Plus, 1),
            b'-' => (Tok::Minus, 1),
            b'*' if peek(1) == Some(b'*') => {
                return err(start, "'**' is not an operator; write '^' for powers");
            }
            b'*' => (Tok::Star, 1),
            b'/' => (Tok::Slash, 1),
            b'^' => (Tok::Caret, 1),
            b'<' if peek(1) == Some(b'=') => (Tok::Cmp(Bin::Le), 2),
            b'<' => (Tok::Cmp(Bin::Lt), 1),
            b'>' if peek(1) == Some(b'=') => (Tok::Cmp(Bin::Ge), 2),
            b'>' => (Tok::Cmp(Bin::Gt), 1),
            b'=' if peek(1) == Some(b'=') => (Tok::Cmp(Bin::Eq), 2),
            b'=' => return err(start, "'=' is not an operator; write '==' to compare"),
            b'!' if peek(1) == Some(b'=') => (Tok::Cmp(Bin::Ne), 2),
            b'!' => return err(start, "'!' is not an operator; write '!=' to compare"),
            b'0'..=b'9' | b'.' => return self.number(start),
            b'a'..=b'z' | b'A'..=b'Z' | b'_' => {
                let mut end = start + 1;
                while end < bytes.len()
                    && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_')
                {
                    end += 1;
                }
                (Tok::Name(&self.src[start..end]), end - start)
            }
            _ => {
                // `start` is on a char boundary, so this finds the whole character.
                let ch = self.src[start..].chars().next().unwrap_or('\u{FFFD}');
                return err(start, format!("unexpected character {ch:?}"));
            }
        };
        self.pos = start + len;
        Ok((tok, start))
    }

    /// A number: the longest run of digits, '.', and exponent parts, which
    /// must then be a valid float literal.
    fn number(&mut self, start: usize) -> Result<(Tok<'a>, usize), ParseError> {
        let bytes = self.src.as_bytes();
        let mut end = start;
        while end < bytes.len() {
            match bytes[end] {
                b'0'..=b'9' | b'.' => end += 1,
                b'e' | b'E' => {
                    end += 1;
                    if matches!(bytes.get(end), Some(b'+' | b'-')) {
                        end += 1;
                    }
                }
                _ => break,
            }
        }
        // Letters glued to a number (`2x`, `1e5e`) make it malformed too.
        let mut bad_end = end;
        while bad_end < bytes.len()
            && (bytes[bad_end].is_ascii_alphanumeric() || bytes[bad_end] == b'_')
        {
            bad_end += 1;
        }
        let text = &self.src[start..end];
        let value: Option<f64> = if bad_end > end {
            None
        } else {
            text.parse().ok()
        };
        match value {
            Some(v) if v.is_finite() => {
                self.pos = end;
                Ok((Tok::Num(v), start))
            }
            Some(_) => err(start, format!("number '{text}' is too large")),
            None => {
                let shown = &self.src[start..bad_end];
                let hint = if bad_end > end && text.parse::<f64>().is_ok() {
                    " (write '*' between a number and a name)"
                } else {
                    ""
                };
                err(start, format!("malformed number '{shown}'{hint}"))
            }
        }
    }
}

// ---------------------------------------------------------------- parser

struct Parser<'a> {
    lex: Lexer<'a>,
    tok: Tok<'a>,
    tok_pos: usize,
    depth: usize,
}

impl<'a> Parser<'a> {
    fn advance(&mut self) -> Result<(), ParseError> {
        let (t, p) = self.lex.next()?;
        self.tok = t;
        self.tok_pos = p;
        Ok(())
    }

    fn compare(&mut self) -> Result<Val, ParseError> {
        let l = self.sum()?;
        if let Tok::Cmp(op) = self.tok {
            self.advance()?;
            let r = self.sum()?;
            if let Tok::Cmp(op2) = self.tok {
                return err(
                    self.tok_pos,
                    format!(
                        "comparisons cannot be chained ('{}' after '{}'); use parentheses",
                        cmp_symbol(op2),
                        cmp_symbol(op)
                    ),
                );
            }
            debug_assert!(op.is_comparison());
            return Ok(binary(op, l, r));
        }
        Ok(l)
    }

    fn sum(&mut self) -> Result<Val, ParseError> {
        let first = self.term()?;
        let mut rest = Vec::new();
        loop {
            let op = match self.tok {
                Tok::Plus => Bin::Add,
                Tok::Minus => Bin::Sub,
                _ => return Ok(chain(first, rest)),
            };
            self.advance()?;
            rest.push((op, self.term()?));
        }
    }

    fn term(&mut self) -> Result<Val, ParseError> {
        let first = self.unary_expr()?;
        let mut rest = Vec::new();
        loop {
            let op = match self.tok {
                Tok::Star => Bin::Mul,
                Tok::Slash => Bin::Div,
                _ => return Ok(chain(first, rest)),
            };
            self.advance()?;
            rest.push((op, self.unary_expr()?));
        }
    }

    /// Every recursion of the grammar passes through here, so the depth
    /// counted here bounds the parser's stack (and the tree's height).
    fn unary_expr(&mut self) -> Result<Val, ParseError> {
        if self.depth >= MAX_DEPTH {
            return err(
                self.tok_pos,
                format!("expression nested too deeply (the limit is {MAX_DEPTH} levels)"),
            );
        }
        self.depth += 1;
        let r = self.unary_inner();
        self.depth -= 1;
        r
    }

    fn unary_inner(&mut self) -> Result<Val, ParseError> {
        match self.tok {
            Tok::Minus => {
                self.advance()?;
                let v = self.unary_expr()?;
                Ok(unary(Un::Neg, v))
            }
            Tok::Plus => {
                self.advance()?;
                self.unary_expr()
            }
            _ => {
                let base = self.primary()?;
                if self.tok == Tok::Caret {
                    self.advance()?;
                    let e = self.unary_expr()?;
                    Ok(binary(Bin::Pow, base, e))
                } else {
                    Ok(base)
                }
            }
        }
    }

    fn primary(&mut self) -> Result<Val, ParseError> {
        let pos = self.tok_pos;
        match self.tok {
            Tok::Num(v) => {
                self.advance()?;
                Ok(Val::Const(v))
            }
            Tok::LParen => {
                self.advance()?;
                let v = self.compare()?;
                self.close(pos)?;
                Ok(v)
            }
            Tok::Name(name) => {
                self.advance()?;
                match name {
                    "x" => Ok(Val::X),
                    "pi" => Ok(Val::Const(std::f64::consts::PI)),
                    "e" => Ok(Val::Const(std::f64::consts::E)),
                    _ => self.call(name, pos),
                }
            }
            Tok::End => err(
                pos,
                "unexpected end of input (expected a number, 'x', a function or '(')",
            ),
            Tok::RParen => err(
                pos,
                "unexpected ')' (expected a number, 'x', a function or '(')",
            ),
            t => err(pos, format!("unexpected {}", t.describe())),
        }
    }

    /// Expects the ')' closing the '(' at `open`.
    fn close(&mut self, open: usize) -> Result<(), ParseError> {
        match self.tok {
            Tok::RParen => self.advance(),
            Tok::End => err(open, "unclosed '(' (missing ')')"),
            t => err(
                self.tok_pos,
                format!("expected ')' or an operator but found {}", t.describe()),
            ),
        }
    }

    fn call(&mut self, name: &str, pos: usize) -> Result<Val, ParseError> {
        enum Fun {
            Un(Un),
            Bin(Bin),
            If,
        }
        let (arity, fun) = match name {
            "exp" => (1, Fun::Un(Un::Exp)),
            "log" => (1, Fun::Un(Un::Log)),
            "sqrt" => (1, Fun::Un(Un::Sqrt)),
            "abs" => (1, Fun::Un(Un::Abs)),
            "sin" => (1, Fun::Un(Un::Sin)),
            "cos" => (1, Fun::Un(Un::Cos)),
            "min" => (2, Fun::Bin(Bin::Min)),
            "max" => (2, Fun::Bin(Bin::Max)),
            "if" => (3, Fun::If),
            _ => {
                let hint = if KNOWN.split(", ").any(|k| k.eq_ignore_ascii_case(name)) {
                    format!(
                        " (names are case-sensitive: did you mean '{}'?)",
                        name.to_ascii_lowercase()
                    )
                } else {
                    String::new()
                };
                return err(
                    pos,
                    format!("unknown name '{name}'{hint}; known names are: {KNOWN}"),
                );
            }
        };
        let open = self.tok_pos;
        if self.tok != Tok::LParen {
            return err(
                pos,
                format!("function '{name}' must be called with parentheses: {name}(...)"),
            );
        }
        self.advance()?;
        let mut args: Vec<Val> = Vec::with_capacity(arity);
        if self.tok != Tok::RParen {
            loop {
                args.push(self.compare()?);
                if self.tok != Tok::Comma {
                    break;
                }
                self.advance()?;
            }
        }
        self.close(open)?;
        if args.len() != arity {
            let plural = if arity == 1 { "" } else { "s" };
            return err(
                pos,
                format!(
                    "function '{name}' takes {arity} argument{plural} but was given {}",
                    args.len()
                ),
            );
        }
        let mut args = args.into_iter();
        let mut arg = || {
            args.next()
                .map_or_else(|| err(pos, "internal error: bad arity"), Ok)
        };
        Ok(match fun {
            Fun::Un(f) => unary(f, arg()?),
            Fun::Bin(op) => {
                let a = arg()?;
                binary(op, a, arg()?)
            }
            Fun::If => {
                let (c, a) = (arg()?, arg()?);
                select(c, a, arg()?)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Generator, RngExt, stream, uniform};
    use std::f64::consts::{E, PI};

    fn ev(s: &str, x: f64) -> f64 {
        Expr::parse(s)
            .unwrap_or_else(|e| panic!("{s:?}: {e}"))
            .eval(x)
    }

    fn perr(s: &str) -> ParseError {
        match Expr::parse(s) {
            Ok(e) => panic!("{s:?} parsed: {e:?}"),
            Err(e) => e,
        }
    }

    fn height(s: &str) -> usize {
        Expr::parse(s).unwrap().root.height()
    }

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn precedence_and_associativity() {
        let cases: &[(&str, f64, f64)] = &[
            ("1+2*3", 0.0, 7.0),
            ("(1+2)*3", 0.0, 9.0),
            ("10-4-3", 0.0, 3.0),
            ("2*3/4", 0.0, 1.5),
            ("8/4/2", 0.0, 1.0),
            ("2^3^2", 0.0, 512.0),
            ("(2^3)^2", 0.0, 64.0),
            ("-x^2", 3.0, -9.0),
            ("(-x)^2", 3.0, 9.0),
            ("2^-1", 0.0, 0.5),
            ("2^-x^2", 1.0, 0.5),
            ("-2^2", 0.0, -4.0),
            ("--x", 2.0, 2.0),
            ("+-+x", 2.0, -2.0),
            ("x--x", 2.0, 4.0),
            ("2*-x", 2.0, -4.0),
            ("-x*3", 2.0, -6.0),
            ("1 - x^2 * 3", 2.0, -11.0),
            ("1 + 2 < 4", 0.0, 1.0),
            ("1 < 2 + 3", 0.0, 1.0),
            ("(1 < 2) < 1", 0.0, 0.0),
            ("x^2^0.5", 3.0, 3.0f64.powf(2.0f64.sqrt())),
            ("2^x^2", 2.0, 16.0),
            ("  ( x - .5 ) ^ 2 ", 1.0, 0.25),
            ("\tx\n*\r2", 1.5, 3.0),
            ("1e-6*1E+6", 0.0, 1.0),
            ("2.", 0.0, 2.0),
            ("1e300*1e300", 0.0, f64::INFINITY),
            ("pi", 0.0, PI),
            ("e", 0.0, E),
            ("e^x", 2.0, 2.0f64.exp()),
            ("x^0", f64::NAN, 1.0),
            ("x^1", 7.0, 7.0),
            ("x^3", 1.1, 1.1 * (1.1 * 1.1)),
            ("x^-2", 2.0, 0.25),
            ("x^0.5", 4.0, 2.0),
            ("x^x", 2.0, 4.0),
            ("(-8)^(1/3)", 0.0, f64::NAN),
        ];
        for &(s, x, want) in cases {
            let got = ev(s, x);
            assert!(
                same(got, want) || (got - want).abs() <= 1e-15 * want.abs(),
                "{s} at {x}: {got} != {want}"
            );
        }
    }

    #[test]
    fn functions() {
        let x = 0.7;
        assert_eq!(ev("exp(x)", x), x.exp());
        assert_eq!(ev("log(x)", x), x.ln());
        assert_eq!(ev("sqrt(x)", x), x.sqrt());
        assert_eq!(ev("abs(x)", -x), x);
        assert_eq!(ev("sin(x)", x), x.sin());
        assert_eq!(ev("cos(x)", x), x.cos());
        assert_eq!(ev("min(x, 0.5)", x), 0.5);
        assert_eq!(ev("min(0.5, x)", x), 0.5);
        assert_eq!(ev("max(x, 0.5)", x), x);
        assert_eq!(ev("max(0, sin(2*pi*x))", 0.25), 1.0);
        assert_eq!(ev("max(0, sin(2*pi*x))", 0.75), 0.0);
        assert_eq!(ev("max(x, x*x)", 2.0), 4.0);
        assert_eq!(ev("min(x, x*x)", 2.0), 2.0);
        assert_eq!(ev("max(0, log(x))", -1.0), 0.0); // f64::max ignores NaN
        assert!(ev("log(-1)", 0.0).is_nan());
        assert!(ev("log(x)", -1.0).is_nan());
        assert_eq!(ev("1/0", 0.0), f64::INFINITY);
        assert_eq!(ev("1/x", 0.0), f64::INFINITY);
        assert_eq!(ev("-1/x", 0.0), f64::NEG_INFINITY);
        assert!(ev("0/x", 0.0).is_nan());
        assert_eq!(ev("log(0)", 0.0), f64::NEG_INFINITY);
        assert_eq!(ev("exp(-((x-0.3)/1e-6)^2/2)", 0.3), 1.0);
        assert_eq!(ev("exp(-((x-0.3)/1e-6)^2/2)", 0.5), 0.0);
        assert_eq!(ev("1e-300*(x-.5)^2", 0.0), 1e-300 * 0.25);
    }

    #[test]
    fn comparisons_and_if() {
        for (s, x, want) in [
            ("x < 1", 0.5, 1.0),
            ("x < 1", 1.0, 0.0),
            ("x <= 1", 1.0, 1.0),
            ("x > 1", 1.0, 0.0),
            ("x >= 1", 1.0, 1.0),
            ("x == 1", 1.0, 1.0),
            ("x != 1", 1.0, 0.0),
            ("1 < x", 2.0, 1.0),
            ("1 >= x", 2.0, 0.0),
            ("x < x+1", 2.0, 1.0),
            ("x != x", f64::NAN, 1.0),
            ("x == x", f64::NAN, 0.0),
            ("x < 1", f64::NAN, 0.0),
            ("if(abs(x-0.5)<0.1, 0, (x-.5)^2)", 0.55, 0.0),
            ("if(abs(x-0.5)<0.1, 0, (x-.5)^2)", 0.0, 0.25),
            ("if(x, 1, 2)", 0.0, 2.0),
            ("if(x, 1, 2)", -3.0, 1.0),
            ("if(x, 1, 2)", f64::NAN, 1.0),
            ("if(1, x, log(-1))", 3.0, 3.0),
            ("if(0, log(-1), x)", 3.0, 3.0),
            ("if(x > 0, if(x > 1, 2, 1), if(x < -1, -2, -1))", 0.5, 1.0),
            ("if(x > 0, if(x > 1, 2, 1), if(x < -1, -2, -1))", 1.5, 2.0),
            ("if(x > 0, if(x > 1, 2, 1), if(x < -1, -2, -1))", -0.5, -1.0),
            ("if(x > 0, if(x > 1, 2, 1), if(x < -1, -2, -1))", -1.5, -2.0),
            ("1 + if(x<0, x, 2*x) * 3", 1.0, 7.0),
            ("if(x<0, 1, 2) + if(x<0, 10, 20)", -1.0, 11.0),
            ("if(x<0, 1, 2) + 3", 1.0, 5.0),
        ] {
            assert!(same(ev(s, x), want), "{s} at {x}: {} != {want}", ev(s, x));
        }
    }

    #[test]
    fn constant_folding() {
        let e = Expr::parse("2*pi*3 + 1").unwrap();
        assert_eq!(e.as_constant(), Some(2.0 * PI * 3.0 + 1.0));
        assert_eq!(
            Expr::parse("if(1 < 2, 5, x)").unwrap().as_constant(),
            Some(5.0)
        );
        assert_eq!(
            Expr::parse("if(0, x, -(2^3))").unwrap().as_constant(),
            Some(-8.0)
        );
        assert_eq!(Expr::parse("x^0").unwrap().as_constant(), None);
        assert_eq!(
            Expr::parse("max(1, 2) - min(3, 4)").unwrap().as_constant(),
            Some(-1.0)
        );
        assert!(
            Expr::parse("log(-1)")
                .unwrap()
                .as_constant()
                .unwrap()
                .is_nan()
        );
        // What is folded leaves fewer closures: (x-0.5)^2 is x-0.5, then a square.
        for (s, want) in [
            ("(x-0.5)^2", 2),
            ("x*(1+1)", 1),
            ("(1+1)/x", 1),
            ("2*pi*x", 1),
            ("x^1", 0),
            ("-(x^1)^1", 1),
            ("e^(-x)", 2),
            ("if(1, x, x*x)", 0),
            ("if(0, x, x*x)", 1),
            ("if(x, 1, 2)", 1),
            ("x+x+x", 2),
            ("1+2+x", 1),
            ("x+1+2", 2),
            ("x*x*x*x*x", 4),
            ("x*x*x*x*x*x", 1),
            ("2*3*x*x*x*x*x", 1),
            ("1-2+x-x+x-x", 4),
        ] {
            assert_eq!(height(s), want, "{s}");
        }
        assert!(matches!(Expr::parse("if(1, x, x*x)").unwrap().root, Val::X));
        assert_eq!(ev("e^(-x)", 0.5), (-0.5f64).exp());
        assert_eq!(ev("e^x", 2.0), E * E);
        // The exact rewrites are exact.
        for (s, x, want) in [
            ("x/4", 3.0, 0.75),
            ("x/0.5", 3.0, 6.0),
            ("x/2", 5e-324, 0.0),
            ("x/2", 1.5e-323, 1e-323),
            ("x/8", f64::MAX, f64::MAX / 8.0),
            ("x/2^-1022", 1.0, 2f64.powi(1022)),
            ("x^2", -3.0, 9.0),
            ("x^1", -0.0, -0.0),
            ("x^0", f64::INFINITY, 1.0),
        ] {
            assert!(same(ev(s, x), want), "{s} at {x}: {}", ev(s, x));
        }
        // Folding agrees with run-time evaluation.
        for (c, v, x) in [
            ("2^10", "x^10", 2.0),
            ("3^0.5", "x^0.5", 3.0),
            ("e^2", "e^x", 2.0),
            ("e^0.7", "e^x", 0.7),
            ("(-2)^3", "x^3", -2.0),
            ("1.1^-7", "x^-7", 1.1),
            ("2^x", "x^x", 2.0),
        ] {
            let (folded, run) = (ev(c, x), ev(v, x));
            assert!(same(folded, run), "{c}={folded} vs {v}={run}");
        }
        // Constant folding across the whole expression equals evaluation with x bound.
        for s in [
            "sin(1)*exp(2)/3-4^0.3",
            "if(2>1, max(1e-300, 0), -1)",
            "sqrt(2)^2 == 2",
        ] {
            let folded = Expr::parse(s).unwrap();
            let with_x = Expr::parse(&format!("({s}) + 0*x")).unwrap();
            assert!(folded.as_constant().is_some(), "{s}");
            assert!(same(folded.eval(0.0), with_x.eval(0.0) - 0.0), "{s}");
        }
    }

    #[test]
    fn errors_have_positions() {
        let cases: &[(&str, usize, &str)] = &[
            ("", 0, "empty"),
            ("   ", 3, "empty"),
            ("foo(x)", 0, "unknown name 'foo'"),
            ("2*y", 2, "unknown name 'y'"),
            ("X", 0, "did you mean 'x'"),
            ("min(x)", 0, "'min' takes 2 arguments but was given 1"),
            ("1+sin(x, 2)", 2, "'sin' takes 1 argument but was given 2"),
            ("if(x, 1)", 0, "'if' takes 3 arguments but was given 2"),
            ("exp()", 0, "'exp' takes 1 argument but was given 0"),
            ("sin x", 0, "parentheses"),
            ("(x+1", 0, "unclosed '('"),
            ("2*(x+(1)", 2, "unclosed '('"),
            ("x+1)", 3, "unmatched ')'"),
            ("(x))", 3, "unmatched ')'"),
            ("x 1", 2, "after a complete expression"),
            ("2x", 0, "malformed number '2x'"),
            ("1e", 0, "malformed number"),
            ("1.2.3", 0, "malformed number '1.2.3'"),
            ("x+1e-", 2, "malformed number"),
            ("1e999", 0, "too large"),
            ("x+", 2, "unexpected end of input"),
            ("x*)", 2, "unexpected ')'"),
            ("x+*2", 2, "unexpected '*'"),
            ("x**2", 1, "'**'"),
            ("x = 1", 2, "'=='"),
            ("!x", 0, "'!='"),
            ("1 < x < 2", 6, "chained"),
            ("x # 2", 2, "unexpected character '#'"),
            ("x + π", 4, "unexpected character 'π'"),
            ("(x,1)", 2, "expected ')'"),
            ("min(1,)", 6, "unexpected ')'"),
        ];
        for &(s, pos, needle) in cases {
            let e = perr(s);
            assert_eq!(e.position, pos, "{s:?}: {e}");
            assert!(e.message.contains(needle), "{s:?}: {e}");
            assert!(!e.to_string().contains('\n'));
        }
        let e = perr("foo");
        assert!(
            e.message
                .contains("exp, log, sqrt, abs, sin, cos, min, max, if"),
            "{e}"
        );
        assert_eq!(
            perr("x +)").to_string(),
            "unexpected ')' (expected a number, 'x', a function or '(') at column 4"
        );
        assert!("(x".parse::<Expr>().is_err());
        assert_eq!("x*2".parse::<Expr>().unwrap().eval(2.0), 4.0);
    }

    #[test]
    fn limits() {
        let long = "x+".repeat(MAX_LEN / 2) + "x";
        assert!(perr(&long).message.contains("too long"));
        // The longest sums and products are one node each.
        let ok = "x+".repeat(MAX_LEN / 2 - 1) + "x";
        assert_eq!(ev(&ok, 1.0), (MAX_LEN / 2) as f64);
        assert_eq!(height(&ok), 1);
        let ok = "x*".repeat(MAX_LEN / 2 - 1) + "x";
        assert_eq!(ev(&ok, -1.0), 1.0);
        assert_eq!(height(&ok), 1);
        let e = Expr::parse("if(abs(x-0.5)<0.1, 0, (x-.5)^2)").unwrap();
        let _ = format!("{e:?}");
        let shared = e.clone();
        assert_eq!(
            std::thread::spawn(move || shared.eval(0.0)).join().unwrap(),
            0.25
        );
        let deep = "(".repeat(5000) + "x" + &")".repeat(4999);
        assert!(perr(&deep).message.contains("nested too deeply"));
        for deep in [
            "-".repeat(9000) + "x",
            "x^".repeat(4000) + "x",
            "sin(".repeat(2000) + "x",
        ] {
            assert!(perr(&deep).message.contains("nested too deeply"));
        }
        let fits = "(".repeat(MAX_DEPTH - 1) + "x" + &")".repeat(MAX_DEPTH - 1);
        assert_eq!(ev(&fits, 2.0), 2.0);
        let pows = "x^".repeat(MAX_DEPTH - 1) + "x";
        assert_eq!(ev(&pows, 1.0), 1.0);
        // The tallest trees: per level of nesting, 3 + 2*NESTED nodes (^, sin,
        // >, NESTED nested sums, NESTED nested products).
        let k = MAX_DEPTH - 1;
        let per_level = 3 + 2 * NESTED;
        let level = format!("sin({}{}>x)^3", "*x".repeat(NESTED), "+x".repeat(NESTED));
        let (open, close) = level.split_at(4);
        let tallest = open.repeat(k) + "x" + &close.repeat(k);
        assert!(height(&tallest) > per_level * (k - 1));
        let mut s = String::from("x");
        for _ in 0..150 {
            s = format!("x+x*({s})");
        }
        for (s, want) in [
            (tallest, powi(1f64.sin(), 3)),
            (s, 151.0),
            ("if(x<x+x*".repeat(k) + "x" + &",2,x)^3".repeat(k), 8.0),
        ] {
            let e = Expr::parse(&s).unwrap();
            let h = e.root.height();
            assert!(h <= per_level * MAX_DEPTH, "{h}");
            // Evaluating and dropping them takes little stack: about 100 KiB
            // in a release build, 500 KiB in a debug one (threads get 2 MiB).
            let v = std::thread::Builder::new()
                .stack_size(1 << 20)
                .spawn(move || e.eval(1.0))
                .unwrap()
                .join()
                .unwrap();
            assert_eq!(v, want, "height {h}");
        }
    }

    // ------------------------------------------------------------ fuzzing

    /// A test-side expression tree with a printer and a reference evaluator.
    #[derive(Debug)]
    enum T {
        Num(f64),
        X,
        Pi,
        E,
        Neg(Box<T>),
        Plus(Box<T>),
        Bin(Bin, Box<T>, Box<T>),
        Call(&'static str, Vec<T>),
    }

    fn has_x(t: &T) -> bool {
        match t {
            T::X => true,
            T::Num(_) | T::Pi | T::E => false,
            T::Neg(a) | T::Plus(a) => has_x(a),
            T::Bin(_, a, b) => has_x(a) || has_x(b),
            T::Call(_, args) => args.iter().any(has_x),
        }
    }

    fn reference(t: &T, x: f64) -> f64 {
        match t {
            T::Num(v) => *v,
            T::X => x,
            T::Pi => PI,
            T::E => E,
            T::Neg(a) => -reference(a, x),
            T::Plus(a) => reference(a, x),
            T::Bin(op, a, b) => op.apply(reference(a, x), reference(b, x)),
            T::Call(name, args) => {
                let v: Vec<f64> = args.iter().map(|a| reference(a, x)).collect();
                match *name {
                    "exp" => v[0].exp(),
                    "log" => v[0].ln(),
                    "sqrt" => v[0].sqrt(),
                    "abs" => v[0].abs(),
                    "sin" => v[0].sin(),
                    "cos" => v[0].cos(),
                    "min" => v[0].min(v[1]),
                    "max" => v[0].max(v[1]),
                    "if" => {
                        if v[0] != 0.0 {
                            v[1]
                        } else {
                            v[2]
                        }
                    }
                    _ => unreachable!(),
                }
            }
        }
    }

    fn pick<'a, U>(rng: &mut Generator, xs: &'a [U]) -> &'a U {
        &xs[rng.random_range(0..xs.len())]
    }

    fn gen_tree(rng: &mut Generator, depth: u32) -> T {
        let leaf = depth == 0 || rng.random_range(0..4) == 0;
        if leaf {
            return match rng.random_range(0..8) {
                0..=2 => T::X,
                3 => T::Pi,
                4 => T::E,
                5 => T::Num(rng.random_range(0..20) as f64),
                6 => T::Num((uniform(rng) * 10.0 * 1e3).round() / 1e3),
                _ => T::Num(10f64.powi(rng.random_range(-300..300)) * (1.0 + uniform(rng))),
            };
        }
        let d = depth - 1;
        match rng.random_range(0..10) {
            0 => T::Neg(Box::new(gen_tree(rng, d))),
            1 => T::Plus(Box::new(gen_tree(rng, d))),
            2..=6 => {
                use Bin::*;
                let op = *pick(rng, &[Add, Sub, Mul, Div, Pow, Pow, Lt, Le, Gt, Ge, Eq, Ne]);
                // Exponents are often small integers, to exercise powi.
                let r = if op == Pow && rng.random_range(0..2) == 0 {
                    T::Num(rng.random_range(-3..20) as f64)
                } else {
                    gen_tree(rng, d)
                };
                T::Bin(op, Box::new(gen_tree(rng, d)), Box::new(r))
            }
            _ => {
                let (name, n) = *pick(
                    rng,
                    &[
                        ("exp", 1),
                        ("log", 1),
                        ("sqrt", 1),
                        ("abs", 1),
                        ("sin", 1),
                        ("cos", 1),
                        ("min", 2),
                        ("max", 2),
                        ("if", 3),
                    ],
                );
                T::Call(name, (0..n).map(|_| gen_tree(rng, d)).collect())
            }
        }
    }

    /// Precedence level of the printed form (higher binds tighter).
    fn level(t: &T) -> u8 {
        match t {
            T::Bin(op, ..) if op.is_comparison() => 1,
            T::Bin(Bin::Add | Bin::Sub, ..) => 2,
            T::Bin(Bin::Mul | Bin::Div, ..) => 3,
            T::Neg(_) | T::Plus(_) => 4,
            T::Bin(Bin::Pow, ..) => 5,
            _ => 6,
        }
    }

    fn ws(rng: &mut Generator, out: &mut String) {
        if rng.random_range(0..4) == 0 {
            out.push(*pick(rng, &[' ', ' ', '\t', '\n']));
        }
    }

    /// Prints `t` needing at least precedence `min`, with minimal parentheses
    /// (or, with `extra`, some redundant ones) and random whitespace.
    fn print(t: &T, min: u8, extra: bool, rng: &mut Generator, out: &mut String) {
        let paren = level(t) < min || (extra && rng.random_range(0..5) == 0);
        if paren {
            out.push('(');
            ws(rng, out);
        }
        match t {
            T::Num(v) => {
                let plain = (1e-6..1e6).contains(v) || *v == 0.0;
                let s = if !plain || rng.random_range(0..2) == 0 {
                    format!("{v:e}")
                } else {
                    format!("{v}")
                };
                out.push_str(&s)
            }
            T::X => out.push('x'),
            T::Pi => out.push_str("pi"),
            T::E => out.push('e'),
            T::Neg(a) | T::Plus(a) => {
                out.push(if matches!(t, T::Neg(_)) { '-' } else { '+' });
                ws(rng, out);
                print(a, 4, extra, rng, out);
            }
            T::Bin(op, a, b) => {
                let (lmin, rmin, sym) = match op {
                    Bin::Add => (2, 3, "+"),
                    Bin::Sub => (2, 3, "-"),
                    Bin::Mul => (3, 4, "*"),
                    Bin::Div => (3, 4, "/"),
                    Bin::Pow => (6, 4, "^"),
                    c => (2, 2, cmp_symbol(*c)),
                };
                print(a, lmin, extra, rng, out);
                ws(rng, out);
                out.push_str(sym);
                ws(rng, out);
                print(b, rmin, extra, rng, out);
            }
            T::Call(name, args) => {
                out.push_str(name);
                ws(rng, out);
                out.push('(');
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    ws(rng, out);
                    print(a, 1, extra, rng, out);
                    ws(rng, out);
                }
                out.push(')');
            }
        }
        if paren {
            ws(rng, out);
            out.push(')');
        }
    }

    const XS: [f64; 7] = [0.0, 0.3, 0.5, 1.0, -2.5, 1e-7, 1e300];

    /// Parses must not panic; successful ones must evaluate and round-trip.
    fn check_any(s: &str) -> bool {
        match Expr::parse(s) {
            Ok(e) => {
                assert!(e.root.height() <= (3 + 2 * NESTED) * MAX_DEPTH, "{s:?}");
                let again = Expr::parse(e.source()).expect("source round trip");
                for x in XS {
                    let v = e.eval(x);
                    assert!(same(v, again.eval(x)), "{s:?}");
                }
                true
            }
            Err(e) => {
                assert!(e.position <= s.len(), "{s:?}: {e:?}");
                let _ = e.to_string();
                false
            }
        }
    }

    #[test]
    fn fuzz() {
        const N: u64 = 80_000;
        let mut rng = stream(0x5eed_e4e5, 0);
        let mut counts = [0usize; 4];
        let mut oks = [0usize; 4];

        // 1. Random strings over the grammar's alphabet, with some arbitrary characters.
        let alphabet: Vec<char> = "0123456789.eE+-*/^()<>=!, xpiabsqrtlogmnfc_\t"
            .chars()
            .collect();
        for _ in 0..N {
            let len = rng.random_range(0..24);
            let mut s = String::new();
            for _ in 0..len {
                match rng.random_range(0..20) {
                    0 => {
                        s.push(char::from_u32(rng.random_range(0..0x11_0000)).unwrap_or('\u{FFFD}'))
                    }
                    1 => s.push(char::from(rng.random_range(0u8..128))),
                    _ => s.push(*pick(&mut rng, &alphabet)),
                }
            }
            counts[0] += 1;
            oks[0] += check_any(&s) as usize;
        }
        // Raw random bytes (lossily made UTF-8).
        for _ in 0..N / 7 {
            let bytes: Vec<u8> = (0..rng.random_range(0..16)).map(|_| rng.random()).collect();
            let s = String::from_utf8_lossy(&bytes);
            counts[1] += 1;
            oks[1] += check_any(&s) as usize;
        }

        // 2. Random token sequences.
        let tokens = [
            "x", "x", "pi", "e", "1", ".5", "2", "1e-6", "1E+3", "0", "+", "-", "*", "/", "^", "(",
            "(", ")", ")", ",", "<", "<=", ">", ">=", "==", "!=", "exp(", "log(", "sqrt(", "abs(",
            "sin(", "cos(", "min(", "max(", "if(", "foo", " ",
        ];
        for _ in 0..N {
            let len = rng.random_range(1..16);
            let mut s = String::new();
            for _ in 0..len {
                let t: &str = pick::<&str>(&mut rng, &tokens);
                s.push_str(t);
                ws(&mut rng, &mut s);
            }
            counts[2] += 1;
            oks[2] += check_any(&s) as usize;
        }

        // 3. Random valid expressions: they parse, and evaluate exactly like the
        // tree. One in four is a long sum or product (see `chain`).
        for i in 0..N / 2 {
            let depth = rng.random_range(0..7);
            let mut t = gen_tree(&mut rng, depth);
            if i % 4 == 0 {
                use Bin::*;
                let ops = *pick(&mut rng, &[[Add, Sub], [Mul, Div]]);
                for _ in 0..rng.random_range(1..3 * NESTED) {
                    let depth = rng.random_range(0..3);
                    let r = gen_tree(&mut rng, depth);
                    t = T::Bin(*pick(&mut rng, &ops), Box::new(t), Box::new(r));
                }
            }
            let mut s = String::new();
            print(&t, 1, i % 2 == 1, &mut rng, &mut s);
            if s.len() > MAX_LEN {
                continue;
            }
            let e = Expr::parse(&s).unwrap_or_else(|err| panic!("{s:?} from {t:?}: {err}"));
            if !has_x(&t) {
                assert!(e.as_constant().is_some(), "{s:?} not folded");
            }
            for x in XS {
                let (got, want) = (e.eval(x), reference(&t, x));
                assert!(same(got, want), "{s:?} at {x}: {got} != {want}");
            }
            counts[3] += 1;
            oks[3] += 1;
        }
        let total: usize = counts.iter().sum();
        assert!(total >= 200_000, "{total}");
        // The generators do reach both outcomes.
        assert!(oks[0] > 100 && oks[2] > 1000, "{oks:?} of {counts:?}");
        assert!(oks[0] < counts[0] && oks[2] < counts[2]);
    }
}
