//! The README and the guide are run: every `ovoid` command they show is run
//! as a user would type it (in a fresh folder with the repository's decks),
//! and every output they quote is compared with what the command prints now.
//!
//! * A ```` ```console ```` block is a session: `$ CMD` lines are run, the
//!   lines after one are its output (standard output and error as they
//!   interleave). In a quoted line `…` stands for any text; a line that is
//!   only `…` for any number of lines. A command ending in `&` runs in the
//!   background, and the first line it prints (a port) stands for the one
//!   the text shows, in the later commands and outputs of the block.
//! * A ```` ```sh ```` block's `ovoid` lines (and `cargo run --release --`)
//!   are run and must succeed; lines that pipe or redirect into the user's
//!   home are not.
//! * A ```` ```text ```` block whose first line is `# NAME.deck` is saved as
//!   that file first, as the text asks the reader to.
//!
//! `OVOID_BLESS_DOCS=1` writes the outputs printed now into the text (for
//! quotes without `…`) instead of failing.

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use crate::util::repo;

const OVOID: &str = env!("CARGO_BIN_EXE_ovoid");

/// A fenced block: its language, its lines, and the line of the file its
/// first line is on (1-based).
#[derive(Debug)]
struct Block {
    lang: String,
    lines: Vec<String>,
    first_line: usize,
}

fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<Block> = None;
    for (i, line) in text.lines().enumerate() {
        match (line.trim_start().strip_prefix("```"), open.take()) {
            (Some(_), Some(b)) => out.push(b),
            (Some(lang), None) => {
                open = Some(Block {
                    lang: lang.trim().to_string(),
                    lines: Vec::new(),
                    first_line: i + 2,
                })
            }
            (None, Some(mut b)) => {
                b.lines.push(line.to_string());
                open = Some(b);
            }
            (None, None) => {}
        }
    }
    out
}

/// Shell words (plain, '…' and "…" quoting), or `None` for a line the test
/// does not run (a pipe, a redirection).
fn words(cmd: &str) -> Option<Vec<String>> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quote: Option<char> = None;
    let mut any = false;
    for c in cmd.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => cur.push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                any = true;
            }
            (None, '|' | '>' | '<' | ';') => return None,
            (None, c) if c.is_whitespace() => {
                if any || !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            (None, c) => cur.push(c),
        }
    }
    if any || !cur.is_empty() {
        out.push(cur);
    }
    Some(out)
}

/// The command line without a trailing `# comment`.
fn strip_comment(line: &str) -> &str {
    match line.find(" #") {
        Some(i) => line[..i].trim_end(),
        None => line.trim_end(),
    }
}

/// The `ovoid` arguments of a shown command, if it is one the test runs.
fn ovoid_args(line: &str) -> Option<Vec<String>> {
    let w = words(strip_comment(line))?;
    let rest = match w.first().map(String::as_str) {
        Some("ovoid") => &w[1..],
        Some("cargo") if w.get(1).is_some_and(|s| s == "run") => {
            let at = w.iter().position(|s| s == "--")?;
            &w[at + 1..]
        }
        _ => return None,
    };
    Some(rest.to_vec())
}

/// Whether the quoted `want` lines match the printed `got` lines.
fn matches(want: &[String], got: &[String]) -> bool {
    match want.split_first() {
        None => got.is_empty(),
        Some((w, rest)) if w.trim() == "…" => (0..=got.len()).any(|k| matches(rest, &got[k..])),
        Some((w, rest)) => got
            .split_first()
            .is_some_and(|(g, more)| line_matches(w, g) && matches(rest, more)),
    }
}

fn line_matches(want: &str, got: &str) -> bool {
    let (want, got) = (want.trim_end(), got.trim_end());
    let parts: Vec<&str> = want.split('…').collect();
    if parts.len() == 1 {
        return want == got;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !got.starts_with(first) || !got[first.len()..].ends_with(last) {
        return false;
    }
    let mut at = first.len();
    let end = got.len() - last.len();
    for p in &parts[1..parts.len() - 1] {
        match got[at..end].find(p) {
            Some(i) => at += i + p.len(),
            None => return false,
        }
    }
    true
}

/// A folder laid out as a reader's clone: the decks (and docs) reachable
/// by the paths the text uses.
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["decks", "docs", "devices"] {
        std::os::unix::fs::symlink(repo().join(name), dir.path().join(name)).expect("symlink");
    }
    dir
}

/// Run `args` in `dir`, standard output and error in one stream, as a
/// terminal shows them.
fn run(args: &[String], dir: &Path) -> (Option<i32>, Vec<String>) {
    let (mut reader, writer) = std::io::pipe().expect("pipe");
    let mut child = Command::new(OVOID)
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(writer.try_clone().expect("pipe"))
        .stderr(writer)
        .spawn()
        .expect("ovoid runs");
    let mut text = String::new();
    reader.read_to_string(&mut text).expect("output");
    let status = child.wait().expect("ovoid exits");
    (status.code(), text.lines().map(str::to_string).collect())
}

/// A command of a session left running (`… &`), stopped at the end of it,
/// and the lines it has printed (a simulated device prints its port, and
/// again when it is plugged back in after an unplug).
struct Background {
    child: Child,
    lines: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

impl Background {
    fn spawn(args: &[String], dir: &Path) -> Background {
        let mut child = Command::new(OVOID)
            .args(args)
            .current_dir(dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("ovoid runs");
        let out = BufReader::new(child.stdout.take().expect("stdout"));
        let lines = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let l = lines.clone();
        std::thread::spawn(move || {
            for line in out.lines().map_while(Result::ok) {
                l.lock().unwrap().push(line.trim().to_string());
            }
        });
        Background { child, lines }
    }

    /// Wait (a while) until it has printed more than `n` lines; the last.
    fn line_after(&self, n: usize) -> Option<String> {
        let t0 = std::time::Instant::now();
        while t0.elapsed() < std::time::Duration::from_secs(15) {
            let l = self.lines.lock().unwrap();
            if l.len() > n {
                return l.last().cloned();
            }
            drop(l);
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        None
    }

    fn printed(&self) -> usize {
        self.lines.lock().unwrap().len()
    }
}

impl Drop for Background {
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["-INT", &self.child.id().to_string()])
            .status();
        let _ = self.child.wait();
    }
}

/// What one document's commands did: failures in words, and the text with
/// the outputs of now written in (for blessing).
fn check_document(path: &Path) -> (Vec<String>, String) {
    let text = std::fs::read_to_string(path).expect("document");
    let name = path
        .strip_prefix(repo())
        .unwrap_or(path)
        .display()
        .to_string();
    let dir = workdir();
    let mut failures = Vec::new();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    // Replacements of quoted lines (0-based line range) for blessing, applied
    // from the end.
    let mut bless: Vec<(usize, usize, Vec<String>)> = Vec::new();
    let all = blocks(&text);
    // Decks the text asks the reader to save, first.
    for b in &all {
        if b.lang == "text"
            && let Some(file) = b.lines.first().and_then(|l| l.strip_prefix("# "))
            && file.ends_with(".deck")
            && !file.contains(' ')
        {
            std::fs::write(dir.path().join(file), b.lines.join("\n") + "\n").expect("save deck");
        }
    }
    for b in &all {
        match b.lang.as_str() {
            "sh" => {
                for (i, line) in b.lines.iter().enumerate() {
                    let Some(args) = ovoid_args(line) else {
                        continue;
                    };
                    if args.iter().any(|a| a.contains('~')) {
                        continue;
                    }
                    let (code, out) = run(&args, dir.path());
                    if code != Some(0) {
                        failures.push(format!(
                            "{name}:{}: `{}` exited {code:?}:\n{}",
                            b.first_line + i,
                            line.trim(),
                            out.join("\n")
                        ));
                    }
                }
            }
            "console" => {
                let mut background: Vec<Background> = Vec::new();
                // Lines each had printed before the last command, and
                // whether that command lost its device.
                let mut seen: Vec<usize> = Vec::new();
                let mut lost = false;
                // (as the text shows it, as it is now)
                let mut ports: Vec<(String, String)> = Vec::new();
                let mut i = 0;
                while i < b.lines.len() {
                    let Some(cmd) = b.lines[i].strip_prefix("$ ") else {
                        i += 1;
                        continue;
                    };
                    let start = i + 1;
                    let mut end = start;
                    while end < b.lines.len() && !b.lines[end].starts_with("$ ") {
                        end += 1;
                    }
                    let want = &b.lines[start..end];
                    let mut cmd = cmd.to_string();
                    for (shown, now) in &ports {
                        cmd = cmd.replace(shown, now);
                    }
                    let at = b.first_line + i;
                    let background_run = cmd.trim_end().ends_with('&');
                    let Some(args) = ovoid_args(cmd.trim_end().trim_end_matches('&')) else {
                        failures.push(format!(
                            "{name}:{at}: `{cmd}` is not a command this test runs"
                        ));
                        i = end;
                        continue;
                    };
                    if background_run {
                        let bg = Background::spawn(&args, dir.path());
                        let first = bg.line_after(0).unwrap_or_default();
                        if let Some(shown) = want.first() {
                            ports.push((shown.trim().to_string(), first));
                        }
                        background.push(bg);
                        i = end;
                        continue;
                    }
                    // After an unplug the device is back a moment later and
                    // says where: wait for it, as a user would.
                    if lost {
                        for (k, bg) in background.iter().enumerate() {
                            if let Some(now) = bg.line_after(seen[k])
                                && let Some(p) = ports.get_mut(k)
                            {
                                cmd = cmd.replace(&p.1, &now);
                                p.1 = now;
                            }
                        }
                        lost = false;
                    }
                    seen = background.iter().map(Background::printed).collect();
                    let Some(args) = ovoid_args(cmd.trim_end()) else {
                        i = end;
                        continue;
                    };
                    let (code, got) = run(&args, dir.path());
                    lost = got.iter().any(|l| l.contains("lost the connection"));
                    let got: Vec<String> = got
                        .into_iter()
                        .map(|mut l| {
                            for (shown, now) in &ports {
                                l = l.replace(now, shown);
                            }
                            l
                        })
                        .collect();
                    let fails = want.iter().any(|l| l.contains("error:"));
                    if !matches(want, &got) || (code == Some(0)) == fails {
                        failures.push(format!(
                            "{name}:{at}: `{cmd}` (exit {code:?}) prints now:\n{}\nthe text quotes:\n{}",
                            got.join("\n"),
                            want.join("\n")
                        ));
                        if !want.iter().any(|l| l.contains('…')) {
                            let from = b.first_line - 1 + start;
                            bless.push((from, from + want.len(), got.clone()));
                        }
                    }
                    i = end;
                }
            }
            _ => {}
        }
    }
    for (from, to, new) in bless.into_iter().rev() {
        lines.splice(from..to, new);
    }
    (failures, lines.join("\n") + "\n")
}

fn check_and_maybe_bless(doc: PathBuf) {
    let (failures, blessed) = check_document(&doc);
    if failures.is_empty() {
        return;
    }
    if std::env::var_os("OVOID_BLESS_DOCS").is_some() {
        std::fs::write(&doc, blessed).expect("bless");
        eprintln!("{} rewritten with the outputs of now", doc.display());
        return;
    }
    panic!(
        "{} failure(s) in {} (OVOID_BLESS_DOCS=1 writes the outputs of now in):\n\n{}",
        failures.len(),
        doc.display(),
        failures.join("\n\n")
    );
}

#[test]
fn the_guide_runs_as_written() {
    check_and_maybe_bless(repo().join("docs/guide.md"));
}

#[test]
fn the_readme_runs_as_written() {
    check_and_maybe_bless(repo().join("README.md"));
}

#[test]
fn quoted_output_matches_with_ellipses() {
    let l = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert!(matches(&l(&["a", "…", "d"]), &l(&["a", "b", "c", "d"])));
    assert!(matches(&l(&["a", "…"]), &l(&["a"])));
    assert!(!matches(&l(&["a", "d"]), &l(&["a", "b", "d"])));
    assert!(line_matches(
        "plotted 20 strokes in … s",
        "plotted 20 strokes in 0.6 s"
    ));
    assert!(!line_matches(
        "plotted 20 strokes in … s",
        "plotted 21 strokes in 0.6 s"
    ));
    assert!(line_matches(
        "  … of 20 strokes; …",
        "  18 of 20 strokes; journal"
    ));
    assert_eq!(
        words("ovoid a 'b c' \"d\""),
        Some(l(&["ovoid", "a", "b c", "d"]))
    );
    assert_eq!(words("ovoid man | man -l -"), None);
    assert_eq!(
        ovoid_args("cargo run --release -- render decks/walk.deck -o out/walk   # comment"),
        Some(l(&["render", "decks/walk.deck", "-o", "out/walk"]))
    );
}
