//! Rendering across machines from the command line: `texl render --shard
//! K/N` and `texl merge` give the single-machine image byte for byte (trace
//! and raster, PNG and EXR, N = 1, 2, 7 and more shards than bands);
//! missing, duplicated, foreign, truncated and damaged shards fail naming
//! the file; `auto/N` reads the farm's task index; `texl animate --frames
//! A..B | --frame K | auto/N` and `--assemble`; the Slurm scripts run as
//! plain scripts with Slurm's variables; and the Kubernetes Jobs' command
//! lines, run as the pods would run them, merge to the local render.
//!
//! `deploy/slurm/test-local.sh` (run from `.ci/run`) submits the same
//! scripts to a real one-node Slurm.

mod common;

use common::cli::{path, scratch_dir, stderr};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const INDEX_VARIABLES: [&str; 3] = [
    "TEXL_TASK_INDEX",
    "SLURM_ARRAY_TASK_ID",
    "JOB_COMPLETION_INDEX",
];

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn deploy(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("deploy")
        .join(name)
}

/// `texl ARGS…` with no task index in its environment but `variables`
/// (the test may itself run inside a Slurm job).
fn texl_with(args: &[&str], variables: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_texl"));
    command.args(args);
    for name in INDEX_VARIABLES {
        command.env_remove(name);
    }
    for (name, value) in variables {
        command.env(name, value);
    }
    command.output().unwrap()
}

fn texl(args: &[&str]) -> Output {
    texl_with(args, &[])
}

#[track_caller]
fn succeed(output: Output) -> String {
    let text = stderr(&output);
    assert!(output.status.success(), "{text}");
    text
}

#[track_caller]
fn fail_with(output: Output, code: i32, fragments: &[&str]) -> String {
    let text = stderr(&output);
    assert_eq!(output.status.code(), Some(code), "{text}");
    for fragment in fragments {
        assert!(text.contains(fragment), "`{fragment}` not in: {text}");
    }
    text
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

/// The marble sphere, small: 45 rows are 12 bands of 4 rows, the last of
/// one row; the tent filter makes every band reach its neighbours' rows.
const SCENE_ARGS: [&str; 4] = ["--size", "37x45", "--spp", "4"];

fn scene_args<'a>(scene: &'a Path, mode: &'a str) -> Vec<&'a str> {
    let mut args = vec!["--scene", path(scene), "--mode", mode];
    args.extend(SCENE_ARGS);
    args
}

/// Renders the `count` shards of `args` into `dir` as part_K.texlshard.
fn render_shards(dir: &Path, args: &[&str], count: u32) -> Vec<PathBuf> {
    (0..count)
        .map(|index| {
            let shard = dir.join(format!("part_{index}.texlshard"));
            let part = format!("{index}/{count}");
            let mut full = vec!["render"];
            full.extend(args);
            full.extend(["--shard", &part, "-o", path(&shard)]);
            succeed(texl(&full));
            shard
        })
        .collect()
}

fn merge(shards: &[PathBuf], output: &Path) -> Output {
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|shard| path(shard)));
    args.extend(["-o", path(output)]);
    texl(&args)
}

#[test]
fn merged_shards_equal_the_single_render_byte_for_byte() {
    let dir = scratch_dir("cli_cluster", "byte_identical");
    let scene = example("marble_sphere.toml");
    for mode in ["trace", "raster"] {
        let args = scene_args(&scene, mode);
        let mut references = Vec::new();
        for extension in ["png", "exr"] {
            let reference = dir.join(format!("{mode}_local.{extension}"));
            let mut full = vec!["render"];
            full.extend(&args);
            full.extend(["-o", path(&reference)]);
            succeed(texl(&full));
            references.push((extension, read(&reference)));
        }
        // 13 shards for 12 bands: one shard owns none, and merges all the same.
        for count in [1u32, 2, 7, 13] {
            let shard_dir = dir.join(format!("{mode}_{count}"));
            std::fs::create_dir_all(&shard_dir).unwrap();
            // Shards on one thread, the reference on all: the bytes agree.
            let mut one_thread = args.clone();
            one_thread.extend(["--threads", "1"]);
            let shards = render_shards(&shard_dir, &one_thread, count);
            for (extension, reference) in &references {
                let merged = shard_dir.join(format!("merged.{extension}"));
                let summary = succeed(merge(&shards, &merged));
                assert!(
                    summary.contains(&format!("{count} shards, 37x45, 4 spp, {mode}")),
                    "{summary}"
                );
                assert!(
                    read(&merged) == *reference,
                    "{mode}, {count} shards, {extension}: not the single render's bytes"
                );
            }
            // A directory stands for its shards.
            let merged = shard_dir.join("from_directory.png");
            succeed(texl(&["merge", path(&shard_dir), "-o", path(&merged)]));
            assert!(read(&merged) == references[0].1);
        }
        // A shard alone is not the image: the test above can fail.
        let alone = dir.join(format!("{mode}_alone.png"));
        let shard = render_shards(&dir, &args, 2);
        let partial = texl(&["merge", path(&shard[0]), "-o", path(&alone)]);
        fail_with(partial, 1, &["missing shard 1 of 2"]);
    }
}

#[test]
fn bad_shard_sets_fail_naming_the_file_and_write_nothing() {
    let dir = scratch_dir("cli_cluster", "bad_shards");
    // The scene and its script in a directory of their own, so a changed
    // script makes a foreign shard.
    let scene = dir.join("marble_sphere.toml");
    std::fs::copy(example("marble_sphere.toml"), &scene).unwrap();
    std::fs::copy(example("marble.texl"), dir.join("marble.texl")).unwrap();
    let args = scene_args(&scene, "trace");
    let shards = render_shards(&dir, &args, 3);
    let output = dir.join("out.png");
    let good = || shards.clone();

    // Missing.
    fail_with(
        merge(&[shards[0].clone(), shards[2].clone()], &output),
        1,
        &["missing shard 1 of 3", "part_0.texlshard"],
    );
    // Duplicated (a copy under another name).
    let copy = dir.join("copy.texlshard");
    std::fs::copy(&shards[1], &copy).unwrap();
    let mut doubled = good();
    doubled.push(copy.clone());
    fail_with(
        merge(&doubled, &output),
        1,
        &["copy.texlshard: shard 1/3 again", "part_1.texlshard"],
    );
    // Truncated, at the end or in the header, and damaged in the middle.
    let bytes = read(&shards[2]);
    for (name, length) in [("cut.texlshard", bytes.len() - 100), ("head.texlshard", 20)] {
        let cut = dir.join(name);
        std::fs::write(&cut, &bytes[..length]).unwrap();
        let set = [shards[0].clone(), shards[1].clone(), cut];
        fail_with(merge(&set, &output), 1, &[name, "truncated shard"]);
    }
    let mut flipped = bytes.clone();
    let middle = flipped.len() / 2;
    flipped[middle] ^= 0x01;
    let damaged = dir.join("damaged.texlshard");
    std::fs::write(&damaged, &flipped).unwrap();
    let set = [shards[0].clone(), shards[1].clone(), damaged];
    fail_with(
        merge(&set, &output),
        1,
        &["damaged.texlshard: damaged shard (checksum mismatch)"],
    );
    // Not a shard at all.
    let picture = dir.join("picture.texlshard");
    std::fs::write(&picture, b"\x89PNG\r\n\x1a\n not a shard").unwrap();
    fail_with(
        merge(&[picture], &output),
        1,
        &["picture.texlshard: not a texl shard file"],
    );
    // Absent.
    fail_with(
        merge(&[dir.join("absent.texlshard")], &output),
        1,
        &["absent.texlshard"],
    );
    // Foreign: other settings, another scene, the same scene with its
    // script edited.
    let other_spp = dir.join("other_spp.texlshard");
    let mut changed = args.clone();
    let last = changed.len() - 1;
    changed[last] = "2";
    succeed(texl(
        &[
            &["render"],
            &changed[..],
            &["--shard", "1/3", "-o", path(&other_spp)],
        ]
        .concat(),
    ));
    fail_with(
        merge(&[shards[0].clone(), other_spp, shards[2].clone()], &output),
        1,
        &[
            "other_spp.texlshard: a shard of another render than",
            "samples per pixel 2, not 4",
        ],
    );
    let other_scene = dir.join("other_scene.texlshard");
    let checker = example("checker_sphere.toml");
    succeed(texl(
        &[
            &["render"],
            &scene_args(&checker, "trace")[..],
            &["--shard", "1/3", "-o", path(&other_scene)],
        ]
        .concat(),
    ));
    fail_with(
        merge(
            &[shards[0].clone(), other_scene, shards[2].clone()],
            &output,
        ),
        1,
        &["other_scene.texlshard: a shard of another render"],
    );
    let script = dir.join("marble.texl");
    let mut text = std::fs::read_to_string(&script).unwrap();
    text.push_str("\n// edited\n");
    std::fs::write(&script, text).unwrap();
    let edited = dir.join("edited.texlshard");
    succeed(texl(
        &[
            &["render"],
            &args[..],
            &["--shard", "2/3", "-o", path(&edited)],
        ]
        .concat(),
    ));
    fail_with(
        merge(&[shards[0].clone(), shards[1].clone(), edited], &output),
        1,
        &[
            "edited.texlshard: a shard of another render",
            "marble.texl has other contents",
        ],
    );
    assert!(
        !output.exists(),
        "a failed merge wrote {}",
        output.display()
    );
    // A good merge, then a failed one leaves it untouched.
    succeed(merge(&good(), &output));
    let before = read(&output);
    fail_with(merge(&good()[..2], &output), 1, &["missing shard 2 of 3"]);
    assert!(read(&output) == before);
    // A shard must go to a .texlshard file; the output of merge must be an image.
    fail_with(
        texl(
            &[
                &["render"],
                &args[..],
                &["--shard", "0/3", "-o", path(&dir.join("x.png"))],
            ]
            .concat(),
        ),
        2,
        &["--shard writes a .texlshard file"],
    );
    fail_with(
        merge(&good(), &dir.join("out.texlshard")),
        2,
        &["unknown image extension"],
    );
    fail_with(
        texl(
            &[
                &["render"],
                &args[..],
                &["--shard", "3/3", "-o", path(&dir.join("x.texlshard"))],
            ]
            .concat(),
        ),
        2,
        &["--shard 3/3", "not below 3"],
    );
}

#[test]
fn auto_reads_the_task_index_of_texl_slurm_or_kubernetes() {
    let dir = scratch_dir("cli_cluster", "auto_index");
    let scene = example("marble_sphere.toml");
    let args = scene_args(&scene, "trace");
    let reference = dir.join("local.png");
    succeed(texl(
        &[&["render"], &args[..], &["-o", path(&reference)]].concat(),
    ));
    // The pattern's frame number becomes the shard index.
    let pattern = dir.join("part_%04d.texlshard");
    let render_auto = |variables: &[(&str, &str)]| {
        texl_with(
            &[
                &["render"],
                &args[..],
                &["--shard", "auto/3", "-o", path(&pattern)],
            ]
            .concat(),
            variables,
        )
    };
    let slurm = succeed(render_auto(&[("SLURM_ARRAY_TASK_ID", "0")]));
    assert!(
        slurm.contains("shard 0/3 (from SLURM_ARRAY_TASK_ID)"),
        "{slurm}"
    );
    let kubernetes = succeed(render_auto(&[("JOB_COMPLETION_INDEX", "1")]));
    assert!(
        kubernetes.contains("part_0001.texlshard: shard 1/3 (from JOB_COMPLETION_INDEX)"),
        "{kubernetes}"
    );
    // texl's own variable wins over the farm's.
    let own = succeed(render_auto(&[
        ("SLURM_ARRAY_TASK_ID", "0"),
        ("TEXL_TASK_INDEX", "2"),
    ]));
    assert!(own.contains("shard 2/3 (from TEXL_TASK_INDEX)"), "{own}");
    let shards: Vec<PathBuf> = (0..3)
        .map(|index| dir.join(format!("part_{index:04}.texlshard")))
        .collect();
    let merged = dir.join("merged.png");
    succeed(merge(&shards, &merged));
    assert!(read(&merged) == read(&reference));

    fail_with(
        render_auto(&[]),
        2,
        &[
            "--shard auto/3: no task index",
            "TEXL_TASK_INDEX, SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX",
        ],
    );
    fail_with(
        render_auto(&[("SLURM_ARRAY_TASK_ID", "3")]),
        2,
        &["SLURM_ARRAY_TASK_ID is 3, not below 3"],
    );
    fail_with(
        render_auto(&[("JOB_COMPLETION_INDEX", "one")]),
        2,
        &["JOB_COMPLETION_INDEX=`one` is not a task index"],
    );
}

const FLAME_ARGS: [&str; 6] = ["--size", "24x32", "--spp", "2", "--fps", "8"];

fn flame<'a>() -> Vec<&'a str> {
    let flame: &'static str = Box::leak(
        example("flame.texl")
            .to_str()
            .unwrap()
            .to_string()
            .into_boxed_str(),
    );
    let mut args = vec!["animate", flame];
    args.extend(FLAME_ARGS);
    args
}

#[test]
fn frames_rendered_apart_are_the_sequence_and_assemble_to_its_gif() {
    let dir = scratch_dir("cli_cluster", "frames");
    let whole = dir.join("whole");
    let parts = dir.join("parts");
    std::fs::create_dir_all(&whole).unwrap();
    std::fs::create_dir_all(&parts).unwrap();
    let gif = dir.join("direct.gif");
    succeed(texl(
        &[&flame()[..], &["--frames", "5", "-o", path(&gif)]].concat(),
    ));
    let whole_pattern = whole.join("f_%04d.png");
    succeed(texl(
        &[&flame()[..], &["--frames", "5", "-o", path(&whole_pattern)]].concat(),
    ));
    // Frames 0-1 as a range, 2 alone, 3 and 4 by task index.
    let pattern = parts.join("frame_%04d.png");
    let out = ["-o", path(&pattern)];
    let range = succeed(texl(
        &[&flame()[..], &["--frames", "0..1"], &out[..]].concat(),
    ));
    assert!(range.contains("2 frames (numbers 0..1)"), "{range}");
    succeed(texl(&[&flame()[..], &["--frame", "2"], &out[..]].concat()));
    for (variable, index) in [("SLURM_ARRAY_TASK_ID", "3"), ("JOB_COMPLETION_INDEX", "4")] {
        let task = succeed(texl_with(
            &[&flame()[..], &["--frames", "auto/5"], &out[..]].concat(),
            &[(variable, index)],
        ));
        assert!(task.contains(&format!("from {variable}")), "{task}");
    }
    for index in 0..5 {
        let part = parts.join(format!("frame_{index:04}.png"));
        assert!(
            read(&part) == read(&whole.join(format!("f_{index:04}.png"))),
            "frame {index} rendered apart differs"
        );
    }
    let assembled = dir.join("assembled.gif");
    let report = succeed(texl(&[
        "animate",
        "--assemble",
        path(&parts),
        "--frames",
        "5",
        "--fps",
        "8",
        "-o",
        path(&assembled),
    ]));
    assert!(report.contains("frames 0..4"), "{report}");
    assert!(
        read(&assembled) == read(&gif),
        "the assembled GIF is not the direct one"
    );
    // Without --frames: from the lowest frame to the highest found.
    let inferred = dir.join("inferred.gif");
    succeed(texl(&[
        "animate",
        "--assemble",
        path(&parts),
        "--fps",
        "8",
        "-o",
        path(&inferred),
    ]));
    assert!(read(&inferred) == read(&gif));

    // Missing frames are named; nothing is written.
    std::fs::remove_file(parts.join("frame_0002.png")).unwrap();
    std::fs::remove_file(parts.join("frame_0004.png")).unwrap();
    let missing = dir.join("missing.gif");
    fail_with(
        texl(&[
            "animate",
            "--assemble",
            path(&parts),
            "--frames",
            "5",
            "-o",
            path(&missing),
        ]),
        1,
        &["missing frames 2, 4 of 0..4"],
    );
    fail_with(
        texl(&[
            "animate",
            "--assemble",
            path(&parts),
            "--frames",
            "0..6",
            "-o",
            path(&missing),
        ]),
        1,
        &["missing frames 2, 4-6 of 0..6"],
    );
    assert!(!missing.exists());
    // Part of an animation goes to a PNG sequence, not a GIF of its own.
    fail_with(
        texl(
            &[
                &flame()[..],
                &["--frames", "2..3", "-o", path(&dir.join("part.gif"))],
            ]
            .concat(),
        ),
        2,
        &["part of an animation", "--assemble"],
    );
    fail_with(
        texl_with(
            &[&flame()[..], &["--frames", "auto/5"], &out[..]].concat(),
            &[],
        ),
        2,
        &["--frames auto/5: no task index"],
    );
    fail_with(
        texl(&[&flame()[..], &["--frames", "3..1"], &out[..]].concat()),
        2,
        &["from A up to B"],
    );
}

#[test]
fn slurm_scripts_run_as_plain_scripts_given_slurm_variables() {
    let dir = scratch_dir("cli_cluster", "slurm_scripts");
    let scene = example("marble_sphere.toml");
    let reference = dir.join("local.png");
    let mut args = vec!["render", "--scene", path(&scene)];
    args.extend(SCENE_ARGS);
    succeed(texl(&[&args[..], &["-o", path(&reference)]].concat()));
    let shards = dir.join("shards");
    let run = |script: &str, arguments: &[&str], variables: &[(&str, &str)]| {
        let mut command = Command::new("bash");
        command
            .arg(deploy(&format!("slurm/{script}")))
            .args(arguments)
            .env("TEXL", env!("CARGO_BIN_EXE_texl"));
        for name in INDEX_VARIABLES {
            command.env_remove(name);
        }
        command.envs(variables.iter().copied());
        let output = command.output().unwrap();
        assert!(output.status.success(), "{script}: {}", stderr(&output));
    };
    for index in ["0", "1", "2"] {
        run(
            "render-shards.sbatch",
            &[&[path(&shards), "--scene", path(&scene)], &SCENE_ARGS[..]].concat(),
            &[
                ("SLURM_ARRAY_TASK_ID", index),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ],
        );
    }
    let merged = dir.join("merged.png");
    run("merge.sbatch", &[path(&shards), path(&merged)], &[]);
    assert!(read(&merged) == read(&reference));

    let frames = dir.join("frames");
    let flame = example("flame.texl");
    let direct = dir.join("direct.gif");
    succeed(texl(
        &[
            &["animate", path(&flame)],
            &FLAME_ARGS[..],
            &["--frames", "3", "-o", path(&direct)],
        ]
        .concat(),
    ));
    for index in ["0", "1", "2"] {
        run(
            "render-frames.sbatch",
            &[&[path(&frames), path(&flame)], &FLAME_ARGS[..]].concat(),
            &[
                ("SLURM_ARRAY_TASK_ID", index),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ],
        );
    }
    let assembled = dir.join("assembled.gif");
    run(
        "assemble.sbatch",
        &[path(&frames), "3", path(&assembled), "--fps", "8"],
        &[],
    );
    assert!(read(&assembled) == read(&direct));
}

/// The fields of one Kubernetes Job file this test relies on, read line
/// by line (the files are small and written in one style: block mappings,
/// every command a JSON-style flow sequence).
#[derive(Debug, Default)]
struct JobFile {
    kind: Option<String>,
    completion_mode: Option<String>,
    completions: Option<u32>,
    parallelism: Option<u32>,
    restart_policy: Option<String>,
    /// Every container's command, init containers first (file order).
    commands: Vec<Vec<String>>,
    mount_paths: Vec<String>,
    claim_names: Vec<String>,
}

fn read_job(name: &str) -> JobFile {
    let text = std::fs::read_to_string(deploy(&format!("kubernetes/{name}"))).unwrap();
    let mut job = JobFile::default();
    for line in text.lines() {
        let line = line.trim().trim_start_matches("- ");
        if line.starts_with('#') {
            continue;
        }
        let Some((key, value)) = line.split_once(':') else {
            continue;
        };
        let value = value.trim().to_string();
        match key {
            "kind" => job.kind = Some(value),
            "completionMode" => job.completion_mode = Some(value),
            "completions" => job.completions = Some(value.parse().unwrap()),
            "parallelism" => job.parallelism = Some(value.parse().unwrap()),
            "restartPolicy" => job.restart_policy = Some(value),
            "command" => job.commands.push(serde_json::from_str(&value).unwrap()),
            "mountPath" => job.mount_paths.push(value),
            "claimName" => job.claim_names.push(value),
            _ => {}
        }
    }
    job
}

/// Runs a pod's commands as Kubernetes would, with /shared at `shared`,
/// `texl` the binary under test, JOB_COMPLETION_INDEX set when `index` is,
/// and `speed` (a smaller size) appended to texl's arguments.
fn run_pod(job: &JobFile, shared: &Path, index: Option<u32>, speed: &[&str]) {
    for command in &job.commands {
        let arguments: Vec<String> = command
            .iter()
            .map(|argument| argument.replace("/shared", path(shared)))
            .collect();
        let (program, arguments) = arguments.split_first().unwrap();
        let mut process = match program.as_str() {
            "texl" => Command::new(env!("CARGO_BIN_EXE_texl")),
            "mkdir" => Command::new("mkdir"),
            other => panic!("a pod runs `{other}`"),
        };
        process.args(arguments);
        if program == "texl" {
            process.args(speed);
        }
        for name in INDEX_VARIABLES {
            process.env_remove(name);
        }
        if let Some(index) = index {
            process.env("JOB_COMPLETION_INDEX", index.to_string());
        }
        let output = process.output().unwrap();
        assert!(output.status.success(), "{command:?}: {}", stderr(&output));
    }
}

/// The argument after `flag` in a command.
fn argument_after<'a>(command: &'a [String], flag: &str) -> &'a str {
    let at = command
        .iter()
        .position(|a| a == flag)
        .unwrap_or_else(|| panic!("no {flag} in {command:?}"));
    &command[at + 1]
}

#[test]
fn kubernetes_jobs_match_the_cli_and_merge_to_the_local_render() {
    let dir = scratch_dir("cli_cluster", "kubernetes");
    let shared = dir.join("shared");
    let input = shared.join("input");
    std::fs::create_dir_all(&input).unwrap();
    std::fs::copy(example("marble_sphere.toml"), input.join("scene.toml")).unwrap();
    std::fs::copy(example("marble.texl"), input.join("marble.texl")).unwrap();
    std::fs::copy(example("flame.texl"), input.join("flame.texl")).unwrap();
    let volume = read_job("shared-volume.yaml");
    assert_eq!(volume.kind.as_deref(), Some("PersistentVolumeClaim"));

    for (render_file, join_file, flag) in [
        ("render-shards.yaml", "merge-job.yaml", "--shard"),
        ("render-frames.yaml", "assemble-job.yaml", "--frames"),
    ] {
        let render = read_job(render_file);
        let join = read_job(join_file);
        for job in [&render, &join] {
            assert_eq!(job.kind.as_deref(), Some("Job"));
            assert_eq!(job.restart_policy.as_deref(), Some("Never"));
            // Every container sees the shared volume at /shared.
            assert_eq!(job.mount_paths.len(), job.commands.len(), "{job:?}");
            assert!(job.mount_paths.iter().all(|mount| mount == "/shared"));
            assert!(job.claim_names.iter().all(|claim| claim == "texl-shared"));
        }
        // An Indexed Job whose N in auto/N is its completion count: the pods
        // get JOB_COMPLETION_INDEX 0..N-1, which auto reads.
        assert_eq!(render.completion_mode.as_deref(), Some("Indexed"));
        let completions = render.completions.unwrap();
        assert!(render.parallelism.unwrap() <= completions);
        let texl_command = render.commands.last().unwrap();
        assert_eq!(
            argument_after(texl_command, flag),
            format!("auto/{completions}"),
            "{render_file}"
        );
        let written = argument_after(texl_command, "-o");
        let join_command = join.commands.last().unwrap();
        assert!(join.completion_mode.is_none());
        let speed: &[&str] = if flag == "--shard" {
            &SCENE_ARGS
        } else {
            &["--size", "16x24", "--spp", "1"]
        };
        for index in 0..completions {
            run_pod(&render, &shared, Some(index), speed);
        }
        run_pod(&join, &shared, None, &[]);
        // The join reads the directory the tasks wrote, and its result is
        // the local render's.
        let joined_from = if flag == "--shard" {
            &join_command[2]
        } else {
            argument_after(join_command, "--assemble")
        };
        assert_eq!(Path::new(written).parent().unwrap(), Path::new(joined_from));
        let result =
            PathBuf::from(argument_after(join_command, "-o").replace("/shared", path(&shared)));
        let local = dir.join(format!(
            "local_{}",
            result.file_name().unwrap().to_str().unwrap()
        ));
        let mut local_command: Vec<String> = texl_command[1..]
            .iter()
            .map(|argument| argument.replace("/shared", path(&shared)))
            .collect();
        // The same command on one machine: no task index, all frames.
        let at = local_command.iter().position(|a| a == flag).unwrap();
        local_command.drain(at..at + 2);
        if flag == "--frames" {
            local_command.extend(["--frames".to_string(), completions.to_string()]);
        }
        let at = local_command.iter().position(|a| a == "-o").unwrap();
        local_command[at + 1] = path(&local).to_string();
        local_command.extend(speed.iter().map(|s| s.to_string()));
        let arguments: Vec<&str> = local_command.iter().map(String::as_str).collect();
        succeed(texl(&arguments));
        assert!(
            read(&result) == read(&local),
            "{join_file}: not the local render"
        );
    }
}

#[test]
fn a_task_killed_halfway_leaves_nothing_merge_accepts() {
    let dir = scratch_dir("cli_cluster", "killed");
    let shard = dir.join("part_0.texlshard");
    let scene = example("marble_sphere.toml");
    // Minutes of work on one thread: still rendering when it is killed.
    let mut command = Command::new(env!("CARGO_BIN_EXE_texl"));
    command.args([
        "render",
        "--scene",
        path(&scene),
        "--spp",
        "4096",
        "--threads",
        "1",
        "--shard",
        "0/2",
        "-o",
        path(&shard),
    ]);
    for name in INDEX_VARIABLES {
        command.env_remove(name);
    }
    let mut child = command.spawn().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(400));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!shard.exists(), "a killed task left {}", shard.display());
    fail_with(
        texl(&["merge", path(&dir), "-o", path(&dir.join("out.png"))]),
        1,
        &["no .texlshard files in this directory"],
    );
}
