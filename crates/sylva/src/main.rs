//! The `sylva` command line: thin glue over `sylva-exp` (experiments), `sylva-cpu` and `sylva-vk`
//! (renderers) and `sylva-bench`. It parses arguments, picks the backend the user asked for,
//! draws progress bars and prints errors as one paragraph; it owns no physics and no file format.

mod backend;
mod cli;
mod commands;
mod figures_cmd;
mod progress;

use clap::Parser;

fn main() {
    let started = process_started();
    install_panic_message();
    let cli = cli::Cli::parse();
    if let Err(err) = commands::dispatch(cli, started) {
        eprintln!("error: {}", error_paragraph(&err));
        std::process::exit(1);
    }
}

/// When the process started: now less its age where the system tells it (Linux `/proc`, to
/// 10 ms), else now. A process older than its own executable began as another program that
/// then exec'ed this one (`cargo run` builds the binary, then runs it in its own process): its
/// age would count that program's work (the build), so its start is taken as now.
fn process_started() -> std::time::Instant {
    let now = std::time::Instant::now();
    process_age()
        .filter(|&age| !built_since(age))
        .and_then(|age| now.checked_sub(age))
        .unwrap_or(now)
}

/// Whether the running executable was written after a process of age `age` started.
fn built_since(age: std::time::Duration) -> bool {
    let Some(start) = std::time::SystemTime::now().checked_sub(age) else {
        return false;
    };
    std::env::current_exe()
        .and_then(std::fs::metadata)
        .and_then(|m| m.modified())
        .is_ok_and(|written| written > start)
}

/// The process's age from `/proc/self/stat` (start time in clock ticks after boot) and
/// `/proc/uptime`.
fn process_age() -> Option<std::time::Duration> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Field 22; the command name (field 2) is in parentheses and may hold spaces.
    let after_name = &stat[stat.rfind(')')? + 1..];
    let ticks: f64 = after_name.split_whitespace().nth(19)?.parse().ok()?;
    let uptime: f64 = std::fs::read_to_string("/proc/uptime")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
    let age = uptime - ticks / if hz > 0 { hz as f64 } else { 100.0 };
    (age.is_finite() && age >= 0.0).then(|| std::time::Duration::from_secs_f64(age))
}

/// The error and its causes as one paragraph (`a: b: c`), skipping causes already quoted.
fn error_paragraph(err: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

/// Replaces the panic backtrace wall with a short internal-error message and exit status 101.
fn install_panic_message() {
    std::panic::set_hook(Box::new(|info| {
        let place = info
            .location()
            .map(|l| format!("{}:{}", l.file(), l.line()))
            .unwrap_or_else(|| "unknown place".into());
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "panic".into());
        eprintln!(
            "internal error: {what} (at {place})\nthis is a bug in sylva {}; please report it with the experiment file and this message",
            env!("CARGO_PKG_VERSION")
        );
        if std::env::var_os("RUST_BACKTRACE").is_some() {
            eprintln!("{}", std::backtrace::Backtrace::force_capture());
        }
    }));
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    #[test]
    fn a_process_older_than_its_executable_did_not_start_as_it() {
        // The test binary was written before this process started, and long after a process
        // of ten years' age would have.
        assert!(!super::built_since(Duration::ZERO));
        assert!(super::built_since(Duration::from_secs(10 * 365 * 86_400)));
        if cfg!(target_os = "linux") {
            let age = super::process_age().expect("Linux tells a process's age");
            assert!(
                !super::built_since(age),
                "this process started after its build"
            );
            assert!(age < Duration::from_secs(3600), "{age:?}");
        }
    }
}
