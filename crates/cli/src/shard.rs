//! `--shard K/N`: a deterministic split of a command's independent work units (chart
//! rows, Floquet-map lines, sweep directions) among N runs, and the owned JSON schema
//! header that `geardyn merge` reads back.

use crate::error::{CliError, CliResult};
use serde::{Deserialize, Serialize};

/// Shard K of N (1-based K).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct Shard {
    /// This shard, 1 ..= n.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

/// Most shards of one run.
const MAX_SHARDS: usize = 100_000;

impl Shard {
    /// Parse `K/N`.
    pub fn parse(spec: &str) -> CliResult<Self> {
        let bad = |why: &str| CliError::BadInput(format!("--shard {spec:?}: {why}"));
        let (k, n) = spec
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, e.g. 2/8"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| bad("K must be a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N must be a whole number"))?;
        if n == 0 || n > MAX_SHARDS {
            return Err(bad("N must be between 1 and 100000"));
        }
        if k == 0 || k > n {
            return Err(bad("K must be between 1 and N"));
        }
        Ok(Self { k, n })
    }

    /// The rules of [`Shard::parse`] for a shard read back from a file.
    ///
    /// # Errors
    /// Why it breaks them.
    pub fn check(&self) -> Result<(), String> {
        if self.n == 0 || self.n > MAX_SHARDS {
            return Err(format!("n = {} must be between 1 and {MAX_SHARDS}", self.n));
        }
        if self.k == 0 || self.k > self.n {
            return Err(format!(
                "k = {} must be between 1 and n = {}",
                self.k, self.n
            ));
        }
        Ok(())
    }

    /// Parse an optional `--shard`.
    pub fn from_arg(spec: Option<&str>) -> CliResult<Option<Self>> {
        spec.map(Self::parse).transpose()
    }

    /// Unit `u` (0-based) belongs to shard `u mod N + 1`: units are dealt out in turn,
    /// so neighbouring rows (of similar cost) land on different shards.
    pub fn owns(&self, unit: usize) -> bool {
        unit % self.n == self.k - 1
    }

    /// The units of `0..count` this shard computes.
    pub fn units(&self, count: usize) -> Vec<usize> {
        (0..count).filter(|&u| self.owns(u)).collect()
    }
}

/// The units of `0..count` of an optional shard (all without one).
pub(crate) fn units(shard: Option<Shard>, count: usize) -> Vec<usize> {
    match shard {
        Some(s) => s.units(count),
        None => (0..count).collect(),
    }
}

/// `{"name": ..., "version": ...}`, owned, so that documents can be read back.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct DocSchema {
    /// e.g. `geardyn.chart`.
    pub name: String,
    /// Bumped on any incompatible change.
    pub version: u32,
}

impl DocSchema {
    pub fn new(name: &str, version: u32) -> Self {
        Self {
            name: name.to_string(),
            version,
        }
    }
}
