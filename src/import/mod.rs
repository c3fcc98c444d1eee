//! `kane import`: AUTOLEV's mechanics subset as a `.kane` model.
//!
//! An AUTOLEV file is lexed ([`lexer`]), split into statements and parsed
//! ([`parser`]), its variables sorted into coordinates, speeds, inputs and
//! intermediates ([`kinematics`]), and each statement translated
//! ([`translate`]: orientations in [`frames`], positions and velocities in
//! [`points`], bodies and particles in [`masses`], constraints in
//! [`constraints`]) with its expressions ([`expr`], built as [`target`]
//! trees), collected in an [`output`] and put where `.kane` wants them
//! ([`order`]). What has no `.kane`
//! form (AUTOLEV's algebra commands, simulation settings) becomes a
//! `# not translated:` comment in place and a warning with its line and
//! column; a file that does not read as AUTOLEV is an error at the first
//! place it stops making sense.

pub mod constraints;
pub mod expr;
pub mod frames;
pub mod kinematics;
pub mod lexer;
pub mod masses;
pub mod names;
pub mod order;
pub mod output;
pub mod parser;
pub mod points;
pub mod target;
pub mod translate;

pub use lexer::Pos;
pub use translate::Translation;

/// A message at a place in the AUTOLEV file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Located {
    /// Where.
    pub pos: Pos,
    /// What.
    pub message: String,
    /// Whether the text does not read as AUTOLEV (an error), rather than
    /// reading as something `.kane` has no form for (a warning).
    pub syntax: bool,
}

impl Located {
    /// A message at `pos` about what is not translated.
    pub fn new(pos: Pos, message: impl Into<String>) -> Located {
        Located {
            pos,
            message: message.into(),
            syntax: false,
        }
    }

    /// A message at `pos` about text that does not read as AUTOLEV.
    pub fn syntax(pos: Pos, message: impl Into<String>) -> Located {
        Located {
            syntax: true,
            ..Located::new(pos, message)
        }
    }
}

/// Translates the AUTOLEV text `text`, named `source` in the output's
/// header, as the model `model`.
pub fn import(model: &str, source: &str, text: &str) -> Result<Translation, Located> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let tokens = lexer::lex(text)?;
    let stmts = parser::statements(text, &tokens)?;
    // The name goes in a comment line: a line break in it would end it.
    let source: String = source.chars().map(|c| if c.is_control() { '?' } else { c }).collect();
    translate::translate(model, &source, &stmts)
}

/// The error for a file that stops being UTF-8 at byte `at` of `text`.
pub fn not_utf8(text: &str, at: usize) -> Located {
    let good = &text[..at];
    let line = good.matches('\n').count() + 1;
    let col = good.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Located::syntax(Pos { line, col }, "the file is not UTF-8 text")
}

/// A `.kane` model name from a file name: its letters, digits and `_`, the
/// rest `_`, and a leading `_` if it would start with a digit.
pub fn model_name(stem: &str) -> String {
    let mut s: String = stem
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}
