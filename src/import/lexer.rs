//! AUTOLEV's tokens: names (case kept, compared without case), `NAME>`
//! vectors, numbers, `'` rates, `%` comments, and `;` and line ends that
//! end statements.

use super::Located;

/// The longest name read: AUTOLEV's are short, and `P_A_B>` is split by
/// trying each `_`, which would cost the square of a long name's length.
const MAX_NAME: usize = 1024;

/// A place in the AUTOLEV file: 1-based line and column (in characters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Default)]
pub struct Pos {
    /// The line, from 1.
    pub line: usize,
    /// The column, from 1, in characters.
    pub col: usize,
}

impl std::fmt::Display for Pos {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// One token.
#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    /// A name: `THETA`, `P_O_AO`.
    Name(String),
    /// A name with AUTOLEV's vector suffix: `N1>`, `P_O_AO>`, `0>`.
    Vector(String),
    /// A number as written: `0.2`, `.1`, `1E-3`.
    Number(String),
    /// A comment's text after `%`.
    Comment(String),
    /// `;`: a statement ends (inside `[ ]` a matrix row does).
    End,
    /// The end of a line, which also ends a statement; kept apart from
    /// `;` so that blank lines survive translation.
    Newline,
    /// Any one of `+ - * / ^ = ( ) [ ] { } , : ' .`.
    Sym(char),
}

/// A token, where it starts, and its byte range in the text.
#[derive(Clone, Debug)]
pub struct Token {
    /// The token.
    pub tok: Tok,
    /// Where it starts.
    pub pos: Pos,
    /// Its first byte.
    pub start: usize,
    /// One past its last byte.
    pub end: usize,
}

/// Splits `text` into tokens; a character AUTOLEV's mechanics subset has no
/// use for is an error at its place.
pub fn lex(text: &str) -> Result<Vec<Token>, Located> {
    let mut out = Vec::new();
    let mut chars = text.char_indices().peekable();
    let (mut line, mut line_start_char, mut char_index) = (1usize, 0usize, 0usize);
    while let Some(&(start, c)) = chars.peek() {
        let pos = Pos {
            line,
            col: char_index - line_start_char + 1,
        };
        let mut take = |chars: &mut std::iter::Peekable<std::str::CharIndices>| {
            chars.next();
            char_index += 1;
        };
        let tok = match c {
            '\n' => {
                take(&mut chars);
                line += 1;
                line_start_char = char_index;
                Tok::Newline
            }
            ' ' | '\t' | '\r' | '\u{c}' => {
                take(&mut chars);
                continue;
            }
            ';' => {
                take(&mut chars);
                Tok::End
            }
            '%' => {
                let mut s = String::new();
                take(&mut chars);
                while let Some(&(_, d)) = chars.peek() {
                    if d == '\n' {
                        break;
                    }
                    s.push(d);
                    take(&mut chars);
                }
                Tok::Comment(s)
            }
            c if c.is_ascii_alphabetic() || c == '_' => {
                let mut s = String::new();
                while let Some(&(_, d)) = chars.peek() {
                    if !(d.is_ascii_alphanumeric() || d == '_') {
                        break;
                    }
                    s.push(d);
                    take(&mut chars);
                }
                if s.len() > MAX_NAME {
                    return Err(Located::syntax(
                        pos,
                        format!("a name longer than {MAX_NAME} characters"),
                    ));
                }
                vector_suffix(&mut chars, &mut char_index, s, Tok::Name)
            }
            c if c.is_ascii_digit() || (c == '.' && next_is_digit(text, start)) => {
                let s = number(&mut chars, &mut char_index);
                vector_suffix(&mut chars, &mut char_index, s, Tok::Number)
            }
            '+' | '-' | '*' | '/' | '^' | '=' | '(' | ')' | '[' | ']' | '{' | '}' | ',' | ':' | '\'' | '.' => {
                take(&mut chars);
                Tok::Sym(c)
            }
            other => {
                return Err(Located::syntax(
                    pos,
                    format!("the character {other:?} is not part of AUTOLEV's language"),
                ));
            }
        };
        let end = chars.peek().map_or(text.len(), |&(i, _)| i);
        out.push(Token { tok, pos, start, end });
    }
    Ok(out)
}

fn next_is_digit(text: &str, at: usize) -> bool {
    text[at + 1..].starts_with(|c: char| c.is_ascii_digit())
}

/// A name or number directly followed by `>` is a vector (`N1>`, `0>`).
fn vector_suffix(
    chars: &mut std::iter::Peekable<std::str::CharIndices>,
    char_index: &mut usize,
    s: String,
    plain: fn(String) -> Tok,
) -> Tok {
    if chars.peek().is_some_and(|&(_, d)| d == '>') {
        chars.next();
        *char_index += 1;
        Tok::Vector(s)
    } else {
        plain(s)
    }
}

/// Digits, an optional fraction and an optional exponent (`1E-3`); an `E`
/// not followed by digits is left for the next token.
fn number(chars: &mut std::iter::Peekable<std::str::CharIndices>, char_index: &mut usize) -> String {
    let mut s = String::new();
    let mut seen_dot = false;
    while let Some(&(_, d)) = chars.peek() {
        if d.is_ascii_digit() || (d == '.' && !seen_dot) {
            seen_dot |= d == '.';
            s.push(d);
            chars.next();
            *char_index += 1;
        } else {
            break;
        }
    }
    let mut ahead = chars.clone();
    if let Some((_, e)) = ahead.next()
        && (e == 'e' || e == 'E')
    {
        let mut exp = String::from(e);
        if let Some(&(_, sign)) = ahead.peek()
            && (sign == '+' || sign == '-')
        {
            exp.push(sign);
            ahead.next();
        }
        if ahead.peek().is_some_and(|&(_, d)| d.is_ascii_digit()) {
            while let Some(&(_, d)) = ahead.peek() {
                if !d.is_ascii_digit() {
                    break;
                }
                exp.push(d);
                ahead.next();
            }
            *char_index += exp.chars().count();
            *chars = ahead;
            s.push_str(&exp);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(s: &str) -> Vec<Tok> {
        lex(s).expect("lexes").into_iter().map(|t| t.tok).collect()
    }

    #[test]
    fn vectors_rates_and_comments() {
        assert_eq!(
            toks("W_A_N> = OMEGA'*N2> % spin\n"),
            vec![
                Tok::Vector("W_A_N".into()),
                Tok::Sym('='),
                Tok::Name("OMEGA".into()),
                Tok::Sym('\''),
                Tok::Sym('*'),
                Tok::Vector("N2".into()),
                Tok::Comment(" spin".into()),
                Tok::Newline,
            ]
        );
    }

    #[test]
    fn numbers_and_the_zero_vector() {
        assert_eq!(
            toks(".1 2.5E-3 0> 3E"),
            vec![
                Tok::Number(".1".into()),
                Tok::Number("2.5E-3".into()),
                Tok::Vector("0".into()),
                Tok::Number("3".into()),
                Tok::Name("E".into()),
            ]
        );
    }

    #[test]
    fn a_stray_character_is_located() {
        let e = lex("Q1' = U1\nX = $\n").expect_err("`$` is refused");
        assert_eq!(e.pos, Pos { line: 2, col: 5 });
    }

    #[test]
    fn columns_count_characters() {
        let t = lex("% é\nA").expect("lexes");
        assert_eq!(t[2].pos, Pos { line: 2, col: 1 });
        let t = lex("é A").expect_err("é is not a name");
        assert_eq!(t.pos, Pos { line: 1, col: 1 });
    }
}
