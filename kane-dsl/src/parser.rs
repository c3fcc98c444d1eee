//! A recursive-descent parser with statement-level error recovery.
//!
//! A statement ends at the end of its line; inside brackets a line break
//! is ignored, unless the next line starts with a statement keyword (then
//! the bracket was left open by mistake and the error is reported where it
//! happened instead of swallowing the rest of the file). After an error the
//! parser skips to the next line, so one run reports every broken
//! statement.
//!
//! Nesting (brackets, operators that nest, `for` loops) is limited to
//! [`MAX_NESTING`] levels, reported where the limit is passed: each level
//! costs stack here and in every later walk of the tree. Runs of `+ -` and
//! `* /` are parsed in a loop into flat [`ExprKind::Chain`]s, so a long
//! sum nests nothing.

use crate::ast::*;
use crate::diag::Diagnostic;
use crate::lexer::{Tok, Token, lex};
use crate::limits::{MAX_NESTING, MAX_NODES};
use crate::source::{FileId, Span};

/// Words that start a statement.
pub const STATEMENT_KEYWORDS: &[&str] = &[
    "model",
    "include",
    "constant",
    "coordinate",
    "speed",
    "kinematics",
    "input",
    "external",
    "newtonian",
    "frame",
    "angular_velocity",
    "point",
    "velocity",
    "body",
    "particle",
    "force",
    "torque",
    "gravity",
    "spring",
    "damper",
    "constraint",
    "prescribe",
    "dependent",
    "let",
    "output",
    "initial",
    "for",
    "end",
];

/// The failure of one statement; its diagnostic is already recorded.
struct Fail;

type PResult<T> = Result<T, Fail>;

struct Parser<'a> {
    text: &'a str,
    toks: Vec<Token>,
    pos: usize,
    /// Open brackets (line breaks inside them are skipped).
    depth: usize,
    /// Levels of nesting entered, for [`MAX_NESTING`].
    nesting: usize,
    /// Operands parsed, for [`MAX_NODES`]: a file of the largest size
    /// could otherwise hold a tree of gigabytes.
    operands: u64,
    /// Set when [`MAX_NODES`] is passed: parsing stops there.
    exhausted: bool,
    /// Whether `[unit]` after a number is the number's unit; not in a
    /// constant's default, where it is the constant's.
    literal_units: bool,
    diags: Vec<Diagnostic>,
}

/// Parses one file into statements, with every syntax error found.
pub fn parse(file: FileId, text: &str) -> (Vec<Stmt>, Vec<Diagnostic>) {
    let (toks, lex_diags) = lex(file, text);
    let mut p = Parser {
        text,
        toks,
        pos: 0,
        depth: 0,
        nesting: 0,
        operands: 0,
        exhausted: false,
        literal_units: true,
        diags: Vec::new(),
    };
    let stmts = p.block(false);
    // A bad character or string usually makes the rest of its line
    // unparsable; the syntax error that follows it says nothing new.
    // Lines by binary search: a file can have a bad character on every line.
    let line_starts: Vec<u32> = text.match_indices('\n').map(|(i, _)| i as u32).collect();
    let line = |d: &Diagnostic| line_starts.partition_point(|&nl| nl < d.primary.0.start);
    let mut first_bad = std::collections::HashMap::new();
    for d in &lex_diags {
        first_bad.entry(line(d)).or_insert(d.primary.0.start);
    }
    let echo = |d: &Diagnostic| first_bad.get(&line(d)).is_some_and(|&at| d.primary.0.start >= at);
    let mut diags = lex_diags;
    diags.extend(p.diags.into_iter().filter(|d| !echo(d)));
    (stmts, diags)
}

impl<'a> Parser<'a> {
    fn slice(&self, t: Token) -> &'a str {
        &self.text[t.span.range()]
    }

    fn is_keyword_at(&self, i: usize) -> bool {
        let t = self.toks[i];
        t.tok == Tok::Ident && STATEMENT_KEYWORDS.contains(&self.slice(t))
    }

    /// Skips line breaks that sit inside brackets.
    fn skip_inner_newlines(&mut self) {
        while self.depth > 0 && self.toks[self.pos].tok == Tok::Newline && !self.is_keyword_at(self.pos + 1) {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Token {
        self.skip_inner_newlines();
        self.toks[self.pos]
    }

    fn peek_word(&mut self) -> Option<&'a str> {
        let t = self.peek();
        (t.tok == Tok::Ident).then(|| self.slice(t))
    }

    fn bump(&mut self) -> Token {
        let t = self.peek();
        if t.tok != Tok::Eof {
            self.pos += 1;
        }
        match t.tok {
            Tok::LParen | Tok::LBracket | Tok::LBrace => self.depth += 1,
            Tok::RParen | Tok::RBracket | Tok::RBrace => self.depth = self.depth.saturating_sub(1),
            _ => {}
        }
        t
    }

    fn at(&mut self, tok: Tok) -> bool {
        self.peek().tok == tok
    }

    fn eat(&mut self, tok: Tok) -> Option<Token> {
        self.at(tok).then(|| self.bump())
    }

    fn at_word(&mut self, w: &str) -> bool {
        self.peek_word() == Some(w)
    }

    fn eat_word(&mut self, w: &str) -> Option<Token> {
        self.at_word(w).then(|| self.bump())
    }

    fn found(&mut self) -> String {
        let t = self.peek();
        match t.tok {
            Tok::Ident | Tok::Number => format!("`{}`", self.slice(t)),
            other => other.describe().to_owned(),
        }
    }

    fn fail<T>(&mut self, expected: &str) -> PResult<T> {
        let t = self.peek();
        let found = self.found();
        let mut d = Diagnostic::error("syntax", t.span, format!("expected {expected}, found {found}"))
            .label(format!("expected {expected}"));
        if t.tok == Tok::Newline && self.depth > 0 {
            d = d.help("a bracket opened on this line is not closed");
        }
        self.diags.push(d);
        Err(Fail)
    }

    fn expect(&mut self, tok: Tok) -> PResult<Token> {
        match self.eat(tok) {
            Some(t) => Ok(t),
            None => self.fail(tok.describe()),
        }
    }

    fn expect_word(&mut self, w: &str) -> PResult<Token> {
        match self.eat_word(w) {
            Some(t) => Ok(t),
            None => self.fail(&format!("`{w}`")),
        }
    }

    fn ident(&mut self, what: &str) -> PResult<Ident> {
        match self.eat(Tok::Ident) {
            Some(t) => Ok(Ident {
                text: self.slice(t).to_owned(),
                span: t.span,
            }),
            None => self.fail(what),
        }
    }

    /// Parses something one level deeper, or reports that it is one level
    /// too deep (at `at`, the token that opens the level).
    fn nested<T>(&mut self, at: Span, f: impl FnOnce(&mut Self) -> PResult<T>) -> PResult<T> {
        if self.nesting >= MAX_NESTING {
            self.too_deep(at);
            return Err(Fail);
        }
        self.nesting += 1;
        let r = f(self);
        self.nesting -= 1;
        r
    }

    fn too_deep(&mut self, at: Span) {
        self.diags.push(
            Diagnostic::error("too-deep", at, format!("nested more than {MAX_NESTING} levels deep"))
                .label("one level too many")
                .help("brackets, `-`, `^`, calls, indices and `for` loops nest; name a part with `constant` or split the loop"),
        );
    }

    /// Skips the rest of a broken statement.
    fn recover(&mut self) {
        self.depth = 0;
        while !matches!(self.toks[self.pos].tok, Tok::Newline | Tok::Eof) {
            self.pos += 1;
        }
    }

    /// Statements up to the end of the file or, inside a loop, up to `end`.
    fn block(&mut self, in_loop: bool) -> Vec<Stmt> {
        let mut out = Vec::new();
        loop {
            while self.eat(Tok::Newline).is_some() {}
            if self.exhausted || self.at(Tok::Eof) || (in_loop && self.at_word("end")) {
                return out;
            }
            match self.statement() {
                Ok(s) => {
                    out.push(s);
                    if !matches!(self.peek().tok, Tok::Newline | Tok::Eof) {
                        let _ = self.fail::<()>("the end of the line");
                        self.recover();
                    }
                }
                Err(Fail) => self.recover(),
            }
        }
    }

    fn statement(&mut self) -> PResult<Stmt> {
        let start = self.peek();
        let Some(word) = self.peek_word() else {
            let found = self.found();
            let d = Diagnostic::error("syntax", start.span, format!("expected a statement, found {found}"))
                .label("a statement starts with a keyword")
                .help(format!("statements are: {}", STATEMENT_KEYWORDS.join(", ")));
            self.diags.push(d);
            return Err(Fail);
        };
        if !STATEMENT_KEYWORDS.contains(&word) || word == "end" {
            let mut d = Diagnostic::error("syntax", start.span, format!("expected a statement, found `{word}`"))
                .label("not a statement keyword");
            if self.toks.get(self.pos + 1).is_some_and(|t| t.tok == Tok::Prime) {
                d = d.help(format!(
                    "a kinematical equation is a statement: `kinematics {word}' = ...`"
                ));
            } else if let Some(hint) = crate::autolev::command(word) {
                d = d.help(hint);
            } else if let Some(s) = crate::suggest::closest(word, STATEMENT_KEYWORDS.iter().copied()) {
                d = d.help(format!("did you mean `{s}`?"));
            } else if self.toks.get(self.pos + 1).is_some_and(|t| t.tok == Tok::Eq) {
                d = d.help(format!(
                    "an intermediate variable is a statement: `let {word} = ...` (AUTOLEV's `{word} = ...`)"
                ));
            } else if word == "end" {
                d = d.help("`end` closes a `for` loop, and there is none open");
            }
            self.diags.push(d);
            return Err(Fail);
        }
        self.bump();
        let kind = match word {
            "model" => StmtKind::Model(self.ident("the model's name")?),
            "include" => {
                let t = self.expect(Tok::Str)?;
                let s = self.slice(t);
                StmtKind::Include(s[1..s.len() - 1].to_owned(), t.span)
            }
            "constant" => StmtKind::Constant(self.comma_list(Self::const_decl)?),
            "coordinate" => StmtKind::Coordinate(self.comma_list(Self::name_with_unit)?),
            "speed" => StmtKind::Speed(self.comma_list(Self::name_with_unit)?),
            "kinematics" => {
                let lhs = self.expr()?;
                self.expect(Tok::Eq)?;
                StmtKind::Kinematics(lhs, self.expr()?)
            }
            "input" => self.input()?,
            "external" => self.external()?,
            "newtonian" => {
                let n = self.name()?;
                let origin = match self.eat_word("origin") {
                    Some(_) => Some(self.name()?),
                    None => None,
                };
                StmtKind::Newtonian(n, origin)
            }
            "frame" => {
                let (n, e) = self.definition()?;
                StmtKind::Frame(n, e)
            }
            "angular_velocity" => {
                let (n, e) = self.definition()?;
                StmtKind::AngularVelocity(n, e)
            }
            "point" => {
                let n = self.name()?;
                if self.eat(Tok::Eq).is_none() {
                    let _ = self.fail::<()>("`=` and the point's position");
                    if let Some(d) = self.diags.last_mut() {
                        d.help = Some(
                            "a point is declared by its position: `point P1 = No + l*A.x` (AUTOLEV's `POINTS` lists names only)"
                                .into(),
                        );
                    }
                    return Err(Fail);
                }
                StmtKind::Point(n, self.expr()?)
            }
            "velocity" => {
                let (n, e) = self.definition()?;
                StmtKind::Velocity(n, e)
            }
            "let" => {
                let (n, e) = self.definition()?;
                StmtKind::Let(n, e)
            }
            "output" => {
                let (n, e) = self.definition()?;
                let frame = match self.eat_word("in") {
                    Some(_) => Some(self.name()?),
                    None => None,
                };
                StmtKind::Output(n, e, frame)
            }
            "initial" => {
                let (n, e) = self.definition()?;
                StmtKind::Initial(n, e)
            }
            "body" => StmtKind::Body(self.name()?, self.clauses()?),
            "particle" => StmtKind::Particle(self.name()?, self.clauses()?),
            "force" => {
                let t = self.target()?;
                self.expect(Tok::Eq)?;
                StmtKind::Force(t, self.expr()?)
            }
            "torque" => {
                let t = self.target()?;
                self.expect(Tok::Eq)?;
                StmtKind::Torque(t, self.expr()?)
            }
            "gravity" => {
                self.expect(Tok::Eq)?;
                StmtKind::Gravity(self.expr()?)
            }
            "spring" | "damper" => {
                self.expect_word("between")?;
                let a = self.name()?;
                self.expect_word("and")?;
                let b = self.name()?;
                let c = self.clauses()?;
                if word == "spring" {
                    StmtKind::Spring(a, b, c)
                } else {
                    StmtKind::Damper(a, b, c)
                }
            }
            "constraint" => {
                let n = self.name()?;
                self.expect(Tok::Colon)?;
                let lhs = self.expr()?;
                self.expect(Tok::Eq)?;
                StmtKind::Constraint(n, lhs, self.expr()?)
            }
            "prescribe" => {
                let n = self.name()?;
                self.expect(Tok::Colon)?;
                let q = self.name()?;
                self.expect(Tok::Eq)?;
                StmtKind::Prescribe(n, q, self.expr()?)
            }
            "dependent" => StmtKind::Dependent(self.comma_list(Self::name)?),
            "for" => self.nested(start.span, Self::for_loop)?,
            _ => unreachable!("every keyword in STATEMENT_KEYWORDS is handled"),
        };
        let end = self.toks[self.pos.saturating_sub(1)].span;
        Ok(Stmt {
            kind,
            span: start.span.to(end),
        })
    }

    fn for_loop(&mut self) -> PResult<StmtKind> {
        let var = self.ident("the loop variable")?;
        self.expect_word("in")?;
        let from = self.expr()?;
        self.expect(Tok::Colon)?;
        let to = self.expr()?;
        if !matches!(self.peek().tok, Tok::Newline) {
            return self.fail("the end of the line (the loop body starts on the next line)");
        }
        let body = self.block(true);
        if self.exhausted {
            return Err(Fail);
        }
        if self.eat_word("end").is_none() {
            let span = var.span;
            let at = self.peek().span;
            self.diags.push(
                Diagnostic::error("syntax", at, "expected `end` to close the `for` loop")
                    .label("the file ends here")
                    .also(span, "the loop starts here"),
            );
            return Err(Fail);
        }
        Ok(StmtKind::For { var, from, to, body })
    }

    fn comma_list<T>(&mut self, mut item: impl FnMut(&mut Self) -> PResult<T>) -> PResult<Vec<T>> {
        let mut out = vec![item(self)?];
        while self.eat(Tok::Comma).is_some() {
            out.push(item(self)?);
        }
        Ok(out)
    }

    fn definition(&mut self) -> PResult<(Name, Expr)> {
        let n = self.name()?;
        self.expect(Tok::Eq)?;
        Ok((n, self.expr()?))
    }

    fn name_with_unit(&mut self) -> PResult<(Name, Option<(String, Span)>)> {
        let name = self.name()?;
        Ok((name, self.unit()?))
    }

    fn const_decl(&mut self) -> PResult<ConstDecl> {
        let name = self.name()?;
        let value = match self.eat(Tok::Eq) {
            Some(_) => {
                self.literal_units = false;
                let v = self.expr();
                self.literal_units = true;
                Some(v?)
            }
            None => None,
        };
        let unit = self.unit()?;
        Ok(ConstDecl { name, value, unit })
    }

    /// `[kg m^2/s]`: kept as written, checked for shape only.
    fn unit(&mut self) -> PResult<Option<(String, Span)>> {
        let Some(open) = self.eat(Tok::LBracket) else {
            return Ok(None);
        };
        let mut text = String::new();
        loop {
            let t = self.peek();
            match t.tok {
                Tok::RBracket => break,
                Tok::Ident | Tok::Number | Tok::Caret | Tok::Star | Tok::Slash | Tok::Minus => {
                    if t.tok == Tok::Ident && !text.is_empty() && !text.ends_with(['^', '*', '/', '-']) {
                        text.push(' ');
                    }
                    text.push_str(self.slice(t));
                    self.bump();
                }
                _ => return self.fail("a unit such as `kg m^2` or `m/s^2`, or `]`"),
            }
        }
        let close = self.bump();
        Ok(Some((text, open.span.to(close.span))))
    }

    fn input(&mut self) -> PResult<StmtKind> {
        let kind_word = self.peek_word();
        let vector = matches!(kind_word, Some("force" | "torque"))
            && self.toks.get(self.pos + 1).is_some_and(|t| t.tok == Tok::Ident);
        if !vector {
            let name = self.name()?;
            let unit = self.unit()?;
            return Ok(StmtKind::Input {
                name,
                kind: InputKind::Scalar,
                unit,
            });
        }
        self.bump();
        let name = self.name()?;
        let kind = if kind_word == Some("force") {
            self.expect_word("on")?;
            let at = self.name()?;
            self.expect_word("in")?;
            InputKind::Force {
                at,
                frame: self.name()?,
            }
        } else {
            self.expect_word("on")?;
            let on = self.name()?;
            self.expect_word("in")?;
            InputKind::Torque {
                on,
                frame: self.name()?,
            }
        };
        let unit = self.unit()?;
        Ok(StmtKind::Input { name, kind, unit })
    }

    fn external(&mut self) -> PResult<StmtKind> {
        let name = self.ident("the function's name")?;
        self.expect(Tok::LParen)?;
        let mut params = Vec::new();
        if !self.at(Tok::RParen) {
            params = self.comma_list(|p| p.ident("a parameter name"))?;
        }
        self.expect(Tok::RParen)?;
        let vector_in = match self.eat_word("vector") {
            Some(_) => {
                self.expect_word("in")?;
                Some(self.name()?)
            }
            None => None,
        };
        Ok(StmtKind::External {
            name,
            params,
            vector_in,
        })
    }

    fn target(&mut self) -> PResult<Target> {
        if self.eat_word("on").is_some() {
            return Ok(Target::On(self.name()?));
        }
        if self.eat_word("between").is_some() {
            let a = self.name()?;
            self.expect_word("and")?;
            return Ok(Target::Between(a, self.name()?));
        }
        self.fail("`on` or `between`")
    }

    fn clauses(&mut self) -> PResult<Vec<Clause>> {
        let mut out = Vec::new();
        while self.at(Tok::Ident) {
            let key = self.ident("a clause")?;
            let value = self.expr()?;
            out.push(Clause { key, value });
            self.eat(Tok::Comma);
        }
        Ok(out)
    }

    /// A name with an optional `{index}` or `{a:b}` directly after it.
    fn name(&mut self) -> PResult<Name> {
        let base = self.ident("a name")?;
        self.name_rest(base)
    }

    fn name_rest(&mut self, base: Ident) -> PResult<Name> {
        let next = self.toks[self.pos];
        if next.tok != Tok::LBrace || next.span.start != base.span.end {
            return Ok(Name {
                span: base.span,
                base,
                index: None,
            });
        }
        let open = self.bump();
        let (index, close) = self.nested(open.span, |p| {
            let first = p.expr()?;
            let index = if p.eat(Tok::Colon).is_some() {
                Index::Range(Box::new(first), Box::new(p.expr()?))
            } else {
                Index::One(Box::new(first))
            };
            Ok((index, p.expect(Tok::RBrace)?))
        })?;
        Ok(Name {
            span: base.span.to(close.span),
            base,
            index: Some(index),
        })
    }

    /// Expressions, by precedence: `+ -`, then `* /`, then unary `-`, then
    /// `^` (right-associative, so `-x^2` is `-(x^2)`), then postfix call,
    /// `.x` and `'`.
    pub(crate) fn expr(&mut self) -> PResult<Expr> {
        self.chain(Self::term, |t| match t {
            Tok::Plus => Some(BinOp::Add),
            Tok::Minus => Some(BinOp::Sub),
            _ => None,
        })
    }

    fn term(&mut self) -> PResult<Expr> {
        self.chain(Self::unary, |t| match t {
            Tok::Star => Some(BinOp::Mul),
            Tok::Slash => Some(BinOp::Div),
            _ => None,
        })
    }

    /// `operand (op operand)*`, flat.
    fn chain(&mut self, operand: fn(&mut Self) -> PResult<Expr>, op: fn(Tok) -> Option<BinOp>) -> PResult<Expr> {
        let first = operand(self)?;
        let mut rest = Vec::new();
        while let Some(o) = op(self.peek().tok) {
            self.bump();
            rest.push((o, operand(self)?));
        }
        let Some((_, last)) = rest.last() else {
            return Ok(first);
        };
        let span = first.span.to(last.span);
        Ok(Expr {
            kind: ExprKind::Chain(Box::new(first), rest),
            span,
        })
    }

    fn unary(&mut self) -> PResult<Expr> {
        // A `+` leaves no node, so any number of them costs no depth.
        while self.eat(Tok::Plus).is_some() {}
        if let Some(t) = self.eat(Tok::Minus) {
            let e = self.nested(t.span, Self::unary)?;
            let span = t.span.to(e.span);
            return Ok(Expr {
                kind: ExprKind::Neg(Box::new(e)),
                span,
            });
        }
        self.power()
    }

    fn power(&mut self) -> PResult<Expr> {
        let base = self.postfix()?;
        if let Some(t) = self.eat(Tok::Caret) {
            let exp = self.nested(t.span, Self::unary)?;
            let span = base.span.to(exp.span);
            return Ok(Expr {
                kind: ExprKind::Pow(Box::new(base), Box::new(exp)),
                span,
            });
        }
        Ok(base)
    }

    fn postfix(&mut self) -> PResult<Expr> {
        let mut e = self.primary()?;
        // Each `.x` wraps what came before, a level deeper.
        let mut levels = 0;
        loop {
            if self.at(Tok::Dot) {
                let dot = self.bump();
                levels += 1;
                if self.nesting + levels > MAX_NESTING {
                    self.too_deep(dot.span);
                    return Err(Fail);
                }
                let field = self.ident("`x`, `y` or `z` after `.`")?;
                let span = e.span.to(field.span);
                e = Expr {
                    kind: ExprKind::Field(Box::new(e), field),
                    span,
                };
            } else if let Some(t) = self.eat(Tok::Prime) {
                let span = e.span.to(t.span);
                let ExprKind::Name(n) = e.kind else {
                    self.diags.push(
                        Diagnostic::error("syntax", t.span, "`'` (rate) follows a coordinate's name")
                            .label("here")
                            .also(e.span, "this is not a name")
                            .help("write the rate of a coordinate as `q'`; for other expressions use `dt(...)`"),
                    );
                    return Err(Fail);
                };
                e = Expr {
                    kind: ExprKind::Rate(n),
                    span,
                };
            } else {
                return Ok(e);
            }
        }
    }

    fn primary(&mut self) -> PResult<Expr> {
        let t = self.peek();
        self.operands += 1;
        if self.operands > MAX_NODES {
            self.exhausted = true;
            self.diags.push(
                Diagnostic::error(
                    "too-large",
                    t.span,
                    format!("the file has more than {MAX_NODES} operands"),
                )
                .label("the limit is reached here")
                .help("split the expression into named constants or outputs"),
            );
            return Err(Fail);
        }
        match t.tok {
            Tok::Number => {
                self.bump();
                let num = Expr {
                    kind: ExprKind::Num(self.slice(t).to_owned()),
                    span: t.span,
                };
                if !(self.literal_units && self.at(Tok::LBracket)) {
                    return Ok(num);
                }
                let (unit, at) = self.unit()?.expect("at a bracket");
                Ok(Expr {
                    span: t.span.to(at),
                    kind: ExprKind::WithUnit(Box::new(num), unit, at),
                })
            }
            Tok::Ident => {
                let base = self.ident("a name")?;
                let name = self.name_rest(base)?;
                if self.at(Tok::LParen) {
                    let open = self.bump();
                    let (args, close) = self.nested(open.span, |p| {
                        let args = if p.at(Tok::RParen) {
                            Vec::new()
                        } else {
                            p.comma_list(Self::expr)?
                        };
                        Ok((args, p.expect(Tok::RParen)?))
                    })?;
                    let span = name.span.to(close.span);
                    return Ok(Expr {
                        kind: ExprKind::Call(name, args),
                        span,
                    });
                }
                Ok(Expr {
                    span: name.span,
                    kind: ExprKind::Name(name),
                })
            }
            Tok::LParen => {
                self.bump();
                let (mut items, close) =
                    self.nested(t.span, |p| Ok((p.comma_list(Self::expr)?, p.expect(Tok::RParen)?)))?;
                let span = t.span.to(close.span);
                if items.len() == 1 {
                    let mut e = items.pop().expect("one item");
                    e.span = span;
                    return Ok(e);
                }
                Ok(Expr {
                    kind: ExprKind::Tuple(items),
                    span,
                })
            }
            _ => self.fail("an expression"),
        }
    }
}
