//! Which samples a process runs: the campaign's fixed order, its shards and the sizes
//! selected.
//!
//! The full sample list is ordered by disorder (file order), then size (file order), then
//! index. `--shard I/N` (0-based, `0 ≤ I < N`, as Slurm's `SLURM_ARRAY_TASK_ID` with
//! `--array=0-(N-1)`) owns the samples at positions `I, I + N, I + 2N, …` of that list.

use crate::error::{Result, ensure};
use crate::spec::{Campaign, SampleId};

/// `--shard I/N`: 0-based shard `I` of `N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not I/N"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("`{i}` is not a shard number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("`{n}` is not a shard count"))?;
        if count == 0 || index >= count {
            return Err(format!(
                "shard {index}/{count}: need 0 ≤ I < N (shards are 0-based)"
            ));
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// The samples of this shard: positions `index, index + count, …`.
    pub fn select(&self, all: &[SampleId]) -> Vec<SampleId> {
        all.iter()
            .skip(self.index)
            .step_by(self.count)
            .copied()
            .collect()
    }
}

/// The samples a process runs: a [`Shard`] of the campaign's list, then the sizes between
/// `min_size` and `max_size` (both optional) of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Selection {
    /// The shard.
    pub shard: Shard,
    /// Only sizes `L ≥ min_size`.
    pub min_size: Option<usize>,
    /// Only sizes `L ≤ max_size`.
    pub max_size: Option<usize>,
}

impl Default for Selection {
    fn default() -> Self {
        Self {
            shard: Shard::ALL,
            min_size: None,
            max_size: None,
        }
    }
}

impl Selection {
    /// The selected samples of `campaign`, in the campaign's order; refused when `min_size`
    /// is above `max_size` (nothing would be selected).
    pub fn select(&self, campaign: &Campaign) -> Result<Vec<SampleId>> {
        if let (Some(min), Some(max)) = (self.min_size, self.max_size) {
            ensure!(
                min <= max,
                "--min-size {min} is above --max-size {max}: no size would run"
            );
        }
        let mut mine = self.shard.select(&campaign.samples());
        mine.retain(|s| self.min_size.is_none_or(|min| s.l >= min));
        mine.retain(|s| self.max_size.is_none_or(|max| s.l <= max));
        Ok(mine)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::tests::BASIC;

    #[test]
    fn shards_partition() {
        let c = Campaign::parse(BASIC, String::new()).unwrap();
        let all = c.samples();
        let mut joined: Vec<_> = (0..3)
            .flat_map(|i| Shard { index: i, count: 3 }.select(&all))
            .collect();
        joined.sort_by_key(|s| s.seed);
        let mut sorted = all.clone();
        sorted.sort_by_key(|s| s.seed);
        assert_eq!(joined, sorted);
        assert!("2/2".parse::<Shard>().is_err());
    }

    #[test]
    fn selection_by_shard_and_size() {
        let c = Campaign::parse(BASIC, String::new()).unwrap();
        let all = c.samples();
        assert_eq!(Selection::default().select(&c).unwrap(), all);
        let big = Selection {
            min_size: Some(5),
            ..Selection::default()
        };
        let got = big.select(&c).unwrap();
        assert_eq!(got.len(), 6);
        assert!(got.iter().all(|s| s.l == 5));
        let sharded = Selection {
            shard: Shard { index: 1, count: 2 },
            max_size: Some(4),
            ..Selection::default()
        };
        let got = sharded.select(&c).unwrap();
        let expected: Vec<_> = all
            .iter()
            .skip(1)
            .step_by(2)
            .filter(|s| s.l == 4)
            .copied()
            .collect();
        assert_eq!(got, expected);
        assert!(!got.is_empty());
        let none = Selection {
            min_size: Some(6),
            max_size: Some(5),
            ..Selection::default()
        };
        assert!(
            none.select(&c)
                .unwrap_err()
                .to_string()
                .contains("no size would run")
        );
    }
}
