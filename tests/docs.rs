//! `docs/tutorial.md` and `docs/autolev.md` run as written: every file a
//! page has the reader save is saved, every command of its `console`
//! blocks is run in that order, and each prints exactly what the page
//! shows after it (the conventions are in `support/transcript.rs` and at
//! the top of the tutorial). A difference fails with a diff naming the
//! page's lines; `UPDATE_DOCS=1` rewrites the pages from what the commands
//! print instead.

mod common;

#[path = "support/transcript.rs"]
mod transcript;

use std::path::Path;
use transcript::{Command, Page, Step, diff, elided, matches};

/// The commands a page may run, with the exit code of the last `kane`.
struct Session {
    last_code: Option<i32>,
}

impl Session {
    /// What `c` prints, as lines; an unknown command is an error.
    fn run(&mut self, c: &Command) -> Result<Vec<String>, String> {
        let words = words(&c.text).ok_or("an unclosed quote")?;
        let words: Vec<&str> = words.iter().map(String::as_str).collect();
        let text = match words.as_slice() {
            ["kane", args @ ..] => {
                let (code, out, err) = common::kane(args);
                self.last_code = Some(code);
                out + &err
            }
            ["echo", "$?"] => format!("{}\n", self.last_code.ok_or("no command ran before `echo $?`")?),
            ["head", n, file] => {
                let n: usize = n
                    .strip_prefix('-')
                    .and_then(|n| n.parse().ok())
                    .ok_or("`head -N FILE`")?;
                let text = std::fs::read_to_string(file).map_err(|e| format!("{file}: {e}"))?;
                text.lines().take(n).map(|l| format!("{l}\n")).collect()
            }
            _ => return Err("not a command the page may run (`kane ...`, `echo $?`, `head -N FILE`)".into()),
        };
        Ok(text.lines().map(str::to_owned).collect())
    }
}

/// `text` split into words as a shell would, with '…' and "…" quoting.
fn words(text: &str) -> Option<Vec<String>> {
    let (mut words, mut word, mut quote, mut in_word) = (Vec::new(), String::new(), None, false);
    for ch in text.chars() {
        match (quote, ch) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.push(c),
            (None, '\'' | '"') => (quote, in_word) = (Some(ch), true),
            (None, c) if c.is_whitespace() => {
                if in_word {
                    words.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            (None, c) => {
                word.push(c);
                in_word = true;
            }
        }
    }
    if in_word {
        words.push(word);
    }
    quote.is_none().then_some(words)
}

/// The pages whose commands are run: the tutorial, and the page for
/// AUTOLEV users (its translated example).
const PAGES: [&str; 2] = ["docs/tutorial.md", "docs/autolev.md"];

/// Runs the page `name` (relative to the package) in a scratch folder of
/// its own: what differs, as a report, and the commands to rewrite with
/// their new output.
fn run_page(name: &str) -> (Page, String, Vec<(usize, Vec<String>)>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    let page = Page::read(&path).unwrap_or_else(|e| panic!("{e}"));
    let dir = std::env::temp_dir().join(format!("kane-docs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    // The page's commands name files relative to the reader's folder, and
    // `kane` prints paths as it was given them: run them from a folder of
    // their own. No other test of this binary depends on the folder.
    std::env::set_current_dir(&dir).expect("enters the scratch folder");
    let mut session = Session { last_code: None };
    let (mut report, mut stale) = (String::new(), Vec::new());
    for (k, step) in page.steps.iter().enumerate() {
        match step {
            Step::Save(s) => {
                let text = s.text(&dir).unwrap_or_else(|e| panic!("{name}:{}: {e}", s.line));
                std::fs::write(&s.name, text).expect("saves the file");
            }
            Step::Run(c) => {
                let printed = session
                    .run(c)
                    .unwrap_or_else(|e| panic!("{name}:{}: `{}`: {e}", c.line, c.text));
                let shown = page.shown(c);
                if !matches(&shown, &printed) {
                    let new = elided(&shown, &printed);
                    report += &format!(
                        "{name}:{}: `{}` prints other than the page shows (- page, + printed):\n{}\n",
                        c.line,
                        c.text,
                        diff(&shown, &new, c.first_shown_line())
                    );
                    stale.push((k, new));
                }
            }
        }
    }
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).expect("leaves the scratch folder");
    let _ = std::fs::remove_dir_all(&dir);
    (page, report, stale)
}

#[test]
fn every_command_of_the_pages_prints_what_they_show() {
    // One test for all pages: they share the process's current folder.
    let update = std::env::var_os("UPDATE_DOCS").is_some_and(|v| v == "1");
    let mut failed = String::new();
    for name in PAGES {
        let (page, report, stale) = run_page(name);
        if stale.is_empty() {
            continue;
        }
        if update {
            let fixes: Vec<(&Command, Vec<String>)> = stale
                .into_iter()
                .map(|(k, new)| match &page.steps[k] {
                    Step::Run(c) => (c, new),
                    Step::Save(_) => unreachable!("only commands are stale"),
                })
                .collect();
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
            kane_runtime::fs::replace_file(&path, &page.rewritten(&fixes)).expect("rewrites the page");
            eprintln!("rewrote {name}:\n{report}");
        } else {
            failed += &report;
        }
    }
    assert!(
        failed.is_empty(),
        "{failed}run with UPDATE_DOCS=1 to rewrite the pages from what the commands print"
    );
}

/// Lines from string slices.
fn lines(ls: &[&str]) -> Vec<String> {
    ls.iter().map(|l| (*l).to_owned()).collect()
}

#[test]
fn an_elision_stands_for_any_lines_and_is_kept_on_rewriting() {
    let shown = lines(&["a", "...", "z"]);
    assert!(matches(&shown, &lines(&["a", "z"])));
    assert!(matches(&shown, &lines(&["a", "b", "c", "z"])));
    assert!(!matches(&shown, &lines(&["a", "b"])));
    assert!(!matches(&lines(&["a"]), &lines(&["a", "b"])));
    assert_eq!(elided(&shown, &lines(&["A", "b", "c", "Z"])), ["A", "...", "Z"]);
    assert_eq!(elided(&shown, &lines(&["A", "Z"])), ["A", "Z"], "nothing to leave out");
    assert_eq!(elided(&lines(&["a"]), &lines(&["A", "B"])), ["A", "B"]);
    let indented = lines(&["a", "  ...", "y", "z"]);
    assert!(
        matches(&indented, &lines(&["a", "b", "y", "z"])),
        "an indented `...` elides too"
    );
    assert_eq!(
        elided(&indented, &lines(&["A", "b", "c", "Y", "Z"])),
        ["A", "  ...", "Y", "Z"]
    );
}

#[test]
fn a_diff_names_the_page_lines() {
    let d = diff(&lines(&["a", "b", "c"]), &lines(&["a", "B", "c"]), 40);
    assert_eq!(d, "     40 | a\n-    41 | b\n+       | B\n     42 | c\n");
}

#[test]
fn a_page_saves_edits_runs_and_rewrites() {
    let dir = std::env::temp_dir().join(format!("kane-transcript-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let page = dir.join("page.md");
    let text = "Save this:\n\n<!-- file: a.txt -->\n```text\none\ntwo\nthree\n```\n\n<!-- file: b.txt = a.txt\n1: ONE\ndelete 2\nappend: four\n-->\n\n  ```console\n  $ echo $?\n  0\n  $ head -1 b.txt\n  old\n  ```\n";
    std::fs::write(&page, text).expect("writes the page");
    let p = Page::read(&page).expect("a page");
    let (saves, runs): (Vec<_>, Vec<_>) = p.steps.iter().partition(|s| matches!(s, Step::Save(_)));
    assert_eq!((saves.len(), runs.len()), (2, 2));
    let (Step::Save(a), Step::Save(b)) = (saves[0], saves[1]) else {
        unreachable!()
    };
    assert_eq!((a.line, a.name.as_str(), b.line), (3, "a.txt", 10));
    std::fs::write(dir.join("a.txt"), a.text(&dir).expect("a text")).expect("saves");
    assert_eq!(b.text(&dir).expect("edits apply"), "ONE\nthree\nfour\n");
    let Step::Run(head) = runs[1] else { unreachable!() };
    assert_eq!((head.line, head.text.as_str()), (19, "head -1 b.txt"));
    assert_eq!(p.shown(head), ["old"]);
    let new = p.rewritten(&[(head, lines(&["ONE", "", "x"]))]);
    assert_eq!(new, text.replace("  old\n", "  ONE\n\n  x\n"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_edit_or_an_unknown_command_is_an_error_naming_the_line() {
    let dir = std::env::temp_dir().join(format!("kane-transcript-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let page = dir.join("page.md");
    let text = "<!-- file: b.txt = a.txt\ndelete 2-9\n-->\n```console\n$ ls -l\n```\n<!-- file: c.txt = b.txt\n";
    std::fs::write(&page, text).expect("writes the page");
    let e = Page::read(&page).err().expect("an unclosed edit");
    assert!(e.ends_with("page.md:7: the edits end without `-->`"), "{e}");
    std::fs::write(&page, &text[..text.len() - "<!-- file: c.txt = b.txt\n".len()]).expect("writes the page");
    let p = Page::read(&page).expect("a page");
    let [Step::Save(b), Step::Run(ls)] = &p.steps[..] else {
        panic!("a save and a command")
    };
    std::fs::write(dir.join("a.txt"), "one\ntwo\n").expect("saves");
    let e = b.text(&dir).expect_err("a.txt has 2 lines");
    assert_eq!(e, "the edit on page line 2: `a.txt` has no lines 2 to 9");
    let e = Session { last_code: None }
        .run(ls)
        .expect_err("not a command a page may run");
    assert!(e.starts_with("not a command the page may run"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn words_split_as_a_shell_splits_them() {
    let w = words("kane simulate p.kane --stop-when 'q<0' --set \"a b\"=1 ''").expect("closed quotes");
    assert_eq!(
        w,
        ["kane", "simulate", "p.kane", "--stop-when", "q<0", "--set", "a b=1", ""]
    );
    assert_eq!(words("echo 'open"), None);
}
