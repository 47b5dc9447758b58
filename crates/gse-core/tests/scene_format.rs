//! The scene-format reference (`docs/scene-format.md`) against the parser: every key the parser
//! accepts, in every table, is documented in that table's section, and the `format` key is
//! read as the reference says. The accepted keys are asked of the parser itself: an unknown
//! key in a table makes it list the keys it would have taken.

use gse_core::scene::Scene;
use std::path::Path;

/// A scene with every table the format has; `{root}`, `{camera}`, … mark where a probe key
/// may be put into each.
const TEMPLATE: &str = r#"format = 1
{root}
[camera]
{camera}
position = [0.0, 0.0, 4.0]
look_at = [0.0, 0.0, 0.0]

[image]
{image}
width = 8

[[light]]
{light}
type = "point"
position = [1.0, 2.0, 3.0]

[material.clay]
{material}
colour = [0.5, 0.5, 0.5]

[[gse]]
{gse}
size = 0.5
points = [ { {points} position = [0.0, 0.0, 0.0], weight = 1.0 } ]
grid = { {grid} counts = [1, 1, 2], min = [1.0, 1.0, 1.0], max = [2.0, 2.0, 2.0] }
random = { {random} count = 2, seed = 1, min = [3.0, 3.0, 3.0], max = [4.0, 4.0, 4.0] }

[[blinn]]
{blinn}
threshold = 1.0
atoms = [ { {blinn_atoms} centre = [0.0, 0.0, 0.0], radius = 1.0, blobbiness = -2.0 } ]

[[soft]]
{soft}
atoms = [ { {soft_atoms} centre = [0.0, 0.0, 0.0], radius = 1.0, strength = 1.0 } ]

[[blob]]
{blob}
atoms = [ { {blob_atoms} centre = [0.0, 0.0, 0.0], radius = 1.0, strength = 1.0 } ]

[[blob]]
pdb = "tests/molecules/small.cif"
molecule = { {molecule} hydrogens = false }
"#;

/// Each probe place, whether it is an inline table, and the heading of its section.
const TABLES: [(&str, bool, &str); 16] = [
    ("root", false, "## Top level"),
    ("camera", false, "## `[camera]`"),
    ("image", false, "## `[image]`"),
    ("light", false, "## `[[light]]`"),
    ("material", false, "## `[material.NAME]`"),
    ("gse", false, "## `[[gse]]`"),
    ("points", true, "### `points` entries"),
    ("grid", true, "### `grid`"),
    ("random", true, "### `random`"),
    ("blinn", false, "## `[[blinn]]`"),
    ("blinn_atoms", true, "### `atoms` entries (Blinn)"),
    ("soft", false, "## `[[soft]]`"),
    ("soft_atoms", true, "### `atoms` entries (soft)"),
    ("blob", false, "## `[[blob]]`"),
    ("blob_atoms", true, "### `atoms` entries (blob)"),
    ("molecule", true, "### `molecule`"),
];

fn scene_text(probe: Option<(&str, bool)>) -> String {
    let mut text = TEMPLATE.to_string();
    for (place, inline, _) in TABLES {
        let fill = match probe {
            Some((p, _)) if p == place => {
                if inline {
                    "zzz_probe = 1,"
                } else {
                    "zzz_probe = 1"
                }
            }
            _ => "",
        };
        text = text.replace(&format!("{{{place}}}"), fill);
    }
    text
}

fn reference() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scene-format.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The text of the section under `heading`, up to the next heading.
fn section<'a>(doc: &'a str, heading: &str) -> &'a str {
    let start = doc
        .find(&format!("{heading}\n"))
        .unwrap_or_else(|| panic!("docs/scene-format.md has no section {heading:?}"));
    let body = &doc[start + heading.len()..];
    let end = body.find("\n#").unwrap_or(body.len());
    &body[..end]
}

#[test]
fn the_template_is_a_valid_scene() {
    let scene = Scene::parse(&scene_text(None), Path::new("template.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.objects.len(), 5);
}

#[test]
fn every_key_the_parser_accepts_is_in_the_reference() {
    let doc = reference();
    let mut missing = Vec::new();
    for (place, inline, heading) in TABLES {
        let err = Scene::parse(&scene_text(Some((place, inline))), Path::new("probe.toml"))
            .expect_err("an unknown key is refused");
        let msg = err.to_string();
        let (_, listed) = msg
            .split_once("expected one of ")
            .or_else(|| msg.split_once("expected "))
            .unwrap_or_else(|| panic!("{place}: the error lists no keys: {msg}"));
        // "expected one of `a`, `b`, `c`", or "expected `a` or `b`" for two.
        let listed = listed.replace(" or ", ",");
        let keys: Vec<&str> = listed
            .split(',')
            .map(|k| k.trim().trim_matches('`'))
            .filter(|k| !k.is_empty())
            .collect();
        assert!(keys.len() >= 2, "{place}: {msg}");
        let text = section(&doc, heading);
        for key in keys {
            if !text.contains(&format!("| `{key}` |")) {
                missing.push(format!("{place}: `{key}`"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "keys the parser accepts but docs/scene-format.md does not list: {missing:#?}"
    );
}

#[test]
fn the_format_version_is_read_as_documented() {
    let with = |format: &str| scene_text(None).replacen("format = 1", format, 1);
    let p = Path::new("v.toml");
    assert!(Scene::parse(&with(""), p).is_ok(), "no key: format 1");
    assert!(Scene::parse(&with("format = 1"), p).is_ok());
    let newer = Scene::parse(&with("format = 2"), p)
        .unwrap_err()
        .to_string();
    assert!(
        newer.starts_with("v.toml:1:10:") && newer.contains("format 2 is newer"),
        "{newer}"
    );
    let bad = Scene::parse(&with("format = 0"), p)
        .unwrap_err()
        .to_string();
    assert!(bad.contains("format 0 is not a format version"), "{bad}");
    // What the writer writes says its version.
    let scene = Scene::parse(&with(""), p).unwrap();
    assert!(scene.to_toml(p).unwrap().starts_with("format = 1"));
}
