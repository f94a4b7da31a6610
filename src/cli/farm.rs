//! The task index of a render farm: `--shard K/N` / `--shard auto/N`
//! (`texl render`) and `--frames auto/N` (`texl animate`), where `auto`
//! reads the index the scheduler gives each task, from the first of
//! [`INDEX_VARIABLES`] that is set.

/// The variables `auto` reads, in this order: texl's own (any farm, or a
/// shell loop; it overrides the others), Slurm job arrays'
/// (`sbatch --array=0-N`), Kubernetes Indexed Jobs'.
pub const INDEX_VARIABLES: [&str; 3] = [
    "TEXL_TASK_INDEX",
    "SLURM_ARRAY_TASK_ID",
    "JOB_COMPLETION_INDEX",
];

/// `K/N`, or `auto/N` (`index` then `None`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaskPart {
    pub index: Option<u32>,
    pub count: u32,
}

/// Parses `K/N` or `auto/N` (N ≥ 1; K is checked against N later, with the
/// variable it came from).
pub fn parse_task_part(text: &str) -> Result<TaskPart, String> {
    let (index, count) = text
        .split_once('/')
        .ok_or_else(|| format!("`{text}` is not K/N or auto/N"))?;
    let count: u32 = count
        .trim()
        .parse()
        .map_err(|_| format!("`{text}`: `{count}` is not a count"))?;
    if count == 0 {
        return Err(format!("`{text}`: the count must be at least 1"));
    }
    let index = match index.trim() {
        "auto" => None,
        index => Some(
            index
                .parse()
                .map_err(|_| format!("`{text}`: `{index}` is not an index (or `auto`)"))?,
        ),
    };
    Ok(TaskPart { index, count })
}

/// The index of `part` (`flag` names the option in messages), below its
/// count: K itself, or for `auto` the first set variable of
/// [`INDEX_VARIABLES`] read through `variable`. Also returns the variable
/// used, for the summary line.
pub fn resolve_task_index(
    flag: &str,
    part: TaskPart,
    variable: impl Fn(&str) -> Option<String>,
) -> Result<(u32, Option<&'static str>), String> {
    let count = part.count;
    let (index, source) = match part.index {
        Some(index) => (index, None),
        None => {
            let Some((name, value)) = INDEX_VARIABLES
                .iter()
                .find_map(|&name| variable(name).map(|value| (name, value)))
            else {
                return Err(format!(
                    "{flag} auto/{count}: no task index: none of {} is set (run it as a Slurm array task or a Kubernetes Indexed Job, or set TEXL_TASK_INDEX)",
                    INDEX_VARIABLES.join(", ")
                ));
            };
            let index = value.trim().parse::<u32>().map_err(|_| {
                format!("{flag} auto/{count}: {name}=`{value}` is not a task index")
            })?;
            (index, Some(name))
        }
    };
    if index >= count {
        let from = match source {
            Some(name) => format!("{name} is {index}"),
            None => format!("index {index}"),
        };
        return Err(format!(
            "{flag} {}/{count}: {from}, not below {count} (indices count from 0: 0 to {})",
            part.index.map_or("auto".to_string(), |i| i.to_string()),
            count - 1
        ));
    }
    Ok((index, source))
}

/// [`resolve_task_index`] from the process environment.
pub fn task_index_from_environment(
    flag: &str,
    part: TaskPart,
) -> Result<(u32, Option<&'static str>), String> {
    resolve_task_index(flag, part, |name| std::env::var(name).ok())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_parse_and_resolve_in_variable_order() {
        assert_eq!(
            parse_task_part("3/7"),
            Ok(TaskPart {
                index: Some(3),
                count: 7
            })
        );
        let auto = parse_task_part("auto/4").unwrap();
        assert_eq!(auto.index, None);
        for bad in ["3", "a/2", "1/0", "1/x", "-1/2"] {
            assert!(parse_task_part(bad).is_err(), "{bad}");
        }
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(key, _)| *key == name)
                    .map(|(_, value)| value.to_string())
            }
        };
        let both = env(&[("SLURM_ARRAY_TASK_ID", "2"), ("TEXL_TASK_INDEX", "1")]);
        assert_eq!(
            resolve_task_index("--shard", auto, both),
            Ok((1, Some("TEXL_TASK_INDEX")))
        );
        let kubernetes = env(&[("JOB_COMPLETION_INDEX", "3")]);
        assert_eq!(
            resolve_task_index("--shard", auto, kubernetes),
            Ok((3, Some("JOB_COMPLETION_INDEX")))
        );
        let error = resolve_task_index("--shard", auto, env(&[])).unwrap_err();
        assert!(error.contains("SLURM_ARRAY_TASK_ID"), "{error}");
        let error =
            resolve_task_index("--shard", auto, env(&[("SLURM_ARRAY_TASK_ID", "4")])).unwrap_err();
        assert!(
            error.contains("SLURM_ARRAY_TASK_ID is 4, not below 4"),
            "{error}"
        );
    }
}
