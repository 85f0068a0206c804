//! Stub until the expr branch lands.
#[derive(Debug, Clone)]
pub struct Expr;
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError {
    pub message: String,
    pub position: usize,
}
impl std::fmt::Display for ParseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}
impl Expr {
    pub fn parse(_s: &str) -> Result<Expr, ParseError> {
        Ok(Expr)
    }
    pub fn eval(&self, x: f64) -> f64 {
        (x - 0.5) * (x - 0.5)
    }
}
