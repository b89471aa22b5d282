//! The README and the pages under `docs/`: every relative link between them reaches a file and,
//! with a `#fragment`, a heading there; the README stays a first screen.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The Markdown files at the repository root and under `docs/`.
fn markdown_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in [root.to_path_buf(), root.join("docs")] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "md") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The lines outside fenced code blocks.
fn prose(text: &str) -> Vec<&str> {
    let mut fenced = false;
    text.lines()
        .filter(|line| {
            if line.trim_start().starts_with("```") {
                fenced = !fenced;
                return false;
            }
            !fenced
        })
        .collect()
}

/// The anchors GitHub gives a file's headings: lower case, letters, digits, `-` and `_` kept,
/// spaces to `-`, everything else dropped; a repeated heading gets `-1`, `-2`, ….
fn anchors(text: &str) -> Vec<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    prose(text)
        .into_iter()
        .filter(|line| line.starts_with('#'))
        .map(|line| {
            let slug: String = line
                .trim_start_matches('#')
                .trim()
                .to_lowercase()
                .chars()
                .filter_map(|c| match c {
                    ' ' => Some('-'),
                    c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
                    _ => None,
                })
                .collect();
            let count = seen.entry(slug.clone()).or_insert(0);
            let anchor = match *count {
                0 => slug,
                n => format!("{slug}-{n}"),
            };
            *count += 1;
            anchor
        })
        .collect()
}

/// The targets of a file's Markdown links and images, outside code.
fn link_targets(text: &str) -> Vec<String> {
    let mut targets = Vec::new();
    for line in prose(text) {
        let mut rest = line;
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            targets.push(after[..end].to_string());
            rest = &after[end..];
        }
    }
    targets
}

#[test]
fn every_relative_link_in_the_docs_reaches_its_file_and_heading() {
    let mut checked = 0;
    for file in markdown_files() {
        let text = std::fs::read_to_string(&file).unwrap();
        for target in link_targets(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (path, fragment) = match target.split_once('#') {
                Some((path, fragment)) => (path, Some(fragment)),
                None => (target.as_str(), None),
            };
            let linked = if path.is_empty() {
                file.clone()
            } else {
                file.parent().unwrap().join(path)
            };
            assert!(
                linked.exists(),
                "{}: {target} does not exist",
                file.display()
            );
            if let Some(fragment) = fragment {
                let linked_text = std::fs::read_to_string(&linked).unwrap();
                assert!(
                    anchors(&linked_text).iter().any(|a| a == fragment),
                    "{}: {target} names no heading of {}",
                    file.display(),
                    linked.display()
                );
            }
            checked += 1;
        }
    }
    // The README links to each page under docs/ it hands its detail to.
    let readme = crate::helpers::doc("README.md");
    for page in ["docs/api.md", "docs/operations.md", "docs/validation.md"] {
        assert!(
            readme.contains(&format!("]({page}")),
            "the README links to {page}"
        );
    }
    assert!(checked >= 20, "{checked} links");
}

#[test]
fn the_readme_stays_a_first_screen() {
    // What it is, how to run and test it, one request and its answer, the endpoints and
    // pointers: the rest lives under docs/.
    let bytes = crate::helpers::doc("README.md").len();
    assert!(bytes < 15_000, "README.md is {bytes} bytes");
}

/// The examples that call a running service name its port once, `PORT=${PORT:-8080}`, and use
/// `$PORT` everywhere else: a reader on another port changes one line.
#[test]
fn the_examples_use_the_port_variable() {
    for page in ["README.md", "docs/api.md"] {
        let text = crate::helpers::doc(page);
        let definitions = text
            .lines()
            .filter(|line| line.trim() == "PORT=${PORT:-8080}")
            .count();
        assert_eq!(definitions, 1, "{page} defines PORT {definitions} times");
        for line in text.lines() {
            let hard_coded = line.contains("localhost:8080") || line.contains("127.0.0.1:8080");
            // The one line that says where `cargo run` serves by default.
            let the_default = line.starts_with("cargo run --release") && line.contains('#');
            assert!(!hard_coded || the_default, "{page}: {line}");
            if line.trim_start().starts_with("curl ") {
                assert!(line.contains("$PORT"), "{page}: {line}");
            }
        }
    }
}

/// The README's endpoint table names each path as the OpenAPI document does (`{slug}`, not a
/// name of its own); the routes outside the document are the page, Swagger UI and the document.
#[test]
fn the_readme_names_the_endpoints_as_the_openapi_document_does() {
    let document: serde_json::Value =
        serde_json::from_str(include_str!("../../openapi/openapi.json")).unwrap();
    let paths = document["paths"].as_object().unwrap();
    let readme = crate::helpers::doc("README.md");
    let mut checked = 0;
    for row in readme
        .lines()
        .filter(|l| l.starts_with("| `GET ") || l.starts_with("| `POST "))
    {
        let first_cell = row.split('|').nth(1).unwrap();
        for named in first_cell
            .split('`')
            .filter(|s| s.starts_with("GET ") || s.starts_with("POST "))
        {
            let (method, path) = named.split_once(' ').unwrap();
            if ["/", "/docs", "/openapi.json"].contains(&path) {
                continue;
            }
            assert!(
                paths
                    .get(path)
                    .is_some_and(|item| item.get(method.to_lowercase()).is_some()),
                "README names {method} {path}, which the OpenAPI document does not have"
            );
            checked += 1;
        }
    }
    assert!(checked >= 15, "{checked} endpoints");
}

/// The licences `Cargo.toml` declares (`MIT OR Apache-2.0`) are shipped, and the README links
/// them and the changelog.
#[test]
fn the_declared_licences_are_shipped() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    assert!(manifest.contains("license = \"MIT OR Apache-2.0\""));
    let mit = std::fs::read_to_string(root.join("LICENSE-MIT")).unwrap();
    assert!(mit.contains("Permission is hereby granted, free of charge"));
    let apache = std::fs::read_to_string(root.join("LICENSE-APACHE")).unwrap();
    assert!(apache.contains("Apache License") && apache.contains("Version 2.0, January 2004"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    for linked in ["(LICENSE-MIT)", "(LICENSE-APACHE)", "(CHANGELOG.md)"] {
        assert!(readme.contains(linked), "the README links {linked}");
    }
}
