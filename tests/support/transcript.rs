//! A documentation page read as a script: the files it has the reader
//! save, the commands it has them run and the output it shows for each,
//! so that a test can run the page and compare, and rewrite the page from
//! what the commands really print. The page's conventions:
//!
//! * `<!-- file: NAME -->` on the line before a fenced block: the block is
//!   the file `NAME`, saved at that point of the page.
//! * `<!-- file: NAME = BASE`, lines of edits, then `-->`: `NAME` is the
//!   file `BASE` as last saved, edited. `N: TEXT` makes line `N` the line
//!   `TEXT`, `N-M: TEXT` makes lines `N` to `M` that one line, `delete N`
//!   and `delete N-M` remove lines, `append: TEXT` adds a last line; the
//!   numbers are `BASE`'s lines.
//! * A fenced block tagged `console` is a transcript: a line `$ COMMAND`
//!   is run, and the lines after it, up to the next `$ ` line or the end
//!   of the block, are what it prints (standard output, then standard
//!   error). A line `...` (indented or not) stands for any number of
//!   lines.

use std::ops::Range;
use std::path::Path;

/// Whether a shown line stands for lines the page leaves out: `...`,
/// indented like the lines around it or not.
fn is_elision(line: &str) -> bool {
    line.trim() == "..."
}

/// A page and its steps, in page order.
pub struct Page {
    lines: Vec<String>,
    /// The files and commands.
    pub steps: Vec<Step>,
}

/// One thing the reader does.
pub enum Step {
    /// Save a file.
    Save(Save),
    /// Run a command.
    Run(Command),
}

/// A file to save: its name and how to make its text.
pub struct Save {
    /// The page line (1-based) that names it.
    pub line: usize,
    /// The file's name, relative to the reader's folder.
    pub name: String,
    content: Content,
}

enum Content {
    Text(String),
    Edited { base: String, edits: Vec<Edit> },
}

/// One edit: lines `first..=last` (1-based) of the base, or none to add
/// after its end, become `with`.
struct Edit {
    line: usize,
    lines: Option<(usize, usize)>,
    with: Vec<String>,
}

/// A command and the output the page shows for it.
pub struct Command {
    /// The page line (1-based) of the `$ ` line.
    pub line: usize,
    /// The command, without the `$ `.
    pub text: String,
    indent: String,
    shown: Range<usize>,
}

impl Page {
    /// Reads the page at `path`; an error names the page line.
    pub fn read(path: &Path) -> Result<Page, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let lines: Vec<String> = text.lines().map(str::to_owned).collect();
        let at = |i: usize, what: &str| format!("{}:{}: {what}", path.display(), i + 1);
        let mut steps = Vec::new();
        let mut i = 0;
        while i < lines.len() {
            let trimmed = lines[i].trim_start();
            if let Some(rest) = trimmed.strip_prefix("<!-- file:") {
                if let Some(name) = rest.strip_suffix("-->") {
                    let (_, body, end) = fenced(&lines, i + 1).ok_or_else(|| at(i, "a fenced block must follow"))?;
                    steps.push(Step::Save(Save {
                        line: i + 1,
                        name: name.trim().to_owned(),
                        content: Content::Text(body.iter().map(|l| format!("{l}\n")).collect()),
                    }));
                    i = end;
                } else {
                    let (name, base) = rest
                        .split_once('=')
                        .ok_or_else(|| at(i, "expected `<!-- file: NAME -->` or `<!-- file: NAME = BASE`"))?;
                    let (start, mut edits) = (i, Vec::new());
                    let indent = &lines[i][..lines[i].len() - trimmed.len()];
                    i += 1;
                    while lines.get(i).map(|l| l.trim()) != Some("-->") {
                        let line = dedent(
                            lines.get(i).ok_or_else(|| at(i - 1, "the edits end without `-->`"))?,
                            indent,
                        );
                        edits.push(edit(&line).ok_or_else(|| at(i, &format!("not an edit: `{line}`")))?);
                        edits.last_mut().expect("just pushed").line = i + 1;
                        i += 1;
                    }
                    steps.push(Step::Save(Save {
                        line: start + 1,
                        name: name.trim().to_owned(),
                        content: Content::Edited {
                            base: base.trim().to_owned(),
                            edits,
                        },
                    }));
                    i += 1;
                }
            } else if trimmed.starts_with("```") {
                let (tag, body, end) = fenced(&lines, i).ok_or_else(|| at(i, "the block is not closed"))?;
                if tag == "console" {
                    steps.extend(
                        transcript(&lines, i, &body)
                            .map_err(|e| at(i, &e))?
                            .into_iter()
                            .map(Step::Run),
                    );
                }
                i = end;
            } else {
                i += 1;
            }
        }
        Ok(Page { lines, steps })
    }

    /// The page with the output shown for each command of `fixes`
    /// replaced by the lines given with it.
    pub fn rewritten(&self, fixes: &[(&Command, Vec<String>)]) -> String {
        let mut lines = self.lines.clone();
        let mut fixes: Vec<_> = fixes.iter().collect();
        fixes.sort_by_key(|(c, _)| std::cmp::Reverse(c.shown.start));
        for (c, new) in fixes {
            let new = new
                .iter()
                .cloned()
                .map(|l| if l.is_empty() { l } else { format!("{}{l}", c.indent) });
            lines.splice(c.shown.clone(), new);
        }
        lines.iter().map(|l| format!("{l}\n")).collect()
    }

    /// The lines the page shows as `c`'s output, without the block's indent.
    pub fn shown(&self, c: &Command) -> Vec<String> {
        self.lines[c.shown.clone()]
            .iter()
            .map(|l| dedent(l, &c.indent))
            .collect()
    }
}

impl Save {
    /// The file's text, reading the base of an edit from `dir`.
    pub fn text(&self, dir: &Path) -> Result<String, String> {
        match &self.content {
            Content::Text(t) => Ok(t.clone()),
            Content::Edited { base, edits } => {
                let old = std::fs::read_to_string(dir.join(base)).map_err(|e| format!("`{base}`: {e}"))?;
                let mut lines: Vec<String> = old.lines().map(str::to_owned).collect();
                let n = lines.len();
                let span = |e: &Edit| e.lines.map_or(n..n, |(first, last)| first.saturating_sub(1)..last);
                // From the bottom up, so that each edit's numbers are still the base's.
                let mut edits: Vec<&Edit> = edits.iter().collect();
                edits.sort_by_key(|e| std::cmp::Reverse(span(e).start));
                for e in edits {
                    if let Some((first, last)) = e.lines
                        && (first == 0 || last < first || last > n)
                    {
                        return Err(format!(
                            "the edit on page line {}: `{base}` has no lines {first} to {last}",
                            e.line
                        ));
                    }
                    lines.splice(span(e), e.with.iter().cloned());
                }
                Ok(lines.iter().map(|l| format!("{l}\n")).collect())
            }
        }
    }
}

impl Command {
    /// The page line (1-based) of the first line of output shown.
    pub fn first_shown_line(&self) -> usize {
        self.shown.start + 1
    }
}

/// Whether `printed` is what `shown` shows, `...` standing for any lines.
pub fn matches(shown: &[String], printed: &[String]) -> bool {
    match shown.split_first() {
        None => printed.is_empty(),
        Some((first, rest)) if is_elision(first) => (0..=printed.len()).any(|k| matches(rest, &printed[k..])),
        Some((first, rest)) => printed.first() == Some(first) && matches(rest, &printed[1..]),
    }
}

/// `printed` as a page that elides like `shown` shows it: with as many
/// first lines as `shown` has before its first `...`, and last lines after
/// its last, around one `...`; in full where that would not shorten it.
pub fn elided(shown: &[String], printed: &[String]) -> Vec<String> {
    let Some(first) = shown.iter().position(|l| is_elision(l)) else {
        return printed.to_vec();
    };
    let last = shown.iter().rposition(|l| is_elision(l)).expect("there is one");
    let tail = shown.len() - last - 1;
    if first + tail >= printed.len() {
        return printed.to_vec();
    }
    let mut out = printed[..first].to_vec();
    out.push(shown[first].clone());
    out.extend_from_slice(&printed[printed.len() - tail..]);
    out
}

/// A line diff of `shown` (page lines from `first_line`, 1-based) against
/// `printed`: ` ` for a line both have, `-` for one only the page shows,
/// `+` for one only the command printed, each with its page line.
pub fn diff(shown: &[String], printed: &[String], first_line: usize) -> String {
    let (n, m) = (shown.len(), printed.len());
    // lcs[i][j]: the longest common subsequence of shown[i..] and printed[j..].
    let mut lcs = vec![vec![0usize; m + 1]; n + 1];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            lcs[i][j] = if shown[i] == printed[j] {
                lcs[i + 1][j + 1] + 1
            } else {
                lcs[i + 1][j].max(lcs[i][j + 1])
            };
        }
    }
    let (mut i, mut j, mut out) = (0, 0, String::new());
    while i < n || j < m {
        if i < n && j < m && shown[i] == printed[j] {
            out += &format!("  {:>5} | {}\n", first_line + i, shown[i]);
            (i, j) = (i + 1, j + 1);
        } else if i < n && (j == m || lcs[i + 1][j] >= lcs[i][j + 1]) {
            out += &format!("- {:>5} | {}\n", first_line + i, shown[i]);
            i += 1;
        } else {
            out += &format!("+       | {}\n", printed[j]);
            j += 1;
        }
    }
    out
}

/// The fenced block opening at `lines[open]`: its tag, its lines (without
/// the fence's indent) and the index after its closing fence.
fn fenced(lines: &[String], open: usize) -> Option<(String, Vec<String>, usize)> {
    let line = lines.get(open)?;
    let indent = &line[..line.len() - line.trim_start().len()];
    let tag = line
        .trim_start()
        .strip_prefix("```")?
        .split_whitespace()
        .next()
        .unwrap_or("");
    let close = (open + 1..lines.len()).find(|&k| lines[k].trim() == "```")?;
    let body = lines[open + 1..close].iter().map(|l| dedent(l, indent)).collect();
    Some((tag.to_owned(), body, close + 1))
}

/// The commands of the console block opening at `lines[open]` with `body`.
fn transcript(lines: &[String], open: usize, body: &[String]) -> Result<Vec<Command>, String> {
    let line = &lines[open];
    let indent = line[..line.len() - line.trim_start().len()].to_owned();
    let mut commands: Vec<Command> = Vec::new();
    for (k, l) in body.iter().enumerate() {
        let at = open + 1 + k;
        if let Some(text) = l.strip_prefix("$ ") {
            commands.push(Command {
                line: at + 1,
                text: text.to_owned(),
                indent: indent.clone(),
                shown: at + 1..at + 1,
            });
        } else {
            let c = commands
                .last_mut()
                .ok_or_else(|| "a console block starts with a `$ ` line".to_owned())?;
            c.shown.end = at + 1;
        }
    }
    Ok(commands)
}

/// One line of edits: `N: TEXT`, `N-M: TEXT`, `delete N`, `delete N-M` or
/// `append: TEXT`.
fn edit(line: &str) -> Option<Edit> {
    let lines = |s: &str| -> Option<(usize, usize)> {
        let (a, b) = s.split_once('-').unwrap_or((s, s));
        Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
    };
    let (span, with) = if let Some(text) = line.strip_prefix("append: ") {
        (None, vec![text.to_owned()])
    } else if let Some(range) = line.strip_prefix("delete ") {
        (Some(lines(range)?), Vec::new())
    } else {
        let (range, text) = line.split_once(": ")?;
        (Some(lines(range)?), vec![text.to_owned()])
    };
    Some(Edit {
        line: 0,
        lines: span,
        with,
    })
}

/// `line` without the block's `indent` (a blank line may lack it).
fn dedent(line: &str, indent: &str) -> String {
    line.strip_prefix(indent).unwrap_or(line.trim_start()).to_owned()
}
