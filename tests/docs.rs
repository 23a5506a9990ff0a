//! The README and the manual in docs/ stay true: every command's `--help` works and
//! is in the README's command table, every relative link (and its #anchor) in
//! README.md and docs/*.md resolves, and every docs/*.md a source file or help
//! text names exists.
mod common;

use common::{lindblad, ok, text};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn help(args: &[&str]) -> String {
    let out = lindblad(args);
    ok(&out);
    let help = text(&out.stdout);
    assert!(help.contains("Usage:"), "lindblad {args:?}:\n{help}");
    help
}

/// The subcommands `lindblad --help` lists.
fn commands() -> Vec<String> {
    let text = help(&["--help"]);
    text.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect()
}

#[test]
fn every_command_has_help_and_a_row_in_the_readme() {
    let cmds = commands();
    for want in ["run", "interference", "theory", "export", "import-fargo3d"] {
        assert!(cmds.iter().any(|c| c == want), "{want} not in {cmds:?}");
    }
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    for c in &cmds {
        help(&[c, "--help"]);
        assert!(
            readme.contains(&format!("| `lindblad {c}` |")),
            "README's command table has no row for `lindblad {c}`"
        );
    }
}

/// GitHub's anchor for a heading: lower case, punctuation dropped, spaces → '-'.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

fn anchors(md: &str) -> Vec<String> {
    let mut fence = false;
    let mut out = Vec::new();
    for l in md.lines() {
        if l.starts_with("```") {
            fence = !fence;
        }
        if !fence && l.starts_with('#') {
            out.push(slug(l.trim_start_matches('#')));
        }
    }
    out
}

/// The targets of `[text](target)` and `![alt](target)` outside code blocks.
fn links(md: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut fence = false;
    for l in md.lines() {
        if l.starts_with("```") {
            fence = !fence;
            continue;
        }
        if fence {
            continue;
        }
        let mut rest = l;
        while let Some(k) = rest.find("](") {
            let after = &rest[k + 2..];
            let Some(end) = after.find(')') else { break };
            out.push(after[..end].to_string());
            rest = &after[end..];
        }
    }
    out
}

fn markdown_files() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    for e in std::fs::read_dir(root().join("docs")).unwrap().flatten() {
        if e.path().extension().is_some_and(|x| x == "md") {
            files.push(e.path());
        }
    }
    files
}

#[test]
fn every_relative_link_in_the_readme_and_the_manual_resolves() {
    let files = markdown_files();
    assert!(files.len() >= 9, "{files:?}");
    let mut checked = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for target in links(&text) {
            if target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let dest = if path.is_empty() {
                f.clone()
            } else {
                f.parent().unwrap().join(path)
            };
            assert!(
                dest.exists(),
                "{}: link `{target}` → {} does not exist",
                f.display(),
                dest.display()
            );
            if let Some(a) = anchor {
                let md = std::fs::read_to_string(&dest).unwrap();
                assert!(
                    anchors(&md).iter().any(|x| x == a),
                    "{}: link `{target}`: {} has no heading with anchor #{a}",
                    f.display(),
                    dest.display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} links found");
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs" || x == "toml") {
            out.push(p);
        }
    }
}

#[test]
fn every_docs_page_a_source_file_names_exists() {
    let mut files = Vec::new();
    walk(&root().join("src"), &mut files);
    walk(&root().join("assets"), &mut files);
    let mut named = 0;
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let mut rest = text.as_str();
        while let Some(k) = rest.find("docs/") {
            let tail = &rest[k + 5..];
            let name: String = tail
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '_' || *c == '.')
                .collect();
            if let Some(page) = name.strip_suffix('.').unwrap_or(&name).strip_suffix(".md") {
                let p = root().join("docs").join(format!("{page}.md"));
                assert!(
                    p.is_file(),
                    "{} names docs/{page}.md, which does not exist",
                    f.display()
                );
                named += 1;
            }
            rest = &tail[name.len().min(tail.len())..];
        }
    }
    assert!(named >= 5, "only {named} docs pages named in the sources");
}

/// Presets, sources and the manual name no path of a developer's machine.
#[test]
fn no_absolute_developer_paths_in_presets_sources_or_docs() {
    let mut files = Vec::new();
    walk(&root().join("src"), &mut files);
    walk(&root().join("assets"), &mut files);
    files.extend(markdown_files());
    assert!(files.len() > 50, "{}", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for bad in ["/root/", "/work/", "/home/", "/Users/"] {
            assert!(!text.contains(bad), "{} contains `{bad}`", f.display());
        }
    }
}

/// docs/validation.md quotes every number the tests compare with
/// (`tests/common/measured.rs`: FARGO3D's torques and lindblad's recorded ones), written
/// as the tests record it, so a number re-measured in one place cannot stay stale in
/// the manual.
#[test]
fn validation_md_quotes_every_recorded_number() {
    use common::measured::{quoted, FARGO3D, LINDBLAD};
    let doc = std::fs::read_to_string(root().join("docs/validation.md")).unwrap();
    let mut missing = Vec::new();
    for (name, v) in FARGO3D
        .all()
        .iter()
        .map(|v| ("FARGO3D", *v))
        .chain(LINDBLAD.iter().copied())
    {
        if !doc.contains(&quoted(v)) {
            missing.push(format!("{name}: {}", quoted(v)));
        }
    }
    assert!(
        missing.is_empty(),
        "docs/validation.md does not quote these recorded numbers:\n{}",
        missing.join("\n")
    );
}
