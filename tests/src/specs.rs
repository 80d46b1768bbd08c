//! TOML job specs shared by the end-to-end tests (through `ascent_e2e::specs`) and by the
//! coordinator's integration tests (coordinator/tests/shrink_checkpoint.rs and
//! archipelago_runs.rs include this file with `#[path]`, as they cannot depend on this crate),
//! so it uses `std` only.

/// TOML of a ZDT1 job: `head` holds the top-level keys (name, seed, reference point; one a line),
/// `dim` is `problem.benchmark.dim` (0 = the conventional 30 variables), `islands` are the
/// `(algorithm, population)` of `archipelago.islands` in order, `rest` is any TOML that follows
/// them (the `[archipelago]` table, `[[stages]]`; may be empty) and `generations` is
/// `stop.generations`.
pub fn zdt1_toml(
    head: &str,
    dim: u32,
    islands: &[(&str, u32)],
    rest: &str,
    generations: u32,
) -> String {
    let mut s = format!("{head}\n[problem.benchmark]\nname = \"zdt1\"\ndim = {dim}\n");
    for (algorithm, population) in islands {
        s += &format!(
            "[[archipelago.islands]]\nalgorithm = \"{algorithm}\"\npopulation = {population}\n"
        );
    }
    s + &format!("{rest}\n[stop]\ngenerations = {generations}\n")
}
