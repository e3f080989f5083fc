//! The JSON Schema of `sylva schema` (`sylva_exp::schema::json_schema`), checked with an
//! independent validator (the `jsonschema` crate): every experiment under `scenes/` is valid,
//! and the corpus cases of tests/bad_inputs whose mistake is one of form (an unknown key, a
//! misspelt choice, a wrong type) are rejected at the key the loader names too.

use serde_json::Value;
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn validator() -> jsonschema::Validator {
    let schema = sylva_exp::schema::json_schema();
    assert_eq!(
        schema["$schema"], "http://json-schema.org/draft-07/schema#",
        "the schema declares its draft"
    );
    jsonschema::validator_for(&schema).expect("the derived schema is itself a valid schema")
}

/// The YAML file as the JSON value an editor's YAML language server checks.
fn yaml_as_json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap();
    serde_yaml_ng::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every schema error as `INSTANCE_PATH (message)`, or none if `doc` is valid. An `anyOf`
/// (an optional key, a number-or-map key) also lists the errors of its branches, at their own
/// deeper paths (`/scene/objects/0/leaf_cloud/leaf/lad`).
fn errors(v: &jsonschema::Validator, doc: &Value) -> Vec<String> {
    if v.is_valid(doc) {
        return Vec::new();
    }
    v.evaluate(doc)
        .iter_errors()
        .map(|e| format!("{} ({})", e.instance_location.as_str(), e.error))
        .collect()
}

fn yaml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            yaml_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "yaml" || e == "yml") {
            out.push(p);
        }
    }
}

#[test]
fn every_scene_file_validates_against_the_schema() {
    let v = validator();
    let mut files = Vec::new();
    yaml_files(&repo().join("scenes"), &mut files);
    assert!(files.len() >= 20, "found only {} scene files", files.len());
    for f in &files {
        let doc = yaml_as_json(f);
        // Each plain experiment is also valid for the loader: the schema agrees with it (a
        // sweep file is checked by `sylva sweep`, which `sylva_exp::load` refuses to run).
        if doc.get("sweep").is_none() {
            sylva_exp::load(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        }
        let errs = errors(&v, &doc);
        assert!(errs.is_empty(), "{}: {errs:#?}", f.display());
    }
}

#[test]
fn corpus_mistakes_of_form_are_rejected_at_their_key() {
    let v = validator();
    // (corpus case, the instance path the schema must report)
    let cases = [
        ("yaml-unknown-key-top", "/sead"),
        ("yaml-unknown-key-sensor", "/sensors/nadir/spf"),
        (
            "yaml-unknown-key-leaf-cloud",
            "/scene/objects/0/leaf_cloud/lia",
        ),
        ("yaml-unknown-variant-boundary", "/scene/boundary"),
        (
            "yaml-unknown-variant-lad",
            "/scene/objects/0/leaf_cloud/leaf/lad",
        ),
        ("yaml-type-bool-for-lai", "/scene/objects/0/leaf_cloud/lai"),
        ("yaml-type-string-for-number", "/sensors/nadir/spp"),
        ("yaml-type-extent-flat", "/scene/extent/0"),
        ("yaml-limits-unknown-key", "/limits/max_sample"),
    ];
    for (case, at) in cases {
        let file = repo()
            .join("tests/bad_inputs")
            .join(case)
            .join("experiment.yaml");
        let doc = yaml_as_json(&file);
        assert!(
            sylva_exp::load(&file).is_err(),
            "{case}: the loader accepts it"
        );
        let errs = errors(&v, &doc);
        assert!(!errs.is_empty(), "{case}: the schema accepts it");
        assert!(
            errs.iter().any(|e| e.starts_with(&format!("{at} ("))),
            "{case}: no error at `{at}`: {errs:#?}"
        );
    }
}

#[test]
fn the_schema_describes_keys_with_their_doc_comments() {
    let schema = sylva_exp::schema::json_schema();
    let text = schema.to_string();
    // The doc comment of `seed` and the choices of `boundary` reach the editor.
    assert!(text.contains("Seed of every random choice"), "{text:.400}");
    assert!(text.contains("\"periodic\"") && text.contains("\"open\""));
    // An unknown top-level key is refused (additionalProperties: false, from deny_unknown_fields).
    assert_eq!(schema["additionalProperties"], false);
}

#[test]
fn keys_with_another_name_are_accepted_by_either_but_not_both() {
    let v = validator();
    let base = std::fs::read_to_string(repo().join("scenes/validation/fisheye-beer.yaml")).unwrap();
    let doc: Value = serde_yaml_ng::from_str(&base).unwrap();
    let (name, fisheye) = doc["sensors"]
        .as_object()
        .unwrap()
        .iter()
        .find(|(_, s)| s.get("fisheye").is_some())
        .map(|(n, s)| (n.clone(), s["fisheye"].clone()))
        .expect("a fisheye sensor");
    let with = |f: Value| {
        let mut d = doc.clone();
        d["sensors"][&name]["fisheye"] = f;
        d
    };
    let mut renamed = fisheye.clone();
    let o = renamed.as_object_mut().unwrap();
    let dir = o.remove("direction").unwrap();
    let px = o.remove("pixels").unwrap();
    o.insert("looking".into(), dir.clone());
    o.insert("size".into(), px);
    assert!(errors(&v, &with(renamed.clone())).is_empty());
    // The loader agrees.
    let yaml = serde_yaml_ng::to_string(&with(renamed.clone())).unwrap();
    let file = repo().join("scenes/validation/fisheye-beer.yaml");
    sylva_exp::from_str(&yaml, &file).expect("the loader accepts the other names");
    // Both names, or neither, is an error to both.
    renamed
        .as_object_mut()
        .unwrap()
        .insert("direction".into(), dir);
    assert!(!errors(&v, &with(renamed.clone())).is_empty());
    let yaml = serde_yaml_ng::to_string(&with(renamed.clone())).unwrap();
    assert!(sylva_exp::from_str(&yaml, &file).is_err());
    let o = renamed.as_object_mut().unwrap();
    o.remove("direction");
    o.remove("looking");
    assert!(!errors(&v, &with(renamed)).is_empty());
}
