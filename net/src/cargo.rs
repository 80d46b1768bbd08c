//! Running cargo from a process that cargo started: the demo under `cargo run` and the
//! end-to-end tests under `cargo test` build the server binaries with a nested `cargo build`.

use std::process::Command;

/// A `cargo build` command for a nested build: `cargo` (the `CARGO` of the parent, or `cargo`)
/// with the variables that cargo sets for the running package removed.
///
/// `cargo run` and `cargo test` run their process with variables of that package
/// (`CARGO_MANIFEST_DIR`, `CARGO_PKG_NAME`, ...). Build scripts that track them (ring's does:
/// `rerun-if-env-changed=CARGO_MANIFEST_DIR`, `CARGO_PKG_NAME`, `OUT_DIR`) would see other
/// values than in a build from the shell and rerun, and every crate above them (rustls, tonic,
/// the workspace) would be rebuilt, by the nested build and again by the next build from the
/// shell: 13 and 15 crates, minutes on two cores (measured 2026-12-25). The nested build gets
/// the environment of the shell instead, so it shares the shell's artefacts.
pub fn nested_build(cargo: impl AsRef<std::ffi::OsStr>) -> Command {
    let mut cmd = Command::new(cargo);
    cmd.arg("build");
    for (k, _) in std::env::vars_os() {
        let k = k.to_string_lossy();
        if k.starts_with("CARGO_PKG_")
            || k.starts_with("CARGO_MANIFEST_")
            || [
                "CARGO_CRATE_NAME",
                "CARGO_BIN_NAME",
                "CARGO_PRIMARY_PACKAGE",
                "CARGO_TARGET_TMPDIR",
                "CARGO_RUSTC_CURRENT_DIR",
                "OUT_DIR",
            ]
            .contains(&k.as_ref())
        {
            cmd.env_remove(k.as_ref());
        }
    }
    cmd
}
