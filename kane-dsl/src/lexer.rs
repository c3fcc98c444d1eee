//! Tokens of the `.kane` language.

use crate::diag::Diagnostic;
use crate::source::{FileId, Span};
use logos::Logos;

/// A token kind. Keywords are not tokens of their own: they are identifiers
/// that the parser recognises in place, so that `mass` can still name a
/// constant.
#[derive(Logos, Clone, Copy, Debug, PartialEq, Eq)]
#[logos(skip r"[ \t\r\f]+")]
pub enum Tok {
    /// A name.
    #[regex(r"[A-Za-z_][A-Za-z0-9_]*")]
    Ident,
    /// A decimal number, optionally with an exponent.
    #[regex(r"[0-9]+(\.[0-9]*)?([eE][+-]?[0-9]+)?")]
    #[regex(r"\.[0-9]+([eE][+-]?[0-9]+)?")]
    Number,
    /// A double-quoted string (no escapes; include paths).
    #[regex(r#""[^"\n]*""#)]
    Str,
    /// End of a line (statements end here).
    #[token("\n")]
    Newline,
    /// A `#` comment to the end of the line.
    #[regex(r"#[^\n]*", logos::skip, allow_greedy = true)]
    Comment,
    /// `(`
    #[token("(")]
    LParen,
    /// `)`
    #[token(")")]
    RParen,
    /// `[`
    #[token("[")]
    LBracket,
    /// `]`
    #[token("]")]
    RBracket,
    /// `{`
    #[token("{")]
    LBrace,
    /// `}`
    #[token("}")]
    RBrace,
    /// `,`
    #[token(",")]
    Comma,
    /// `:`
    #[token(":")]
    Colon,
    /// `=`
    #[token("=")]
    Eq,
    /// `+`
    #[token("+")]
    Plus,
    /// `-`
    #[token("-")]
    Minus,
    /// `*`
    #[token("*")]
    Star,
    /// `/`
    #[token("/")]
    Slash,
    /// `^`
    #[token("^")]
    Caret,
    /// `'` (time derivative)
    #[token("'")]
    Prime,
    /// `.`
    #[token(".")]
    Dot,
    /// End of input (added by [`lex`]).
    Eof,
}

impl Tok {
    /// How the token is named in "expected ..., found ..." messages.
    pub fn describe(self) -> &'static str {
        match self {
            Tok::Ident => "a name",
            Tok::Number => "a number",
            Tok::Str => "a string",
            Tok::Newline => "the end of the line",
            Tok::Comment => "a comment",
            Tok::LParen => "`(`",
            Tok::RParen => "`)`",
            Tok::LBracket => "`[`",
            Tok::RBracket => "`]`",
            Tok::LBrace => "`{`",
            Tok::RBrace => "`}`",
            Tok::Comma => "`,`",
            Tok::Colon => "`:`",
            Tok::Eq => "`=`",
            Tok::Plus => "`+`",
            Tok::Minus => "`-`",
            Tok::Star => "`*`",
            Tok::Slash => "`/`",
            Tok::Caret => "`^`",
            Tok::Prime => "`'`",
            Tok::Dot => "`.`",
            Tok::Eof => "the end of the file",
        }
    }
}

/// A token with its span.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token {
    /// Kind.
    pub tok: Tok,
    /// Where.
    pub span: Span,
}

/// Lexes a whole file. Unknown characters become diagnostics and are
/// skipped, so that parsing can go on and report more.
pub fn lex(file: FileId, text: &str) -> (Vec<Token>, Vec<Diagnostic>) {
    let mut out = Vec::new();
    let mut diags = Vec::new();
    let mut lexer = Tok::lexer(text);
    while let Some(t) = lexer.next() {
        let span = Span::new(file, lexer.span());
        match t {
            Ok(tok) => out.push(Token { tok, span }),
            Err(()) => {
                let what = lexer.slice();
                let d = if what.starts_with('"') {
                    Diagnostic::error("unterminated-string", span, "this string has no closing `\"`")
                        .label("the string starts here")
                        .help("strings end on the same line")
                } else {
                    let d = Diagnostic::error("unexpected-character", span, format!("unexpected character `{what}`"))
                        .label("not part of the language");
                    if what.starts_with('%') {
                        d.help(crate::autolev::COMMENT)
                    } else {
                        d
                    }
                };
                diags.push(d);
            }
        }
    }
    let end = text.len();
    out.push(Token {
        tok: Tok::Eof,
        span: Span::new(file, end..end),
    });
    (out, diags)
}
