//! Bakes the build into the binaries: the rustc that compiled them, the profile, and the
//! versions of the crates under test as Cargo.lock pins them (`--build-info` prints them).

use std::process::Command;

fn locked_versions(lock: &str, name: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut lines = lock.lines();
    while let Some(line) = lines.next() {
        if line.trim() == format!("name = \"{name}\"") {
            if let Some(v) = lines
                .next()
                .and_then(|l| l.trim().strip_prefix("version = "))
            {
                found.push(v.trim_matches('"').to_string());
            }
        }
    }
    found
}

/// The version of `name` in this package's own dependency list in Cargo.lock: written
/// "name version" there when the lock holds several versions of the crate, else just "name".
fn direct_version(lock: &str, package: &str, name: &str) -> String {
    let start = lock.find(&format!("name = \"{package}\"\n"));
    let Some(start) = start else {
        return String::new();
    };
    let block = lock[start..].split("\n\n").next().unwrap_or("");
    for line in block.lines() {
        let entry = line.trim().trim_end_matches(',').trim_matches('"');
        if entry == name {
            return locked_versions(lock, name).pop().unwrap_or_default();
        }
        if let Some(v) = entry.strip_prefix(&format!("{name} ")) {
            return v.split(' ').next().unwrap_or("").to_string();
        }
    }
    String::new()
}

fn main() {
    println!("cargo:rerun-if-changed=Cargo.lock");
    println!("cargo:rerun-if-changed=build.rs");
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = Command::new(&rustc)
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown rustc".into());
    println!("cargo:rustc-env=LVWP_RUSTC={version}");
    let lock = std::fs::read_to_string("Cargo.lock").unwrap_or_default();
    for (key, name) in [
        ("LVWP_SOPHUS_LIE", "sophus_lie"),
        ("LVWP_SOPHUS_AUTODIFF", "sophus_autodiff"),
        ("LVWP_NALGEBRA", "nalgebra"),
    ] {
        println!(
            "cargo:rustc-env={key}={}",
            locked_versions(&lock, name).join(" and ")
        );
    }
    println!(
        "cargo:rustc-env=LVWP_GLAM={}",
        direct_version(&lock, "lieverify-rust-drivers", "glam")
    );
    println!(
        "cargo:rustc-env=LVWP_PROFILE={} opt-level={} debug={}",
        std::env::var("PROFILE").unwrap_or_default(),
        std::env::var("OPT_LEVEL").unwrap_or_default(),
        std::env::var("DEBUG").unwrap_or_default(),
    );
    println!(
        "cargo:rustc-env=LVWP_TARGET={}",
        std::env::var("TARGET").unwrap_or_default()
    );
}
