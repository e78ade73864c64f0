//! Running `kicad-cli` (KiCad 9): design-rule check with its JSON report parsed into counts.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde::Serialize;

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(
        "kicad-cli was not found on PATH (needed for --drc / --fab). Install KiCad 9, e.g. on Debian 12: \
         enable bookworm-backports and run `apt-get install -t bookworm-backports --no-install-recommends kicad` \
         (see README, \"KiCad\")"
    )]
    NotInstalled,
    #[error("kicad-cli failed on {path}: {message}")]
    Failed { path: PathBuf, message: String },
}

/// What DRC found, by type, plus the totals scripts read.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct DrcSummary {
    pub violations: usize,
    pub unconnected: usize,
    /// `type` → count, sorted.
    pub by_type: std::collections::BTreeMap<String, usize>,
    pub seconds: f64,
    /// The boards these counts are over (the board files as written).
    pub boards: Vec<String>,
}

impl DrcSummary {
    /// The counts of several boards' checks added up (their boards listed in order).
    pub(crate) fn total<'a>(parts: impl IntoIterator<Item = &'a DrcSummary>) -> DrcSummary {
        let mut t = DrcSummary::default();
        for p in parts {
            t.violations += p.violations;
            t.unconnected += p.unconnected;
            for (k, n) in &p.by_type {
                *t.by_type.entry(k.clone()).or_default() += n;
            }
            t.seconds += p.seconds;
            t.boards.extend(p.boards.iter().cloned());
        }
        t
    }
}

/// The `kicad-cli` binary, if installed (`PCBEND_KICAD_CLI` overrides the lookup).
pub fn find() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("PCBEND_KICAD_CLI") {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("kicad-cli"))
        .find(|p| p.is_file())
}

fn command(bin: &Path) -> Command {
    let mut c = Command::new(bin);
    // kicad-cli refuses to run without HOME
    if std::env::var_os("HOME").is_none() {
        c.env("HOME", std::env::temp_dir());
    }
    c
}

/// Runs DRC on a board as written (its `.kicad_pro` must sit beside it) and parses the
/// report. The zones carry pcbend's fills (`crate::fill`); kicad-cli 9 checks them as stored.
pub(crate) fn drc(board: &Path) -> Result<DrcSummary, CliError> {
    let bin = find().ok_or(CliError::NotInstalled)?;
    let report = board.with_extension("drc.json");
    let t = crate::clock::Instant::now();
    let out = command(&bin)
        .args(["pcb", "drc", "--format", "json", "--severity-all", "-o"])
        .arg(&report)
        .arg(board)
        .output()
        .map_err(|e| CliError::Failed {
            path: board.to_path_buf(),
            message: e.to_string(),
        })?;
    let seconds = t.elapsed().as_secs_f64();
    let text = std::fs::read_to_string(&report).map_err(|e| CliError::Failed {
        path: board.to_path_buf(),
        message: format!(
            "no report ({e}); stderr: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ),
    })?;
    let mut s = parse_report(&text).map_err(|message| CliError::Failed {
        path: board.to_path_buf(),
        message,
    })?;
    s.seconds = seconds;
    s.boards = vec![board.display().to_string()];
    Ok(s)
}

/// Counts violations and unconnected items of a DRC JSON report.
pub fn parse_report(text: &str) -> Result<DrcSummary, String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let list = |k: &str| {
        v.get(k)
            .and_then(|x| x.as_array())
            .cloned()
            .unwrap_or_default()
    };
    let viol = list("violations");
    let unc = list("unconnected_items");
    let mut by_type = std::collections::BTreeMap::new();
    for x in viol.iter().chain(&unc) {
        let t = x
            .get("type")
            .and_then(|t| t.as_str())
            .unwrap_or("?")
            .to_string();
        *by_type.entry(t).or_default() += 1;
    }
    Ok(DrcSummary {
        violations: viol.len(),
        unconnected: unc.len(),
        by_type,
        seconds: 0.0,
        boards: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn parses_counts() {
        let j = r#"{"violations":[{"type":"clearance"},{"type":"clearance"},{"type":"track_dangling"}],
                    "unconnected_items":[{"type":"unconnected_items"}]}"#;
        let s = super::parse_report(j).unwrap();
        assert_eq!((s.violations, s.unconnected), (3, 1));
        assert_eq!(s.by_type["clearance"], 2);
    }
}
