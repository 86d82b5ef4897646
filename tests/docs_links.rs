//! Every relative link in the README, `docs/` and `cases/README.md` points at
//! a file that exists and, where it names an anchor, at a heading of that
//! file (GitHub's anchors: the heading in lower case, punctuation dropped,
//! spaces as hyphens, `-1`, `-2`... on repeats). The README stays within
//! 15,000 bytes: what does not fit goes to `docs/`.

use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The pages checked: the README, every page in `docs/`, the scene format,
/// the results' index.
fn pages() -> Vec<PathBuf> {
    let mut out = vec![
        root().join("README.md"),
        root().join("cases/README.md"),
        root().join("results/INDEX.md"),
    ];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    out.extend(docs);
    out
}

/// The text outside fenced code blocks.
fn prose(text: &str) -> String {
    let mut fenced = false;
    let mut out = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// GitHub's anchor of a heading.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|&c| c.is_alphanumeric() || c == '-' || c == '_' || c == ' ')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a page's headings.
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = BTreeSet::new();
    for line in prose(text).lines() {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if hashes == 0 || hashes > 6 || !line[hashes..].starts_with(' ') {
            continue;
        }
        // Link syntax in a heading counts by its text alone.
        let text = line[hashes..].replace(['[', ']'], "");
        let base = slug(&text);
        let n = seen.entry(base.clone()).or_insert(0);
        out.insert(if *n == 0 {
            base.clone()
        } else {
            format!("{base}-{n}")
        });
        *n += 1;
    }
    out
}

/// Every `[text](target)` link's target.
fn links(text: &str) -> Vec<String> {
    let prose = prose(text);
    let mut out = Vec::new();
    let mut rest = prose.as_str();
    while let Some(at) = rest.find("](") {
        let tail = &rest[at + 2..];
        if let Some(end) = tail.find(')') {
            out.push(tail[..end].trim().to_string());
        }
        rest = tail;
    }
    out
}

#[test]
fn every_link_and_anchor_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let dir = page.parent().unwrap();
        for target in links(&text) {
            if target.contains("://") || target.starts_with("mailto:") || target.contains(' ') {
                continue;
            }
            checked += 1;
            let (file, anchor) = match target.split_once('#') {
                Some((f, a)) => (f, Some(a)),
                None => (target.as_str(), None),
            };
            let path: PathBuf = if file.is_empty() {
                page.clone()
            } else {
                dir.join(file)
            };
            let shown = page
                .strip_prefix(root())
                .unwrap_or(&page)
                .display()
                .to_string();
            if !path.exists() {
                broken.push(format!("{shown}: {target} (no such file)"));
                continue;
            }
            if let Some(a) = anchor {
                let is_md = path.extension().is_some_and(|e| e == "md");
                let known = is_md && anchors(&std::fs::read_to_string(&path).unwrap()).contains(a);
                if !known {
                    broken.push(format!("{shown}: {target} (no such heading)"));
                }
            }
        }
    }
    eprintln!("{checked} links checked");
    assert!(
        checked > 50,
        "only {checked} links found: is the parser right?"
    );
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_readme_fits_in_15_kb() {
    let bytes = std::fs::metadata(Path::new(&root()).join("README.md"))
        .unwrap()
        .len();
    assert!(
        bytes <= 15_000,
        "README.md is {bytes} bytes; move detail to docs/"
    );
}

#[test]
fn the_anchor_rule_is_githubs() {
    // Headings of this repository's pages and the anchors GitHub gives them.
    assert_eq!(
        slug("Validation (fluid solver against exact flows)"),
        "validation-fluid-solver-against-exact-flows"
    );
    assert_eq!(
        slug("Why +3.6 % cannot go with L/B = 6.22"),
        "why-36--cannot-go-with-lb--622"
    );
    assert_eq!(
        slug("Shear: tank-treading (Fig. 3)"),
        "shear-tank-treading-fig-3"
    );
    let a = anchors("# A\n## B b\n```\n## not a heading\n```\n## B b\n");
    assert_eq!(
        a,
        ["a", "b-b", "b-b-1"]
            .map(String::from)
            .into_iter()
            .collect()
    );
}

/// The README's "Results at a glance" rows that the validation backs show
/// the bounds its checks hold (`rbc-sph validate --glance` prints the
/// column): a bound changed in `validate` without the README fails here.
#[test]
fn the_glance_table_shows_the_checks_bounds() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = readme
        .split("## Results at a glance")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("a Results at a glance section");
    let rows: Vec<Vec<&str>> = section
        .lines()
        .filter(|l| l.starts_with("| "))
        .map(|l| l.trim_matches('|').split(" | ").map(str::trim).collect())
        .collect();
    for (title, ids) in rbc_sph::validate::GLANCE {
        let row = rows
            .iter()
            .find(|r| r[0].starts_with(title))
            .unwrap_or_else(|| panic!("no glance row starting {title:?}"));
        assert_eq!(
            row[2],
            rbc_sph::validate::glance_bounds(ids),
            "the bound column of {title:?}"
        );
    }
}
