//! `--shard K/N` and `--shard slurm` of `run`: the flag, or the Slurm job array's environment,
//! translated into a [`Shard`] of the grid.

use super::error::CliError;
use crate::sweep::input::grid::Shard;

/// Parses `--shard`: `K/N` (0 <= K < N) or `slurm`, which reads the job array's variables from
/// the environment (see [`shard_from_slurm`]).
pub fn parse_shard(text: &str) -> Result<Shard, CliError> {
    if text == "slurm" {
        return shard_from_slurm(|name| std::env::var(name).ok());
    }
    Shard::parse(text).map_err(|e| CliError::usage("--shard", text, e.to_string()))
}

/// The shard of a Slurm array task, from the variables Slurm sets (`var` looks one up).
///
/// `SLURM_ARRAY_TASK_COUNT` is the number of tasks (not the highest index + 1), so the shard
/// is K = (`SLURM_ARRAY_TASK_ID` - `SLURM_ARRAY_TASK_MIN`) / `SLURM_ARRAY_TASK_STEP` of
/// N = `SLURM_ARRAY_TASK_COUNT`: `--array=0-3`, `--array=1-4` and `--array=0-6:2` all give the
/// shards 0/4 to 3/4. An array that is not one evenly stepped range (`--array=1,3,7`, where
/// Slurm reports step 1 but MAX - MIN + 1 is not the count) cannot be mapped onto K/N and is
/// refused; rerun single shards with an explicit `--shard K/N`.
pub fn shard_from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Shard, CliError> {
    let read = |name: &str| -> Result<Option<usize>, CliError> {
        var(name)
            .map(|v| {
                v.trim()
                    .parse::<usize>()
                    .map_err(|_| CliError::usage(name, &v, "must be a non-negative integer"))
            })
            .transpose()
    };
    let required = |name: &str| -> Result<usize, CliError> {
        read(name)?.ok_or_else(|| {
            CliError::usage(
                "--shard",
                "slurm",
                format!("{name} is not set (not inside a Slurm job array task?)"),
            )
        })
    };
    let id = required("SLURM_ARRAY_TASK_ID")?;
    let count = required("SLURM_ARRAY_TASK_COUNT")?;
    let min = read("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
    let step = read("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
    if step == 0 {
        return Err(CliError::usage(
            "SLURM_ARRAY_TASK_STEP",
            0,
            "must be at least 1",
        ));
    }
    let offset = id.checked_sub(min).ok_or_else(|| {
        CliError::usage(
            "SLURM_ARRAY_TASK_ID",
            id,
            format!("is below SLURM_ARRAY_TASK_MIN = {min}"),
        )
    })?;
    if offset % step != 0 {
        return Err(CliError::usage(
            "SLURM_ARRAY_TASK_ID",
            id,
            format!(
                "is not SLURM_ARRAY_TASK_MIN = {min} plus a multiple of SLURM_ARRAY_TASK_STEP = {step}"
            ),
        ));
    }
    if let Some(max) = read("SLURM_ARRAY_TASK_MAX")?
        && (max < min || (max - min) / step + 1 != count)
    {
        return Err(CliError::usage(
            "--shard",
            "slurm",
            format!(
                "the array ({min} to {max} step {step}) is not one range of SLURM_ARRAY_TASK_COUNT = {count} tasks; \
                 submit --array=0-{} or give --shard K/N",
                count.saturating_sub(1)
            ),
        ));
    }
    Shard::new(offset / step, count).map_err(|e| CliError::usage("--shard", "slurm", e.to_string()))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// The shard for the array task `id` of an array Slurm describes by `min`, `max`, `step`
    /// and `count` (as it sets them for `--array=min-max:step`).
    fn slurm(
        id: usize,
        min: usize,
        max: usize,
        step: usize,
        count: usize,
    ) -> Result<Shard, CliError> {
        let vars = BTreeMap::from([
            ("SLURM_ARRAY_TASK_ID", id.to_string()),
            ("SLURM_ARRAY_TASK_MIN", min.to_string()),
            ("SLURM_ARRAY_TASK_MAX", max.to_string()),
            ("SLURM_ARRAY_TASK_STEP", step.to_string()),
            ("SLURM_ARRAY_TASK_COUNT", count.to_string()),
        ]);
        shard_from_slurm(|name| vars.get(name).cloned())
    }

    #[test]
    fn slurm_arrays_map_onto_shards_by_position() {
        // --array=0-3, --array=1-4 and --array=0-6:2: four tasks, shards 0/4..3/4 in order.
        for (first, step) in [(0, 1), (1, 1), (0, 2), (5, 3)] {
            let max = first + 3 * step;
            let shards: Vec<Shard> = (0..4)
                .map(|k| slurm(first + k * step, first, max, step, 4).unwrap())
                .collect();
            let expected: Vec<Shard> = (0..4).map(|k| Shard::new(k, 4).unwrap()).collect();
            assert_eq!(shards, expected, "--array={first}-{max}:{step}");
        }
        // The largest array Slurm's default MaxArraySize (1001) allows: indices 0..=1000.
        assert_eq!(
            slurm(1000, 0, 1000, 1, 1001).unwrap(),
            Shard::new(1000, 1001).unwrap()
        );
    }

    #[test]
    fn slurm_variables_that_are_not_one_range_are_refused() {
        // --array=1,3,7: Slurm reports step 1, min 1, max 7, count 3.
        let err = slurm(3, 1, 7, 1, 3).unwrap_err().to_string();
        assert!(err.contains("not one range"), "{err}");
        // A task id off the step, or below the minimum.
        assert!(slurm(3, 0, 6, 2, 4).is_err());
        assert!(slurm(0, 1, 4, 1, 4).is_err());
        // Not inside an array task at all.
        let err = shard_from_slurm(|_| None).unwrap_err().to_string();
        assert!(err.contains("SLURM_ARRAY_TASK_ID is not set"), "{err}");
        // Garbage in a variable names the variable and the value.
        let err = shard_from_slurm(|name| {
            Some(
                if name == "SLURM_ARRAY_TASK_COUNT" {
                    "four"
                } else {
                    "0"
                }
                .to_string(),
            )
        })
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("SLURM_ARRAY_TASK_COUNT") && err.contains("four"),
            "{err}"
        );
        // Without MIN/MAX/STEP (older Slurm), the id is the shard.
        let vars = BTreeMap::from([
            ("SLURM_ARRAY_TASK_ID", "2".to_string()),
            ("SLURM_ARRAY_TASK_COUNT", "3".to_string()),
        ]);
        assert_eq!(
            shard_from_slurm(|n| vars.get(n).cloned()).unwrap(),
            Shard::new(2, 3).unwrap()
        );
    }

    #[test]
    fn explicit_shards_are_validated() {
        assert_eq!(parse_shard("1/4").unwrap(), Shard::new(1, 4).unwrap());
        for bad in ["4/4", "-1/4", "1/0", "1", "a/b"] {
            let err = parse_shard(bad).unwrap_err().to_string();
            assert!(err.contains("--shard") && err.contains(bad), "{bad}: {err}");
        }
    }
}
