//! L-system tests: parsing and exact expansions, seeded stochastic rules, turtle geometry,
//! blades and limits.

use super::*;
use crate::leaf_cloud::mesh_area;
use crate::Error;
use glam::DVec3;

fn derive(text: &str, seed: u64) -> String {
    Grammar::parse(text, "test.lsys")
        .unwrap()
        .expand(&[], seed, &Limits::default())
        .unwrap()
        .to_string()
}

#[test]
fn lindenmayer_algae() {
    assert_eq!(
        derive("axiom: A\niterations: 4\nA -> AB\nB -> A\n", 0),
        "ABAABABA"
    );
    assert_eq!(derive("axiom: A\nA -> AB\n", 0), "A");
}

#[test]
fn parametric_productions_with_conditions_and_params() {
    let g = "# counting
param n = 3
param step = n * 0.5   # depends on n
axiom: A(0)
iterations: n + 1
A(x) : x < n -> F(step * (x + 1)) [ +(30) ] A(x + 1)
A(x) : x >= n && x != 99 -> L(1, 0.1)
";
    assert_eq!(
        derive(g, 0),
        "F(1.5)[+(30)]F(3)[+(30)]F(4.5)[+(30)]L(1,0.1)"
    );
    let gr = Grammar::parse(g, "g").unwrap();
    let w = gr.expand(&[("n", 1.0)], 0, &Limits::default()).unwrap();
    assert_eq!(w.to_string(), "F(0.5)[+(30)]L(1,0.1)");
    assert!(gr
        .expand(&[("m", 1.0)], 0, &Limits::default())
        .unwrap_err()
        .to_string()
        .contains("no parameter `m`"));
    // Operators and functions.
    assert_eq!(
        derive(
            "axiom: A(2 ** 3, -2 + 7 % 4, max(1, 2), clamp(5, 0, 3), !(1 > 2), floor(2.7), 1e-1)",
            0
        ),
        "A(8,1,2,3,1,2,0.1)"
    );
}

#[test]
fn stochastic_rules_follow_weights_and_seed() {
    let g = "axiom: S(13)
iterations: 14
S(n) : n > 0 -> S(n - 1) S(n - 1)
S(n) ->(1) a
S(n) ->(3) b
";
    let a = derive(g, 1);
    assert_eq!(a.len(), 8192);
    assert_eq!(a, derive(g, 1));
    assert_ne!(a, derive(g, 2));
    let p = a.chars().filter(|&c| c == 'b').count() as f64 / 8192.0;
    assert!(
        (p - 0.75).abs() < 4.0 * (0.75f64 * 0.25 / 8192.0).sqrt(),
        "{p}"
    );
    // `uniform` is seeded too.
    let u = "axiom: A(uniform(2, 3))";
    assert_eq!(derive(u, 5), derive(u, 5));
    let v: f64 = derive(u, 5)[2..].trim_end_matches(')').parse().unwrap();
    assert!((2.0..3.0).contains(&v));
}

#[test]
fn limits_are_enforced() {
    let g = Grammar::parse("axiom: A\niterations: 40\nA -> AA\n", "boom").unwrap();
    let e = g
        .expand(&[], 0, &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("limit of 1000000 modules"), "{e}");
    let g = Grammar::parse("axiom: A\niterations: 1000\nA -> B\n", "deep").unwrap();
    let e = g
        .expand(&[], 0, &Limits::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("max depth"), "{e}");
    let small = Limits {
        max_symbols: 3,
        max_iterations: 10,
    };
    let g = Grammar::parse("axiom: A\niterations: 2\nA -> AA\n", "s").unwrap();
    assert!(g.expand(&[], 0, &small).is_err());
}

fn parse_err(text: &str) -> (usize, usize, String) {
    match Grammar::parse(text, "bad.lsys").unwrap_err() {
        Error::Grammar {
            source_name,
            line,
            column,
            message,
        } => {
            assert_eq!(source_name, "bad.lsys");
            (line, column, message)
        }
        e => panic!("not a grammar error: {e}"),
    }
}

#[test]
fn parser_errors_have_line_and_column() {
    let (l, c, m) = parse_err("axiom: A\nA(x) : y > 0 -> B\n");
    assert_eq!((l, c), (2, 8), "{m}");
    assert!(m.contains("unknown name `y`"));
    let (l, c, m) = parse_err("axiom: A\nA -> F(1) @\n");
    assert_eq!((l, c), (2, 11), "{m}");
    let (l, c, m) = parse_err("\n\naxiom: F(1 + )\n");
    assert_eq!((l, c), (3, 14), "{m}");
    let (l, _, m) = parse_err("axiom: F(foo(1))\n");
    assert!(l == 1 && m.contains("unknown function `foo`"), "{m}");
    let (_, _, m) = parse_err("axiom: F(max(1))\n");
    assert!(m.contains("2 argument"), "{m}");
    let (l, _, m) = parse_err("param a = 1\nparam a = 2\naxiom: A\n");
    assert!(l == 2 && m.contains("twice"), "{m}");
    let (_, _, m) = parse_err("A -> B\n");
    assert!(m.contains("no `axiom:`"), "{m}");
    let (l, c, m) = parse_err("axiom: A\nthis is not a rule\n");
    assert_eq!((l, c), (2, 1), "{m}");
    let (_, _, m) = parse_err("axiom: A(1,)\n");
    assert!(m.contains("expected an expression"), "{m}");
}

fn turtle(text: &str, opts: &TurtleOptions) -> TurtleOutput {
    let w = Grammar::parse(text, "t")
        .unwrap()
        .expand(&[], 0, &Limits::default())
        .unwrap();
    interpret(&w, opts).unwrap()
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    (DVec3::from_array(a) - DVec3::from_array(b)).length() < 1e-12
}

#[test]
fn turtle_moves_turns_and_branches() {
    let o = TurtleOptions::default();
    let t = turtle(
        "axiom: F(1) [ +(90) F(2) ] [ &(90) F(1) ] [ /(90) +(90) F(1) ] [ |F ] F(1)",
        &o,
    );
    let want = [
        [0.0, 0.0, 1.0],
        [0.0, 2.0, 1.0],
        [1.0, 0.0, 1.0],
        [-1.0, 0.0, 1.0],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 2.0],
    ];
    assert_eq!(t.nodes.len(), want.len());
    for (n, w) in t.nodes.iter().zip(want) {
        assert!(close(*n, w), "{n:?} vs {w:?}");
    }
    // Default angle and step; `-` and `^` undo `+` and `&`.
    let t = turtle(
        "axiom: +-&^\\/F",
        &TurtleOptions {
            angle_deg: 33.0,
            ..o
        },
    );
    assert!(close(t.nodes[0], [0.0, 0.0, 1.0]));
    // `$` makes L horizontal after a roll.
    let t = turtle("axiom: &(45) /(30) $ +(90) F(1)", &o);
    assert!(t.nodes[0][2].abs() < 1e-12, "{:?}", t.nodes[0]);
    // No width: nothing drawn.
    assert!(turtle("axiom: F(1)", &o).mesh.triangles.is_empty());
}

#[test]
fn stems_are_outward_prisms() {
    let o = TurtleOptions {
        stem_sides: 6,
        stem_material: 4,
        ..TurtleOptions::default()
    };
    let t = turtle("axiom: !(0.2) F(2) &(60) /(40) F(1)", &o);
    assert_eq!(t.mesh.triangles.len(), 24);
    assert!(t.mesh.materials.iter().all(|&m| m == 4));
    // Hexagon of circumradius 0.1 has side 0.1: lateral area 6 × 0.1 × length.
    assert!((mesh_area(&t.mesh) - 0.6 * 3.0).abs() < 1e-5);
    for i in 0..12 {
        let [a, b, c] = t.mesh.triangle(i);
        let n = (b - a).cross(c - a).as_dvec3();
        let centre = (a + b + c).as_dvec3() / 3.0;
        assert!(
            n.dot(DVec3::new(centre.x, centre.y, 0.0)) > 0.0,
            "triangle {i} faces inward"
        );
    }
}

#[test]
fn blades_have_their_area_normal_and_curvature() {
    let o = TurtleOptions {
        leaf_segments: 400,
        ..TurtleOptions::default()
    };
    let b = 0.3;
    let profile = 0.3 * b + (1.0 - b) * 0.6 / std::f64::consts::PI + 0.7 * 2.0 / 3.0;
    let flat = turtle("axiom: L(1, 0.1, 0)", &o);
    assert_eq!(flat.blades, 1);
    assert!(
        (mesh_area(&flat.mesh) - 0.1 * profile).abs() < 1e-4 * 0.1,
        "{}",
        mesh_area(&flat.mesh)
    );
    // Normal of a straight blade: U = −x; vertices all in the plane x = 0.
    let [p, q, r] = flat.mesh.triangle(0);
    let n = (q - p).cross(r - p).as_dvec3().normalize();
    assert!((n - DVec3::new(-1.0, 0.0, 0.0)).length() < 1e-6);
    // Bending by 90° puts the tip on the quarter circle of radius 2/π, towards −U = +x.
    let bent = turtle("axiom: L(1, 0.1, 90)", &o);
    assert!((mesh_area(&bent.mesh) - mesh_area(&flat.mesh)).abs() < 1e-6);
    let tip = bent.mesh.positions.last().unwrap().as_dvec3();
    let r = 2.0 / std::f64::consts::PI;
    assert!((tip - DVec3::new(r, 0.0, r)).length() < 1e-4, "{tip}");
    assert_eq!(blade_width(0.0, 0.3), 0.3);
    assert_eq!(blade_width(0.3, 0.3), 1.0);
    assert_eq!(blade_width(1.0, 0.3), 0.0);
}

#[test]
fn turtle_errors() {
    let w = |t: &str| {
        Grammar::parse(t, "t")
            .unwrap()
            .expand(&[], 0, &Limits::default())
            .unwrap()
    };
    let o = TurtleOptions::default();
    assert!(interpret(&w("axiom: F ]"), &o)
        .unwrap_err()
        .to_string()
        .contains("without a matching"));
    assert!(interpret(&w("axiom: F(1, 2)"), &o)
        .unwrap_err()
        .to_string()
        .contains("at most 1"));
    assert!(interpret(&w("axiom: L(1)"), &o)
        .unwrap_err()
        .to_string()
        .contains("2 to 4"));
    assert!(interpret(&w("axiom: !(-1)"), &o).is_err());
    assert!(interpret(&w("axiom: F(1 / 0)"), &o)
        .unwrap_err()
        .to_string()
        .contains("not finite"));
}

#[test]
fn bundled_grammars_parse_and_draw() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../lsystems");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "lsys") {
            let g = Grammar::from_file(&path).unwrap();
            let w = g.expand(&[], 1, &Limits::default()).unwrap();
            let out = interpret(&w, &TurtleOptions::default()).unwrap();
            assert!(out.blades > 0, "{}", path.display());
            n += 1;
        }
    }
    assert!(n >= 2);
    assert!(Grammar::from_file(std::path::Path::new("missing.lsys"))
        .unwrap_err()
        .to_string()
        .contains("missing.lsys"));
}

/// The message of a parse error of `text`, with its line and column.
fn parse_error(text: &str) -> (usize, usize, String) {
    match Grammar::parse(text, "t.lsys") {
        Err(Error::Grammar {
            line,
            column,
            message,
            ..
        }) => (line, column, message),
        other => panic!("expected a grammar error, got {other:?}"),
    }
}

#[test]
fn a_production_without_predecessor_is_an_error() {
    // Fuzz crash f032d348 and its minimised form: a line starting with `->`.
    let (line, _, m) = parse_error("axiom: F\n-> F\n");
    assert_eq!(line, 2);
    assert!(m.contains("predecessor"), "{m}");
    let (line, col, m) = parse_error(" ->(00.08, 0.=");
    assert_eq!((line, col), (1, 2));
    assert!(m.contains("predecessor"), "{m}");
}

#[test]
fn expression_nesting_is_bounded() {
    use super::expr::MAX_EXPR_DEPTH;
    let nest = |n: usize| format!("axiom: F({}1{})", "(".repeat(n), ")".repeat(n));
    // Well inside the limit: parses and evaluates.
    assert_eq!(derive(&nest(100), 0), "F(1)");
    for text in [
        nest(20_000),
        format!("axiom: F({}1)", "-".repeat(50_000)),
        format!("axiom: F({}1)", "!".repeat(50_000)),
        format!("axiom: F(1{})", "**1".repeat(50_000)),
        format!("axiom: F({}1{})", "sin(".repeat(5_000), ")".repeat(5_000)),
        // A left-deep operator chain: shallow to parse, deep as a tree.
        format!("axiom: F(1{})", "+1".repeat(50_000)),
    ] {
        let (line, _, m) = parse_error(&text);
        assert_eq!(line, 1);
        assert!(m.contains(&format!("deeper than {MAX_EXPR_DEPTH}")), "{m}");
    }
    // Signs and chains up to the limit are fine.
    assert_eq!(
        derive(&format!("axiom: F({}1)", "-".repeat(200)), 0),
        "F(1)"
    );
    assert_eq!(
        derive(&format!("axiom: F(0{})", "+1".repeat(200)), 0),
        "F(200)"
    );
}

#[test]
fn build_names_the_grammar_in_turtle_errors() {
    let g = Grammar::parse("axiom: F(0/0)\n", "plant.lsys").unwrap();
    let e = g
        .build(&[], 0, &Limits::default(), &TurtleOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("plant.lsys: "), "{e}");
    assert!(e.contains("not finite"), "{e}");
    let g = Grammar::parse("axiom: F]\n", "plant.lsys").unwrap();
    let e = g
        .build(&[], 0, &Limits::default(), &TurtleOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("plant.lsys: ") && e.contains(']'), "{e}");
    // And a grammar that draws builds as expand + interpret do.
    let g = Grammar::parse("axiom: !(0.1)F(2)\n", "plant.lsys").unwrap();
    let opts = TurtleOptions::default();
    let out = g.build(&[], 3, &Limits::default(), &opts).unwrap();
    let word = g.expand(&[], 3, &Limits::default()).unwrap();
    assert_eq!(out, interpret(&word, &opts).unwrap());
    assert_eq!(g.name(), "plant.lsys");
}

#[test]
fn bad_weights_unclosed_branches_and_fractional_iterations_are_errors() {
    let build = |text: &str| {
        Grammar::parse(text, "plant.lsys")
            .unwrap()
            .build(&[], 0, &Limits::default(), &TurtleOptions::default())
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    for w in ["0/0", "0", "-1"] {
        let e = build(&format!(
            "axiom: !(0.1) A\niterations: 1\nA ->(1) F(1)\nA ->({w}) F(2)\n"
        ))
        .unwrap_err();
        assert!(
            e.starts_with("plant.lsys:4:1: the weight of this production is")
                && e.contains("a weight must be a positive number"),
            "{w}: {e}"
        );
    }
    assert_eq!(
        build("axiom: !(0.1) A\niterations: 1\nA ->(1) F(1)\nA ->(3) F(2)\n"),
        Ok(())
    );
    let e = build("axiom: !(0.1) F(1) [ + F(1) [ F(1)\n").unwrap_err();
    assert!(
        e.contains("2 `[` without a matching `]` (the first is L-system module 3)"),
        "{e}"
    );
    let e = build("axiom: !(0.1) F(1)\niterations: 2.5\n").unwrap_err();
    assert!(e.contains("iterations = 2.5 is not a whole number"), "{e}");
}
