//! Every shell example of README.md and docs/ runs against a spawned service, and what the docs
//! show it printing is what it prints: a change of numbers fails here until the docs are
//! regenerated.
//!
//! In a ```` ```sh ```` block, the lines starting with `#` after a command are its output; an
//! output block (```` ```text ```` or ```` ```json ````) introduced by an HTML comment holding
//! the word "output" is the output of the shell block before it. `…` in a shown line stands for
//! any text (the digits of a number cut short, an id); a shown line of `…` alone for any further
//! lines. The commands run in bash from a scratch directory that sees the repository's
//! `examples/`, with `$PORT` the service's port, `cargo run --release --` the test build of the
//! binary, `curl` failing on an HTTP error, and (as root) Chromium without its sandbox. `cargo run --release` (serving) and
//! `cargo test --release` are the README's two commands, which this suite is; a command
//! needing a program not installed here (chromium, rfc8785 for Python) is skipped, saying so.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::helpers::spawn_app;

/// One fenced block of a markdown file.
struct Block {
    file: String,
    /// Line of its opening fence.
    line: usize,
    language: String,
    lines: Vec<String>,
    /// The HTML comment on the line before its fence (blank lines skipped), if any.
    comment: Option<String>,
    /// The fence's indent (a block in a list item), taken off every line.
    indent: usize,
}

fn blocks(file: &str, text: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut open: Option<Block> = None;
    let mut last_comment: Option<String> = None;
    for (index, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if let Some(block) = &mut open {
            if trimmed.starts_with("```") {
                blocks.push(open.take().unwrap());
            } else {
                let indent = line.len() - trimmed.len();
                let line = if indent >= block.indent {
                    &line[block.indent..]
                } else {
                    trimmed
                };
                block.lines.push(line.to_string());
            }
            continue;
        }
        if let Some(language) = trimmed.strip_prefix("```") {
            open = Some(Block {
                file: file.to_string(),
                line: index + 1,
                language: language.trim().to_string(),
                lines: Vec::new(),
                comment: last_comment.take(),
                indent: line.len() - trimmed.len(),
            });
        } else if trimmed.starts_with("<!--") {
            last_comment = Some(trimmed.to_string());
        } else if !trimmed.is_empty() {
            last_comment = None;
        }
    }
    blocks
}

/// A command of a shell block and the output shown after it.
struct Example {
    at: String,
    command: String,
    shown: Vec<String>,
}

/// The commands of a shell block, each with the `#` lines that follow it; a comment before any
/// command is no output.
fn examples(block: &Block) -> Vec<Example> {
    let mut examples: Vec<Example> = Vec::new();
    let mut shown_since_command = false;
    for (offset, line) in block.lines.iter().enumerate() {
        let trimmed = line.trim_start();
        if let Some(output) = trimmed.strip_prefix('#') {
            if let Some(example) = examples.last_mut() {
                example
                    .shown
                    .push(output.strip_prefix(' ').unwrap_or(output).to_string());
                shown_since_command = true;
            }
            continue;
        }
        let continues = examples
            .last()
            .is_some_and(|e| !shown_since_command && continues_command(&e.command));
        if continues || (!shown_since_command && !examples.is_empty() && trimmed.is_empty()) {
            let example = examples.last_mut().unwrap();
            example.command.push('\n');
            example.command.push_str(line);
        } else if !trimmed.is_empty() {
            examples.push(Example {
                at: format!("{}:{}", block.file, block.line + 1 + offset),
                command: line.to_string(),
                shown: Vec::new(),
            });
            shown_since_command = false;
        }
    }
    examples
}

/// Whether a command goes on at the next line: a trailing backslash or pipe, or an open quote.
fn continues_command(command: &str) -> bool {
    let last = command.lines().last().unwrap_or_default();
    let code = last.split(" #").next().unwrap_or_default().trim_end();
    let quotes = |q: char| command.chars().filter(|&c| c == q).count() % 2 == 1;
    code.ends_with('\\') || code.ends_with('|') || quotes('\'')
}

/// Whether a shown line matches a printed one: literally, `…` standing for any text.
fn matches(shown: &str, printed: &str) -> bool {
    let parts: Vec<&str> = shown.split('…').collect();
    if parts.len() == 1 {
        return shown == printed;
    }
    let mut rest = printed;
    for (i, part) in parts.iter().enumerate() {
        if i == 0 {
            let Some(after) = rest.strip_prefix(part) else {
                return false;
            };
            rest = after;
        } else if i == parts.len() - 1 {
            return rest.ends_with(part);
        } else {
            let Some(at) = rest.find(part) else {
                return false;
            };
            rest = &rest[at + part.len()..];
        }
    }
    true
}

/// Whether the shown lines are what was printed (a last shown `…` alone: any further lines).
fn output_matches(shown: &[String], printed: &str) -> Result<(), String> {
    let printed: Vec<&str> = printed.lines().collect();
    let open_end = shown.last().is_some_and(|l| l.trim() == "…");
    let shown = if open_end {
        &shown[..shown.len() - 1]
    } else {
        shown
    };
    if printed.len() < shown.len() || (!open_end && printed.len() != shown.len()) {
        return Err(format!(
            "{} lines shown, {} printed",
            shown.len(),
            printed.len()
        ));
    }
    for (i, (s, p)) in shown.iter().zip(&printed).enumerate() {
        if !matches(s, p) {
            return Err(format!("line {}: shown\n  {s}\nprinted\n  {p}", i + 1));
        }
    }
    Ok(())
}

/// Why a command cannot run here, if it cannot.
fn missing_program(command: &str) -> Option<&'static str> {
    let has = |program: &str| {
        Command::new("sh")
            .args(["-c", &format!("command -v {program}")])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if command.contains("chromium") && !has("chromium") {
        return Some("chromium");
    }
    if command.contains("rfc8785")
        && !Command::new("python3")
            .args(["-c", "import rfc8785"])
            .output()
            .is_ok_and(|o| o.status.success())
    {
        return Some("python3 with rfc8785");
    }
    if command.contains("jq ") && !has("jq") {
        return Some("jq");
    }
    None
}

/// The README's own two commands: this suite, and a server of its own.
fn is_the_readmes_command(command: &str) -> bool {
    let code = command.split('#').next().unwrap_or_default().trim();
    code == "cargo run --release" || code.starts_with("cargo test") || code.starts_with("PORT=")
}

/// A scratch directory that sees the repository's `examples/`.
fn scratch() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::os::unix::fs::symlink(root.join("examples"), dir.path().join("examples")).unwrap();
    dir
}

/// What each command printed, in order: one bash process runs them all (a command may use what
/// an earlier one set), within [`BLOCK_TIMEOUT_S`].
fn run_block(commands: &[String], port: u16, dir: &Path) -> Result<Vec<String>, String> {
    let binary = env!("CARGO_BIN_EXE_tvi-service");
    let mut script =
        String::from("set -eo pipefail\ncurl() { command curl --fail-with-body \"$@\"; }\n");
    // Chromium refuses to run as root without it (CI runs as root); a user's does not.
    let root = nix_is_root();
    for command in commands {
        let mut command = command.replace("cargo run --release --", &format!("\"{binary}\""));
        if root {
            command = command.replace("chromium --headless", "chromium --headless --no-sandbox");
        }
        script.push_str(&command);
        script.push_str(&format!("\necho {END_OF_COMMAND}\n"));
    }
    let output = Command::new("timeout")
        .args([&BLOCK_TIMEOUT_S.to_string(), "bash", "-c", &script])
        .current_dir(dir)
        .env("PORT", port.to_string())
        .output()
        .map_err(|e| e.to_string())?;
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let printed: Vec<String> = stdout
        .split(&format!("{END_OF_COMMAND}\n"))
        .map(String::from)
        .collect();
    if output.status.success() {
        Ok(printed)
    } else {
        Err(format!(
            "exit {:?} in command {} of the block\nstdout: {}\nstderr: {}",
            output.status.code(),
            printed.len(),
            printed.last().map_or("", String::as_str),
            String::from_utf8_lossy(&output.stderr)
        ))
    }
}

/// What the runner prints after each command, to tell their outputs apart.
const END_OF_COMMAND: &str = "@@end-of-doc-example@@";

/// A block that has not ended by then is stopped: a guard against a hang (a loop waiting for a
/// job that never ends), far above what the slowest block takes on a busy machine, not a
/// bound on how long a computation may take.
const BLOCK_TIMEOUT_S: u32 = 900;

fn nix_is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

fn markdown_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// Whether a shell block is one of the service's examples: it calls the service or reads the
/// example files (not deployment's, which need a container engine or a cluster:
/// docs/operations.md).
fn runs_here(block: &Block) -> bool {
    block.language == "sh"
        && block.lines.iter().any(|l| {
            l.contains("$PORT") || l.contains("cargo run --release --") || l.contains(" examples/")
        })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_shell_example_in_the_docs_prints_what_the_docs_show() {
    let app = spawn_app().await;
    let port: u16 = app
        .url("/")
        .rsplit(':')
        .next()
        .and_then(|p| p.trim_end_matches('/').parse().ok())
        .expect("the test service's port");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut failures = Vec::new();
    let mut ran = 0;
    for path in markdown_files() {
        let name = path.strip_prefix(root).unwrap().display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        let blocks = blocks(&name, &text);
        for (index, block) in blocks.iter().enumerate() {
            if !runs_here(block) {
                continue;
            }
            // The output block after it, if the docs mark one as its output.
            let output_block = blocks.get(index + 1).filter(|next| {
                ["text", "json"].contains(&next.language.as_str())
                    && next
                        .comment
                        .as_deref()
                        .is_some_and(|c| c.contains("output"))
            });
            let dir = scratch();
            let examples: Vec<Example> = examples(block)
                .into_iter()
                .filter(|e| !is_the_readmes_command(&e.command))
                .filter(|e| match missing_program(&e.command) {
                    Some(program) => {
                        eprintln!("SKIPPED {}: needs {program}", e.at);
                        false
                    }
                    None => true,
                })
                .collect();
            if examples.is_empty() {
                continue;
            }
            let last = examples.len() - 1;
            let commands: Vec<String> = examples.iter().map(|e| e.command.clone()).collect();
            let dir_path = dir.path().to_path_buf();
            let printed =
                tokio::task::spawn_blocking(move || run_block(&commands, port, &dir_path))
                    .await
                    .unwrap();
            ran += examples.len();
            let printed = match printed {
                Ok(printed) => printed,
                Err(error) => {
                    failures.push(format!("{}: failed: {error}", examples[0].at));
                    continue;
                }
            };
            for (i, example) in examples.iter().enumerate() {
                let shown: Vec<String> = match output_block {
                    Some(output) if i == last && example.shown.is_empty() => output.lines.clone(),
                    _ => example.shown.clone(),
                };
                if shown.is_empty() {
                    continue;
                }
                if let Err(difference) = output_matches(&shown, &printed[i]) {
                    failures.push(format!("{}: {difference}", example.at));
                }
            }
        }
    }
    assert!(ran >= 20, "only {ran} examples ran");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn shown_output_matches_with_ellipses_for_what_varies() {
    assert!(matches("-139.59…", "-139.5912"));
    assert!(!matches("-139.59…", "-139.61"));
    assert!(matches("location: /jobs/…", "location: /jobs/5640b57c"));
    assert!(matches("{\"a\":1.2…,\"b\":…}", "{\"a\":1.25,\"b\":[1,2]}"));
    assert!(!matches("{\"a\":1}", "{\"a\":2}"));
    let shown = ["a".to_string(), "…".to_string()];
    assert!(output_matches(&shown, "a\nb\nc\n").is_ok());
    assert!(output_matches(&shown[..1], "a\nb\n").is_err());
}
