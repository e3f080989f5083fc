//! The L-system parser, expander (small limits) and turtle.
#![no_main]
use libfuzzer_sys::fuzz_target;
use sylva_gen::lsystem::{interpret, Grammar, Limits, TurtleOptions};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(g) = Grammar::parse(text, "fuzz.lsys") else { return };
    let limits = Limits { max_symbols: 20_000, max_iterations: 12 };
    let Ok(word) = g.expand(&[], 7, &limits) else { return };
    let _ = interpret(&word, &TurtleOptions::default());
});
