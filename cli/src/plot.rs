//! `ascent plot hypervolume`: hypervolume against generation from history CSV files (the
//! `hypervolume-history.csv` of `ascent submit --out` / `ascent result --out`, or the
//! `history.csv` files of the stored CN3.6 study, docs/results/archipelago-cn36), one line per
//! series, a series being the
//! generation-by-generation mean of one or more files (e.g. one per seed).

use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Subcommand)]
pub enum PlotCommand {
    /// Hypervolume against generation, one line per --series (the mean of its files).
    Hypervolume(HypervolumeArgs),
}

#[derive(Debug, clap::Args)]
pub struct HypervolumeArgs {
    /// A series: LABEL=FILE[,FILE...]. Several files are averaged generation by generation over
    /// the generations all of them have (e.g. the seeds of one configuration). Repeat for more
    /// series.
    #[arg(long = "series", required = true, value_name = "LABEL=FILE[,FILE...]")]
    series: Vec<String>,
    /// CSV column holding the hypervolume. Default: `union`, else `union_hypervolume`, whichever
    /// the file has.
    #[arg(long)]
    column: Option<String>,
    /// Figure title.
    #[arg(long, default_value = "Union hypervolume against generation")]
    title: String,
    /// Hypervolume reference point, shown in the caption (comma-separated).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    reference_point: Vec<f64>,
    /// Also write the plotted (averaged) series as CSV: generation, then one column per series.
    #[arg(long, value_name = "FILE")]
    csv_out: Option<PathBuf>,
    /// Output figure (.svg or .png).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
}

pub fn run_plot(cmd: PlotCommand) -> Result<()> {
    match cmd {
        PlotCommand::Hypervolume(a) => run_hypervolume(a),
    }
}

/// One CSV file's (generation, value) rows of `column` (or the default column).
fn read_history(path: &Path, column: Option<&str>) -> Result<BTreeMap<u64, f64>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--series: cannot read {}", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .with_context(|| format!("--series: {} is empty", path.display()))?
        .split(',')
        .map(str::trim)
        .collect();
    let gen_col = header
        .iter()
        .position(|h| *h == "generation")
        .with_context(|| format!("--series: {} has no `generation` column", path.display()))?;
    let val_col = match column {
        Some(c) => header.iter().position(|h| *h == c).with_context(|| {
            format!(
                "--column: {} has no column `{c}` (it has {})",
                path.display(),
                header.join(", ")
            )
        })?,
        None => header
            .iter()
            .position(|h| *h == "union")
            .or_else(|| header.iter().position(|h| *h == "union_hypervolume"))
            .with_context(|| {
                format!(
                    "--series: {} has neither a `union` nor a `union_hypervolume` column (it has {}); name one with --column",
                    path.display(),
                    header.join(", ")
                )
            })?,
    };
    let mut rows = BTreeMap::new();
    for (k, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let cell = |i: usize| {
            cells.get(i).copied().with_context(|| {
                format!(
                    "--series: {} line {}: too few columns",
                    path.display(),
                    k + 2
                )
            })
        };
        let g: u64 = cell(gen_col)?.parse().with_context(|| {
            format!(
                "--series: {} line {}: generation is not a whole number",
                path.display(),
                k + 2
            )
        })?;
        let v: f64 = cell(val_col)?.parse().with_context(|| {
            format!(
                "--series: {} line {}: `{}` is not a number",
                path.display(),
                k + 2,
                header[val_col]
            )
        })?;
        if !v.is_finite() {
            bail!(
                "--series: {} line {}: hypervolume {v} is not finite",
                path.display(),
                k + 2
            );
        }
        rows.insert(g, v);
    }
    Ok(rows)
}

/// Generation-by-generation mean over `files`, on the generations every file has.
fn mean_series(files: &[BTreeMap<u64, f64>]) -> Vec<(u64, f64)> {
    let Some(first) = files.first() else {
        return vec![];
    };
    first
        .keys()
        .filter(|g| files.iter().all(|f| f.contains_key(g)))
        .map(|g| {
            let sum: f64 = files.iter().map(|f| f[g]).sum();
            (*g, sum / files.len() as f64)
        })
        .collect()
}

/// Parses `LABEL=FILE[,FILE...]`.
fn parse_series(s: &str) -> Result<(String, Vec<PathBuf>)> {
    let (label, files) = s
        .split_once('=')
        .with_context(|| format!("--series `{s}`: expected LABEL=FILE[,FILE...]"))?;
    let label = label.trim();
    if label.is_empty() {
        bail!("--series `{s}`: the label before `=` is empty");
    }
    let files: Vec<PathBuf> = files
        .split(',')
        .map(str::trim)
        .filter(|f| !f.is_empty())
        .map(PathBuf::from)
        .collect();
    if files.is_empty() {
        bail!("--series `{s}`: no file after `=`");
    }
    Ok((label.to_string(), files))
}

fn run_hypervolume(a: HypervolumeArgs) -> Result<()> {
    let mut series = Vec::new();
    for s in &a.series {
        let (label, paths) = parse_series(s)?;
        let files = paths
            .iter()
            .map(|p| read_history(p, a.column.as_deref()))
            .collect::<Result<Vec<_>>>()?;
        let mean = mean_series(&files);
        if mean.is_empty() {
            bail!("--series `{label}`: its files have no generation in common");
        }
        let label = if paths.len() > 1 {
            format!("{label} (mean of {})", paths.len())
        } else {
            label
        };
        series.push((label, mean));
    }
    ascent_plots::hypervolume_history(
        &a.out,
        &a.title,
        &series,
        &[],
        &a.reference_point,
        ascent_plots::Format::Auto,
    )
    .with_context(|| format!("--out {}", a.out.display()))?;
    if let Some(csv) = &a.csv_out {
        let mut gens: Vec<u64> = series
            .iter()
            .flat_map(|(_, s)| s.iter().map(|p| p.0))
            .collect();
        gens.sort_unstable();
        gens.dedup();
        let mut text = String::from("generation");
        for (label, _) in &series {
            text.push(',');
            text.push_str(&label.replace(',', ";"));
        }
        text.push('\n');
        let maps: Vec<BTreeMap<u64, f64>> = series
            .iter()
            .map(|(_, s)| s.iter().copied().collect())
            .collect();
        for g in gens {
            text.push_str(&g.to_string());
            for m in &maps {
                text.push(',');
                if let Some(v) = m.get(&g) {
                    text.push_str(&format!("{v:e}"));
                }
            }
            text.push('\n');
        }
        std::fs::write(csv, text).with_context(|| format!("--csv-out {}", csv.display()))?;
        eprintln!("wrote {}", csv.display());
    }
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
