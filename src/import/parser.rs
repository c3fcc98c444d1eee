//! AUTOLEV statements and expressions from tokens.
//!
//! A statement is an assignment (`P_O_P> = L*A1>`, `Q1' = U1`,
//! `DEPENDENT[1] = F_V`) or a command word and the tokens after it; each
//! command reads its own arguments with a [`Cursor`], since their shapes
//! differ (`MASS A=MA`, `SIMPROT(N, A, 3, Q)`, `INPUT Q = 90 DEG`).

use super::Located;
use super::lexer::{Pos, Tok, Token};

/// Deeper nesting than this is refused, so that garbage cannot overflow
/// the stack (the `.kane` language allows 256 levels).
const MAX_DEPTH: usize = 256;

/// An AUTOLEV expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// A number as written.
    Num(String, Pos),
    /// A name, with the number of `'` after it (`Q1''` has 2).
    Name(String, usize, Pos),
    /// A vector name: `N1>`, `0>`, `P_O_P>`.
    Vector(String, Pos),
    /// A function call: `SIN(Q)`, `DOT(A>, B>)`.
    Call(String, Vec<Expr>, Pos),
    /// An indexed name: `DEPENDENT[1]`.
    Index(String, Vec<Expr>, Pos),
    /// Unary minus.
    Neg(Box<Expr>),
    /// `+ - * / ^`.
    Bin(char, Box<Expr>, Box<Expr>),
    /// `[a, b; c, d]`, rows split by `;`.
    Matrix(Vec<Vec<Expr>>, Pos),
}

impl Expr {
    /// Where the expression starts.
    pub fn pos(&self) -> Pos {
        match self {
            Expr::Num(_, p)
            | Expr::Name(_, _, p)
            | Expr::Vector(_, p)
            | Expr::Call(_, _, p)
            | Expr::Index(_, _, p)
            | Expr::Matrix(_, p) => *p,
            Expr::Neg(e) | Expr::Bin(_, e, _) => e.pos(),
        }
    }
}

/// The left side of an assignment.
#[derive(Clone, Debug)]
pub struct Lhs {
    /// The name, as written.
    pub name: String,
    /// Written with `>`.
    pub vector: bool,
    /// `[...]` after the name.
    pub index: Vec<Expr>,
    /// `'` after the name.
    pub primes: usize,
    /// Where it starts.
    pub pos: Pos,
}

/// One name of a declaration list.
#[derive(Clone, Debug)]
pub struct Decl {
    /// The name, a range expanded (`Q{2}` gives `Q1` and `Q2`).
    pub name: String,
    /// The `'` after it: the highest derivative AUTOLEV is to know.
    pub primes: usize,
    /// Where it is written.
    pub pos: Pos,
    /// `= value`, as `CONSTANTS G = 9.81` allows.
    pub value: Option<Expr>,
}

/// What a statement is.
#[derive(Clone, Debug)]
pub enum Kind {
    /// `LHS = RHS`.
    Assign(Lhs, Expr),
    /// A command word (in upper case) and the tokens after it (a `'`
    /// after the word among them).
    Command(String, Vec<Token>),
    /// A line holding only a comment.
    Comment(String),
    /// An empty line.
    Blank,
}

/// One statement with where it is.
#[derive(Clone, Debug)]
pub struct Stmt {
    /// What it is.
    pub kind: Kind,
    /// Where it starts.
    pub pos: Pos,
    /// Its source text, for comments that quote it.
    pub text: String,
    /// A comment after it on its line.
    pub comment: Option<String>,
}

/// The command words: a statement that starts with one (and is not an
/// assignment to a name that happens to be spelt so, as `FORCE = ...`)
/// is that command.
pub const COMMANDS: &[&str] = &[
    "NEWTONIAN",
    "FRAMES",
    "FRAME",
    "BODIES",
    "BODY",
    "PARTICLES",
    "PARTICLE",
    "POINTS",
    "POINT",
    "VARIABLES",
    "VARIABLE",
    "MOTIONVARIABLES",
    "MOTIONVARIABLE",
    "CONSTANTS",
    "CONSTANT",
    "SPECIFIED",
    "IMAGINARY",
    "MASS",
    "INERTIA",
    "SIMPROT",
    "DIRCOS",
    "GRAVITY",
    "FORCE",
    "TORQUE",
    "CONSTRAIN",
    "KANE",
    "INPUT",
    "INPUTS",
    "OUTPUT",
    "OUTPUTS",
    "CODE",
    "V2PTS",
    "A2PTS",
    "V1PT",
    "A1PT",
    "UNITS",
    "AUTOZ",
    "AUTORHS",
    "AUTOEPS",
    "EXPAND",
    "FACTOR",
    "SOLVE",
    "ARRANGE",
    "EXPLICIT",
    "RHS",
    "EVALUATE",
    "REPLACE",
    "TAYLOR",
    "COEF",
    "EXCLUDE",
    "INCLUDE",
    "ZEE_NOT",
    "SIMPLIFY",
    "PAUSE",
    "SAVE",
    "LOAD",
    "RUN",
    "DISPLAY",
    "PRINT",
    "CHECK",
    "ENCODE",
    "FRSTAR",
    "FR",
    "AUXILIARY",
    "PROBLEMS",
];

/// Splits the tokens into statements and parses each; the first statement
/// that does not parse is the error.
pub fn statements(text: &str, tokens: &[Token]) -> Result<Vec<Stmt>, Located> {
    let mut out = Vec::new();
    let mut i = 0;
    let mut line_had_statement = false;
    while i < tokens.len() {
        match &tokens[i].tok {
            Tok::Newline => {
                if !line_had_statement {
                    out.push(Stmt {
                        kind: Kind::Blank,
                        pos: tokens[i].pos,
                        text: String::new(),
                        comment: None,
                    });
                }
                line_had_statement = false;
                i += 1;
            }
            Tok::End => i += 1,
            Tok::Comment(c) => {
                out.push(Stmt {
                    kind: Kind::Comment(c.clone()),
                    pos: tokens[i].pos,
                    text: String::new(),
                    comment: None,
                });
                line_had_statement = true;
                i += 1;
            }
            _ => {
                // A statement runs to `;` outside brackets (inside `[ ]` it
                // separates a matrix's rows), a comment or the line's end.
                let start = i;
                let mut depth = 0usize;
                while i < tokens.len() {
                    match tokens[i].tok {
                        Tok::Newline | Tok::Comment(_) => break,
                        Tok::End if depth == 0 => break,
                        Tok::Sym('(' | '[' | '{') => depth += 1,
                        Tok::Sym(')' | ']' | '}') => depth = depth.saturating_sub(1),
                        _ => {}
                    }
                    i += 1;
                }
                let body = &tokens[start..i];
                let mut comment = None;
                if let Some(Token {
                    tok: Tok::Comment(c), ..
                }) = tokens.get(i)
                {
                    comment = Some(c.clone());
                    i += 1;
                }
                let raw = text[body[0].start..body[body.len() - 1].end].to_owned();
                out.push(Stmt {
                    kind: statement(body)?,
                    pos: body[0].pos,
                    text: raw,
                    comment,
                });
                line_had_statement = true;
            }
        }
    }
    Ok(out)
}

fn statement(body: &[Token]) -> Result<Kind, Located> {
    if let Tok::Name(word) = &body[0].tok {
        let upper = word.to_ascii_uppercase();
        let second = body.get(1).map(|t| &t.tok);
        let assigns = matches!(second, Some(Tok::Sym('=' | '[' | '\'')));
        if COMMANDS.contains(&upper.as_str()) && !assigns {
            return Ok(Kind::Command(upper, body[1..].to_vec()));
        }
    }
    let Some(eq) = top_level_equals(body) else {
        return match &body[0].tok {
            Tok::Name(w) => Ok(Kind::Command(w.to_ascii_uppercase(), body[1..].to_vec())),
            _ => Err(Located::syntax(
                body[0].pos,
                "expected a command or an assignment `NAME = ...`",
            )),
        };
    };
    let mut c = Cursor::new(&body[..eq], body[eq].pos);
    let lhs = c.lhs()?;
    c.finish()?;
    let mut c = Cursor::new(&body[eq + 1..], end_pos(body));
    let rhs = c.expr()?;
    c.finish()?;
    Ok(Kind::Assign(lhs, rhs))
}

fn end_pos(body: &[Token]) -> Pos {
    let last = &body[body.len() - 1];
    Pos {
        line: last.pos.line,
        col: last.pos.col + (last.end - last.start),
    }
}

fn top_level_equals(body: &[Token]) -> Option<usize> {
    let mut depth = 0usize;
    for (i, t) in body.iter().enumerate() {
        match t.tok {
            Tok::Sym('(' | '[' | '{') => depth += 1,
            Tok::Sym(')' | ']' | '}') => depth = depth.saturating_sub(1),
            Tok::Sym('=') if depth == 0 => return Some(i),
            _ => {}
        }
    }
    None
}

/// Reads tokens of one statement.
pub struct Cursor<'a> {
    toks: &'a [Token],
    i: usize,
    depth: usize,
    /// Where the tokens end, for "expected ... at the end".
    end: Pos,
}

impl<'a> Cursor<'a> {
    /// A cursor over `toks`, which end at `end`.
    pub fn new(toks: &'a [Token], end: Pos) -> Cursor<'a> {
        Cursor {
            toks,
            i: 0,
            depth: 0,
            end,
        }
    }

    /// A cursor over a command's argument tokens.
    pub fn args(toks: &'a [Token], command_pos: Pos) -> Cursor<'a> {
        let end = toks.last().map_or(command_pos, |t| Pos {
            line: t.pos.line,
            col: t.pos.col + (t.end - t.start),
        });
        Cursor::new(toks, end)
    }

    /// The next token, if any.
    pub fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.i).map(|t| &t.tok)
    }

    /// Where the next token is (or the end).
    pub fn pos(&self) -> Pos {
        self.toks.get(self.i).map_or(self.end, |t| t.pos)
    }

    /// Whether every token has been read.
    pub fn at_end(&self) -> bool {
        self.i >= self.toks.len()
    }

    /// Takes `c` if it is next.
    pub fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Tok::Sym(c)) {
            self.i += 1;
            true
        } else {
            false
        }
    }

    /// Takes `c`, or fails saying it was expected.
    pub fn expect(&mut self, c: char) -> Result<(), Located> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(self.unexpected(&format!("`{c}`")))
        }
    }

    /// An error: `what` was expected here.
    pub fn unexpected(&self, what: &str) -> Located {
        let found = match self.peek() {
            None => "the end of the statement".to_owned(),
            Some(t) => describe(t),
        };
        Located::syntax(self.pos(), format!("expected {what}, found {found}"))
    }

    /// Fails unless every token has been read.
    pub fn finish(&self) -> Result<(), Located> {
        if self.at_end() {
            Ok(())
        } else {
            Err(self.unexpected("the end of the statement"))
        }
    }

    /// A name (not a vector), with where it is.
    pub fn name(&mut self) -> Result<(String, Pos), Located> {
        let pos = self.pos();
        match self.peek() {
            Some(Tok::Name(n)) => {
                let n = n.clone();
                self.i += 1;
                Ok((n, pos))
            }
            _ => Err(self.unexpected("a name")),
        }
    }

    /// A name if one is next.
    pub fn maybe_name(&mut self) -> Option<(String, Pos)> {
        matches!(self.peek(), Some(Tok::Name(_))).then(|| self.name().expect("a name is next"))
    }

    /// The number of `'` next.
    pub fn primes(&mut self) -> usize {
        let mut n = 0;
        while self.eat('\'') {
            n += 1;
        }
        n
    }

    /// A declaration list: `Q{2}'', U{1:3}', L+, M`. A range `{n}` is
    /// `1:n`, as AUTOLEV reads it; a sign suffix (`L+`, a positive
    /// constant) is read and dropped, as `.kane` has none. Each name comes
    /// with its `'` count and an `= value` if one follows.
    pub fn declarations(&mut self) -> Result<Vec<Decl>, Located> {
        let mut out = Vec::new();
        while !self.at_end() {
            let (name, pos) = self.name()?;
            let names = if self.eat('{') {
                let first = self.whole()?;
                let (lo, hi) = if self.eat(':') {
                    (first, self.whole()?)
                } else {
                    (1, first)
                };
                self.expect('}')?;
                if hi < lo || hi - lo >= 10_000 {
                    return Err(Located::syntax(
                        pos,
                        format!("`{name}{{{lo}:{hi}}}` is not a range of 1 to 10000 names"),
                    ));
                }
                (lo..=hi).map(|i| format!("{name}{i}")).collect()
            } else {
                vec![name]
            };
            let primes = self.primes();
            while self.eat('+') || self.eat('-') {}
            let value = if self.eat('=') { Some(self.expr()?) } else { None };
            out.extend(names.into_iter().map(|name| Decl {
                name,
                primes,
                pos,
                value: value.clone(),
            }));
            if !self.eat(',') {
                break;
            }
        }
        self.finish()?;
        Ok(out)
    }

    fn whole(&mut self) -> Result<u64, Located> {
        let pos = self.pos();
        match self.peek() {
            Some(Tok::Number(n)) => {
                let n = n
                    .parse()
                    .map_err(|_| Located::syntax(pos, format!("`{n}` is not a whole number")))?;
                self.i += 1;
                Ok(n)
            }
            _ => Err(self.unexpected("a whole number")),
        }
    }

    fn lhs(&mut self) -> Result<Lhs, Located> {
        let pos = self.pos();
        let (name, vector) = match self.peek() {
            Some(Tok::Name(n)) => (n.clone(), false),
            Some(Tok::Vector(n)) => (n.clone(), true),
            _ => return Err(self.unexpected("a name to assign to")),
        };
        self.i += 1;
        let index = if self.eat('[') { self.list(']')? } else { Vec::new() };
        let primes = self.primes();
        Ok(Lhs {
            name,
            vector,
            index,
            primes,
            pos,
        })
    }

    /// Expressions separated by `,` up to `close` (taken).
    pub fn list(&mut self, close: char) -> Result<Vec<Expr>, Located> {
        let mut out = Vec::new();
        if self.eat(close) {
            return Ok(out);
        }
        loop {
            out.push(self.expr()?);
            if self.eat(close) {
                return Ok(out);
            }
            if !self.eat(',') {
                return Err(self.unexpected(&format!("`,` or `{close}`")));
            }
        }
    }

    fn nest(&mut self) -> Result<(), Located> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(Located::syntax(
                self.pos(),
                format!("nesting deeper than {MAX_DEPTH} levels"),
            ));
        }
        Ok(())
    }

    /// An expression: sums of products of signed powers of postfix terms.
    pub fn expr(&mut self) -> Result<Expr, Located> {
        self.nest()?;
        let mut e = self.term()?;
        while let Some(Tok::Sym(op @ ('+' | '-'))) = self.peek() {
            let op = *op;
            self.i += 1;
            e = Expr::Bin(op, Box::new(e), Box::new(self.term()?));
        }
        self.depth -= 1;
        Ok(e)
    }

    fn term(&mut self) -> Result<Expr, Located> {
        let mut e = self.unary()?;
        while let Some(Tok::Sym(op @ ('*' | '/'))) = self.peek() {
            let op = *op;
            self.i += 1;
            e = Expr::Bin(op, Box::new(e), Box::new(self.unary()?));
        }
        Ok(e)
    }

    fn unary(&mut self) -> Result<Expr, Located> {
        self.nest()?;
        let e = if self.eat('-') {
            Expr::Neg(Box::new(self.unary()?))
        } else if self.eat('+') {
            self.unary()?
        } else {
            let base = self.primary()?;
            if self.eat('^') {
                Expr::Bin('^', Box::new(base), Box::new(self.unary()?))
            } else {
                base
            }
        };
        self.depth -= 1;
        Ok(e)
    }

    fn primary(&mut self) -> Result<Expr, Located> {
        let pos = self.pos();
        let tok = self.peek().cloned();
        match tok {
            Some(Tok::Number(n)) => {
                self.i += 1;
                Ok(Expr::Num(n, pos))
            }
            Some(Tok::Vector(n)) => {
                self.i += 1;
                Ok(Expr::Vector(n, pos))
            }
            Some(Tok::Name(n)) => {
                self.i += 1;
                if self.eat('(') {
                    self.nest()?;
                    let args = self.list(')')?;
                    self.depth -= 1;
                    Ok(Expr::Call(n, args, pos))
                } else if self.eat('[') {
                    self.nest()?;
                    let args = self.list(']')?;
                    self.depth -= 1;
                    Ok(Expr::Index(n, args, pos))
                } else {
                    let primes = self.primes();
                    Ok(Expr::Name(n, primes, pos))
                }
            }
            Some(Tok::Sym('(')) => {
                self.i += 1;
                let e = self.expr()?;
                self.expect(')')?;
                if self.peek() == Some(&Tok::Sym('\'')) {
                    return Err(Located::syntax(self.pos(), "`'` follows a name, not a bracket"));
                }
                Ok(e)
            }
            Some(Tok::Sym('[')) => {
                self.i += 1;
                self.matrix(pos)
            }
            _ => Err(self.unexpected("an expression")),
        }
    }

    /// The rows of `[a, b; c, d]` after its `[`.
    fn matrix(&mut self, pos: Pos) -> Result<Expr, Located> {
        self.nest()?;
        let mut rows = vec![Vec::new()];
        loop {
            rows.last_mut().expect("a row").push(self.expr()?);
            match self.peek() {
                Some(Tok::Sym(',')) => self.i += 1,
                Some(Tok::End) => {
                    self.i += 1;
                    rows.push(Vec::new());
                }
                Some(Tok::Sym(']')) => {
                    self.i += 1;
                    break;
                }
                _ => return Err(self.unexpected("`,`, `;` or `]`")),
            }
        }
        self.depth -= 1;
        Ok(Expr::Matrix(rows, pos))
    }
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Name(n) => format!("`{n}`"),
        Tok::Vector(n) => format!("`{n}>`"),
        Tok::Number(n) => format!("`{n}`"),
        Tok::Sym(c) => format!("`{c}`"),
        Tok::End => "`;`".to_owned(),
        Tok::Comment(_) | Tok::Newline => "the end of the line".to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::super::lexer::lex;
    use super::*;

    fn parse(s: &str) -> Vec<Stmt> {
        statements(s, &lex(s).expect("lexes")).expect("parses")
    }

    #[test]
    fn assignments_commands_comments_and_blanks() {
        let s = parse("FORCE = O*SIN(T)\nMASS A=MA % m\n\n% note\nQ1' = U1; KANE()");
        assert!(matches!(&s[0].kind, Kind::Assign(l, _) if l.name == "FORCE"));
        assert!(matches!(&s[1].kind, Kind::Command(w, _) if w == "MASS"));
        assert_eq!(s[1].comment.as_deref(), Some(" m"));
        assert!(matches!(s[2].kind, Kind::Blank));
        assert!(matches!(&s[3].kind, Kind::Comment(c) if c == " note"));
        assert!(matches!(&s[4].kind, Kind::Assign(l, _) if l.primes == 1));
        assert!(matches!(&s[5].kind, Kind::Command(w, _) if w == "KANE"));
        assert_eq!(s[5].pos.col, 11);
    }

    #[test]
    fn precedence_follows_autolev() {
        let s = parse("X = -A^2*B + C/D/E");
        let Kind::Assign(_, e) = &s[0].kind else {
            panic!("an assignment")
        };
        let n = |s: &str, col| Box::new(Expr::Name(s.into(), 0, Pos { line: 1, col }));
        let want = Expr::Bin(
            '+',
            Box::new(Expr::Bin(
                '*',
                Box::new(Expr::Neg(Box::new(Expr::Bin(
                    '^',
                    n("A", 6),
                    Box::new(Expr::Num("2".into(), Pos { line: 1, col: 8 })),
                )))),
                n("B", 10),
            )),
            Box::new(Expr::Bin(
                '/',
                Box::new(Expr::Bin('/', n("C", 14), n("D", 16))),
                n("E", 18),
            )),
        );
        assert_eq!(e, &want);
    }

    #[test]
    fn declaration_lists_expand_ranges() {
        let s = "Q{2}'', U{3:4}', L+, G = 9.81";
        let t = lex(s).expect("lexes");
        let d = Cursor::args(&t, Pos::default()).declarations().expect("parses");
        let names: Vec<(&str, usize)> = d.iter().map(|d| (d.name.as_str(), d.primes)).collect();
        assert_eq!(names, [("Q1", 2), ("Q2", 2), ("U3", 1), ("U4", 1), ("L", 0), ("G", 0)]);
        assert!(d[5].value.is_some());
        let t = lex("Q{3:1}").expect("lexes");
        assert!(Cursor::args(&t, Pos::default()).declarations().is_err());
    }

    #[test]
    fn matrix_rows_split_at_semicolons() {
        let s = parse("N_A = [1, 0; 0, 1]");
        let Kind::Assign(_, Expr::Matrix(rows, _)) = &s[0].kind else {
            panic!("a matrix")
        };
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1].len(), 2);
    }

    #[test]
    fn errors_name_their_place() {
        let s = "X = (A + B\n";
        let e = statements(s, &lex(s).expect("lexes")).expect_err("unclosed");
        assert_eq!(e.pos, Pos { line: 1, col: 11 });
        let s = "Y = 1 +\n";
        let e = statements(s, &lex(s).expect("lexes")).expect_err("no operand");
        assert!(e.message.contains("expected an expression"), "{}", e.message);
        let deep = format!("Z = {}1{}", "(".repeat(400), ")".repeat(400));
        let e = statements(&deep, &lex(&deep).expect("lexes")).expect_err("too deep");
        assert!(e.message.contains("nesting"), "{}", e.message);
    }
}
