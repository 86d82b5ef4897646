//! Records the git commit the binary is built from (with "-dirty" when the
//! tracked files differ from it), for `summary.json` and `bench --json`.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let commit = match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(c) => {
            // Without optional locks git does not refresh (write) the index,
            // which would make every later build run this script again.
            let dirty = git(&[
                "--no-optional-locks",
                "status",
                "--porcelain",
                "--untracked-files=no",
            ])
            .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{c}-dirty")
            } else {
                c
            }
        }
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=RBC_SPH_COMMIT={commit}");
    // HEAD names the branch and its log changes with every commit; the
    // build is dirty when what it is built from differs from the commit.
    for path in [
        ".git/HEAD",
        ".git/logs/HEAD",
        "src",
        "shaders",
        "build.rs",
        "Cargo.toml",
    ] {
        println!("cargo:rerun-if-changed={path}");
    }
}
