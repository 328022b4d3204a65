//! The `tlo2m` binary end to end: outputs exist, bad input gives one clear line and exit code 1.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests fail loudly

use std::path::PathBuf;
use std::process::Command;

fn tlo2m(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tlo2m")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tlo2m-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Exit code 1, one line on stderr that contains every `needle`, and no panic.
fn assert_clean_failure(args: &[&str], needles: &[&str]) {
    let (code, _, err) = tlo2m(args);
    assert_eq!(code, 1, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: not one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: {err:?} lacks {n:?}");
    }
}

/// A value the flags refuse: clap's usage error (exit 2, the flag, the value and what it takes).
fn assert_usage_error(args: &[&str], needles: &[&str]) {
    let (code, _, err) = tlo2m(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(err.starts_with("error:"), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: {err:?} lacks {n:?}");
    }
}

#[test]
fn render_writes_its_files() {
    let dir = tmp("render");
    let out = dir.join("r");
    let (code, _, err) =
        tlo2m(&["render", "--scene", "house:test/0", "--random", "1", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    for f in ["rgb.png", "depth.png", "semantic.png", "semantic_color.png", "meta.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("meta.json")).unwrap()).unwrap();
    assert_eq!(meta["scene"], "house:test/0");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scene_info_is_json_with_classes() {
    let (code, out, err) = tlo2m(&["scene", "info", "house:train/0"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["triangles"].as_u64().unwrap() > 1000);
    assert!(v["objects_per_class"]["toilet"].as_u64().unwrap() >= 1);
    assert!(v["navigable_area_m2"].as_f64().unwrap() >= 40.0);
}

#[test]
fn bad_input_gives_one_line_and_exit_code_1() {
    let dir = tmp("bad");
    let o = dir.join("o");
    let o = o.to_str().unwrap();
    assert_clean_failure(
        &["render", "--scene", "castle", "--random", "1", "--out", o],
        &["unknown scene", "castle"],
    );
    let missing = dir.join("missing.obj");
    assert_clean_failure(
        &["render", "--scene", missing.to_str().unwrap(), "--random", "1", "--out", o],
        &["missing.obj"],
    );
    let empty = dir.join("empty.obj");
    std::fs::write(&empty, "# nothing\nv 0 0 0\n").unwrap();
    assert_clean_failure(&["scene", "info", empty.to_str().unwrap()], &["empty.obj", "no faces"]);
    let nan = dir.join("nan.obj");
    std::fs::write(&nan, "v 0 0 0\nv 1 0 0\nv nan 0 1\nf 1 2 3\n").unwrap();
    assert_clean_failure(&["scene", "info", nan.to_str().unwrap()], &["nan.obj", "not finite"]);
    // A vertex 1e30 m away: the navigability grid's size is refused before any cell is counted.
    let huge = dir.join("huge.obj");
    std::fs::write(&huge, "v 0 0 0\nv 1 0 0\nv 0 0 1e30\nf 1 2 3\n").unwrap();
    assert_clean_failure(&["scene", "info", huge.to_str().unwrap()], &["huge.obj", "too large"]);
    // Flags whose values would panic, diverge or exhaust memory are refused by clap.
    assert_usage_error(&["perf", "--renders", "1"], &["--renders", "1"]);
    assert_usage_error(
        &["map", "show", "m.tlo2m", "--out", "m.png", "--px-per-cell", "100000"],
        &["--px-per-cell"],
    );
    assert_usage_error(&["train", "localizability", "--data", "d", "--lr", "nan"], &["--lr", "nan"]);
    assert_usage_error(&["train", "similarity", "--data", "d", "--batch", "0"], &["--batch", "0"]);
    // A device where a file should be is refused, not read without end.
    if std::path::Path::new("/dev/zero").exists() {
        assert_clean_failure(
            &["map", "show", "/dev/zero", "--out", "x.png"],
            &["/dev/zero", "not a regular file"],
        );
    }
    // An output that is the command's input is refused, and the input stays as it was.
    let map = dir.join("in.tlo2m");
    std::fs::write(&map, b"not yet a map").unwrap();
    let m = map.to_str().unwrap();
    assert_clean_failure(&["map", "show", m, "--out", m], &["--out", "in.tlo2m", "input"]);
    assert_eq!(std::fs::read(&map).unwrap(), b"not yet a map");
    let e = dir.join("..").join(dir.file_name().unwrap()).join("in.tlo2m");
    assert_clean_failure(&["map", "show", m, "--out", e.to_str().unwrap()], &["input"]);
    assert_clean_failure(
        &["render", "--scene", "house:test/0", "--pose", "-50,-50,0", "--out", o],
        &["not navigable", "outside"],
    );
    assert_usage_error(
        &["render", "--scene", "house:test/0", "--pose", "1,2", "--out", o],
        &["--pose", "X,Z,YAW_DEG"],
    );
    assert_usage_error(
        &["record", "--scene", "house:test/0", "--noise", "gauss", "--out", o],
        &["--noise", "gauss", "rpf", "locobot"],
    );
    assert_usage_error(
        &["record", "--scene", "house:test/0", "--noise-multiplier=-1", "--out", o],
        &["--noise-multiplier", "-1", "≥ 0"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_pose_inside_a_wall_is_refused() {
    // Find a wall cell of house:test/0 from the plan and ask for a render there.
    let (code, out, _) = tlo2m(&["scene", "info", "house:test/0"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // The bounds' minimum corner lies on the exterior wall (the house is closed all around).
    let x = v["bounds_min"][0].as_f64().unwrap() + 0.05;
    let z = v["bounds_min"][2].as_f64().unwrap() + 1.0;
    let dir = tmp("wall");
    let pose = format!("{x},{z},0");
    assert_clean_failure(
        &["render", "--scene", "house:test/0", "--pose", &pose, "--out", dir.join("o").to_str().unwrap()],
        &["not navigable", "obstacle"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn o2m_view_and_localization_evaluation_run() {
    let dir = tmp("o2m");
    let png = dir.join("o2m.png");
    let (code, _, err) =
        tlo2m(&["o2m", "--scene", "house:test/1", "--random", "2", "--out", png.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(png.is_file());
    let json = dir.join("loc.json");
    let (code, out, err) = tlo2m(&[
        "eval",
        "localization",
        "--scenes",
        "house:train/1",
        "--pairs",
        "3",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("occupancy_only"), "{out}");
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(v["conditions"].as_array().unwrap().len(), 4);
    assert_clean_failure(
        &["o2m", "--seq", dir.join("nothing").to_str().unwrap(), "--out", png.to_str().unwrap()],
        &["nothing"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_build_and_show_from_a_recorded_walk_and_bad_map_files_are_refused() {
    let dir = tmp("map");
    let seq = dir.join("seq");
    let (code, _, err) =
        tlo2m(&["record", "--scene", "house:train/1", "--seed", "3", "--out", seq.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let map = dir.join("walk.tlo2m");
    let (code, out, err) = tlo2m(&[
        "map",
        "build",
        "--seq",
        seq.to_str().unwrap(),
        "--method",
        "distance_only",
        "--out",
        map.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("nodes for"), "{out}");
    // Into a folder that is not there yet: made, as every command makes its output's folder.
    let png = dir.join("new").join("folder").join("walk.png");
    let (code, out, err) = tlo2m(&["map", "show", map.to_str().unwrap(), "--out", png.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("nodes") && png.is_file(), "{out}");
    // A damaged map file, a missing one, an unknown method, a folder that is no sequence.
    let mut bytes = std::fs::read(&map).unwrap();
    let n = bytes.len();
    bytes[n - 10] ^= 0x40;
    let bad = dir.join("bad.tlo2m");
    std::fs::write(&bad, &bytes).unwrap();
    assert_clean_failure(
        &["map", "show", bad.to_str().unwrap(), "--out", "x.png"],
        &["bad.tlo2m", "checksum"],
    );
    assert_clean_failure(
        &["map", "show", "/nonexistent/m.tlo2m", "--out", "x.png"],
        &["/nonexistent/m.tlo2m"],
    );
    let o = map.to_str().unwrap();
    assert_usage_error(
        &["map", "build", "--seq", seq.to_str().unwrap(), "--method", "slam", "--out", o],
        &["--method", "slam", "distance_only"],
    );
    assert_clean_failure(
        &["map", "build", "--seq", dir.to_str().unwrap(), "--out", o],
        &[dir.to_str().unwrap()],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn dataset_train_and_learned_evaluations_run_and_bad_weights_are_refused() {
    let dir = tmp("learn");
    let data = dir.join("data");
    let d = data.to_str().unwrap();
    let common =
        ["--scenes", "house:train/0", "--samples", "6", "--refs", "4", "--shard-size", "2", "--out", d];
    let (code, out, err) = tlo2m(&[&["dataset", "localizability"], &common[..]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("6 samples × 4 refs") && data.join("labels.json").exists(), "{out}");
    // A rerun finds every shard made.
    let (code, out, _) = tlo2m(&[&["dataset", "localizability"], &common[..]].concat());
    assert_eq!(code, 0);
    assert!(out.contains("(0 shards made)"), "{out}");
    // A sharded stage needs its shard, and the scores every panorama.
    let parted = dir.join("parted");
    let p = parted.to_str().unwrap();
    let mut sharded = common.to_vec();
    let last = sharded.len() - 1;
    sharded[last] = p;
    assert_usage_error(
        &[&["dataset", "localizability"], &sharded[..], &["--stage", "scores"]].concat(),
        &["--shard"],
    );
    assert_clean_failure(
        &[&["dataset", "localizability"], &sharded[..], &["--shard", "1/2", "--stage", "scores"]].concat(),
        &["panorama shard 0 of 3 is missing", p],
    );
    for (kind, file) in [("localizability", "phi.safetensors"), ("similarity", "psi.safetensors")] {
        let model = dir.join(file);
        let args =
            ["train", kind, "--data", d, "--out", model.to_str().unwrap(), "--epochs", "1", "--batch", "4"];
        let (code, _, err) = tlo2m(&[&args[..], &["--val-scenes", "0", "--max-steps", "1"]].concat());
        assert_eq!(code, 0, "{kind}: {err}");
        assert!(model.exists());
    }
    let psi = dir.join("psi.safetensors");
    let (code, out, err) = tlo2m(&[
        "eval",
        "similarity",
        "--scenes",
        "house:train/0",
        "--anchors",
        "2",
        "--model",
        psi.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("ROC-AUC"), "{out}");
    let bad = dir.join("bad.safetensors");
    std::fs::write(&bad, b"not weights").unwrap();
    assert_clean_failure(&["eval", "similarity", "--model", bad.to_str().unwrap()], &["bad.safetensors"]);
    assert_clean_failure(
        &["eval", "localizability", "--model", "/nonexistent/phi.safetensors"],
        &["/nonexistent/phi.safetensors"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `results.json` without its timings (`timing`, each method's `ms_per_step`).
fn untimed_results(dir: &std::path::Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("results.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    for m in v["methods"].as_object_mut().unwrap().values_mut() {
        m.as_object_mut().unwrap().remove("ms_per_step");
    }
    v
}

#[test]
fn a_tiny_bench_is_the_same_on_one_or_two_threads_and_merged_from_shards() {
    let dir = tmp("bench");
    let d = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let base = ["bench", "--scenes", "house:test/0", "--episodes", "2", "--methods", "reverse_replay,tlo2m"];
    let run = |extra: &[&str]| {
        let args: Vec<&str> = base.iter().copied().chain(extra.iter().copied()).collect();
        let (code, out, err) = tlo2m(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        (out, err)
    };
    let (out, err) = run(&["--threads", "1", "--out", &d("one")]);
    assert!(out.contains("success") && out.contains("tlo2m") && out.contains("digest"), "{out}");
    // Stderr is a pipe here, not a terminal: plain progress lines, the first and the last.
    let progress: Vec<&str> = err.lines().filter(|l| l.starts_with("tlo2m: episodes ")).collect();
    assert!(progress.len() >= 2, "no progress lines: {err}");
    assert!(
        progress[0].starts_with("tlo2m: episodes 0/2 (0 %), ") && progress[0].ends_with(" elapsed"),
        "{err}"
    );
    let last = progress[progress.len() - 1];
    assert!(last.starts_with("tlo2m: episodes 2/2 (100 %), done in ") && last.ends_with(" s"), "{err}");
    for f in [
        "results.json",
        "config.json",
        "episodes.jsonl",
        "success_vs_length.png",
        "final_distance.png",
        "map_episode.png",
    ] {
        assert!(dir.join("one").join(f).is_file(), "{f} missing");
    }
    let lines = std::fs::read_to_string(dir.join("one/episodes.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 4, "2 episodes × 2 methods");
    let one = untimed_results(&dir.join("one"));
    for m in ["reverse_replay", "tlo2m"] {
        for k in [
            "episodes",
            "success",
            "spl",
            "avg_path_length",
            "sparsity",
            "success_0_2m",
            "success_1_0m",
            "final_distance_m_mean",
            "final_distance_m_median",
            "map_bytes_mean",
        ] {
            assert!(one["methods"][m][k].is_number(), "methods.{m}.{k} missing");
        }
    }
    run(&["--threads", "2", "--out", &d("two")]);
    assert_eq!(untimed_results(&dir.join("two")), one, "one thread and two differ");
    run(&["--shard", "0/2", "--out", &d("s0")]);
    run(&["--shard", "1/2", "--out", &d("s1")]);
    let (code, out, err) = tlo2m(&["bench", "merge", &d("s0"), &d("s1"), "--out", &d("merged")]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("2 shards merged"), "{out}");
    assert_eq!(untimed_results(&dir.join("merged")), one, "merged shards differ from one run");
    // A missing shard, a shard given twice, a shard out of range, a folder without results.
    assert_clean_failure(&["bench", "merge", &d("s0")], &["shard 1/2 is missing"]);
    assert_clean_failure(&["bench", "merge", &d("s0"), &d("s0")], &["given twice"]);
    assert_clean_failure(&["bench", "merge", &d("one"), &d("s0")], &["split"]);
    assert_usage_error(&["bench", "--shard", "2/2", "--episodes", "1"], &["--shard", "2/2", "0 ≤ I < N"]);
    assert_usage_error(&["bench", "--episodes", "0"], &["--episodes", "0"]);
    assert_usage_error(&["bench", "--methods", "tlo2m,slam"], &["--methods", "slam"]);
    assert_clean_failure(
        &["bench", "--methods", "tlo2m,o2m_dense,tlo2m", "--episodes", "1"],
        &["tlo2m", "twice"],
    );
    assert_clean_failure(&["bench", "merge", &d("nothing")], &["config.json"]);
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    assert_usage_error(&["bench", "--scenes", &d("empty")], &["--scenes", "empty", "no scene files"]);
    assert_usage_error(&["bench", "--sweep", "colour"], &["--sweep", "colour", "`length` or `noise`"]);
    assert_usage_error(&["bench", "--sweep", "length=200,x"], &["--sweep", "\"x\" is not a number"]);
    assert_usage_error(&["bench", "--sweep", "length=2.5"], &["--sweep", "out of range"]);
    assert_usage_error(&["bench", "--study", "roads"], &["--study", "roads", "`classes`"]);
    assert_usage_error(&["bench", "--study", "classes=default,fog"], &["--study", "\"fog\"", "noise_x2"]);
    assert_usage_error(&["bench", "--study", "classes", "--sweep", "noise"], &["--study", "--sweep"]);
    assert_clean_failure(
        &["bench", "--study", "classes", "--methods", "tlo2m", "--episodes", "1"],
        &["two methods"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_walk_exported_to_tum_is_mapped_from_the_tum_folder_and_drawn() {
    let dir = tmp("tum");
    let seq = dir.join("seq");
    let (code, _, err) =
        tlo2m(&["record", "--scene", "house:train/1", "--seed", "3", "--out", seq.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let tum = dir.join("tum");
    let (code, out, err) = tlo2m(&[
        "export-tum",
        "--seq",
        seq.to_str().unwrap(),
        "--out",
        tum.to_str().unwrap(),
        "--views",
        "front",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("frames of 640 × 480"), "{out}");
    let odometry = tum.join("odometry.txt");
    assert!(odometry.is_file() && tum.join("rgb.txt").is_file() && tum.join("camera.json").is_file());
    let map = dir.join("tum.tlo2m");
    let (code, out, err) = tlo2m(&[
        "map",
        "build",
        "--seq",
        tum.to_str().unwrap(),
        "--poses",
        odometry.to_str().unwrap(),
        "--method",
        "tlo2m",
        "--out",
        map.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("(distance_only rule)") && out.contains("odometry steps"), "{out}");
    assert!(out.contains("all with a pose") && out.contains("camera.json"), "{out}");
    let png = dir.join("tum.png");
    let (code, out, err) = tlo2m(&["map", "show", map.to_str().unwrap(), "--out", png.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("nodes") && png.is_file(), "{out}");
    let o2m = dir.join("frame.png");
    let (code, out, err) =
        tlo2m(&["o2m", "--seq", tum.to_str().unwrap(), "--frame", "3", "--out", o2m.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("known") && o2m.is_file(), "{out}");
    // Without odometry, with TUM flags on a native folder, and with a listed file missing.
    let t = tum.to_str().unwrap();
    let m = map.to_str().unwrap();
    assert_clean_failure(&["map", "build", "--seq", t, "--out", m], &["--poses", t]);
    assert_clean_failure(
        &["map", "build", "--seq", seq.to_str().unwrap(), "--camera", "fr1", "--out", m],
        &["--camera", "TUM"],
    );
    assert_clean_failure(
        &["map", "build", "--seq", t, "--camera", "fr9", "--poses", odometry.to_str().unwrap(), "--out", m],
        &["--camera", "fr9"],
    );
    // A wrong depth scale (the export's 5000 units per metre read as 1000 makes every range five
    // times too far) stops the build, writes no map, and --no-depth-check overrides it.
    let odo = odometry.to_str().unwrap();
    let wrong = dir.join("wrong.tlo2m");
    let w = wrong.to_str().unwrap();
    assert_clean_failure(
        &[
            "map",
            "build",
            "--seq",
            t,
            "--poses",
            odo,
            "--method",
            "distance_only",
            "--depth-factor",
            "1000",
            "--out",
            w,
        ],
        &[t, "median depth", "1000 units per metre", "--depth-factor", "--no-depth-check"],
    );
    assert!(!wrong.exists());
    let (code, _, err) = tlo2m(&[
        "map",
        "build",
        "--seq",
        t,
        "--poses",
        odo,
        "--depth-factor",
        "1000",
        "--no-depth-check",
        "--out",
        w,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(wrong.is_file());
    let rgb_list = std::fs::read_to_string(tum.join("rgb.txt")).unwrap();
    let (line, name) = rgb_list
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.starts_with('#'))
        .nth(4)
        .map(|(n, l)| (n + 1, l.split_whitespace().nth(1).unwrap().to_string()))
        .unwrap();
    std::fs::remove_file(tum.join(&name)).unwrap();
    assert_clean_failure(
        &["map", "build", "--seq", t, "--poses", odometry.to_str().unwrap(), "--out", m],
        &[&format!("rgb.txt:{line}"), &name, "missing"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `map build --segmenter` on a TUM export: the tiny YOLOv8-seg model of
/// `scripts/make-tiny-yolov8seg.py` (skipped without python3's `onnx` package, a failure where
/// `TLO2M_REQUIRE_ALL` is set), and its errors.
#[cfg(feature = "onnx")]
#[test]
fn map_build_runs_a_segmenter_model_on_a_tum_folder_and_refuses_bad_models() {
    let dir = tmp("segmenter");
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scripts/make-tiny-yolov8seg.py");
    let model = dir.join("tiny.onnx");
    let one = dir.join("one-output.onnx");
    let made = [(&model, "good"), (&one, "one-output")].iter().all(|(m, v)| {
        Command::new("python3").arg(script).arg(m).args(["--variant", v]).status().is_ok_and(|s| s.success())
    });
    if !made {
        let why = format!("{script} failed (python3 with the `onnx` package writes the model)");
        tlo2m_core::skip::skip_test(
            "map_build_runs_a_segmenter_model_on_a_tum_folder_and_refuses_bad_models",
            &why,
            "`python3 -m pip install onnx`",
        );
        return;
    }
    let seq = dir.join("seq");
    let (code, _, err) =
        tlo2m(&["record", "--scene", "house:train/1", "--seed", "3", "--out", seq.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let tum = dir.join("tum");
    let (t, m) = (tum.to_str().unwrap(), model.to_str().unwrap());
    let (code, _, err) =
        tlo2m(&["export-tum", "--seq", seq.to_str().unwrap(), "--out", t, "--views", "front"]);
    assert_eq!(code, 0, "{err}");
    let odometry = tum.join("odometry.txt");
    let o = odometry.to_str().unwrap();
    let map = dir.join("seg.tlo2m");
    let out_map = map.to_str().unwrap();
    let (code, out, err) =
        tlo2m(&["map", "build", "--seq", t, "--poses", o, "--segmenter", m, "--out", out_map]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains(&format!("masks from {m} (")) && out.contains("instances of our classes"), "{out}");
    assert!(err.contains("--segmenter replaces the masks"), "{err}");
    assert!(map.is_file());
    // A model without the layout, no model, a native folder, and --masks beside it.
    assert_clean_failure(
        &["map", "build", "--seq", t, "--poses", o, "--segmenter", one.to_str().unwrap(), "--out", out_map],
        &[one.to_str().unwrap(), "expected the two outputs of YOLOv8-seg"],
    );
    let missing = dir.join("missing.onnx");
    assert_clean_failure(
        &[
            "map",
            "build",
            "--seq",
            t,
            "--poses",
            o,
            "--segmenter",
            missing.to_str().unwrap(),
            "--out",
            out_map,
        ],
        &[missing.to_str().unwrap()],
    );
    assert_clean_failure(
        &["map", "build", "--seq", seq.to_str().unwrap(), "--segmenter", m, "--out", out_map],
        &["--segmenter", "TUM"],
    );
    let (code, _, err) =
        tlo2m(&["map", "build", "--seq", t, "--poses", o, "--segmenter", m, "--masks", t, "--out", out_map]);
    assert!(code != 0 && err.contains("--segmenter") && err.contains("--masks"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Without the `onnx` feature `--segmenter` says how to rebuild, before reading the sequence.
#[cfg(not(feature = "onnx"))]
#[test]
fn map_build_without_the_onnx_feature_refuses_a_segmenter() {
    assert_clean_failure(
        &["map", "build", "--seq", "no/such/walk", "--segmenter", "model.onnx", "--out", "m.tlo2m"],
        &["--segmenter model.onnx", "--features onnx", "masks as PNGs"],
    );
}

/// Teach once with a robot's camera, home later: a simulated walk exported as a TUM RGB-D
/// folder (its pinhole views rendered from the scene), mapped from those frames and their
/// odometry like a robot's log, then homed with that map's own camera (640 × 480, rendered every
/// step). One seeded episode; of the six tried when this test was written (house:test/0 and
/// house:train/2, seeds 1–3) two came home, which is the pinhole agent's rate in the benchmark
/// (docs/benchmark.md, "Cameras robots carry"), not this test's business.
#[test]
fn a_map_built_from_a_tum_export_homes_with_its_pinhole_camera() {
    let dir = tmp("tum-round-trip");
    let (rec, tum, map, home) = (dir.join("rec"), dir.join("tum"), dir.join("tum.tlo2m"), dir.join("home"));
    let [r, t, m, h] = [&rec, &tum, &map, &home].map(|p| p.to_str().unwrap().to_string());
    let odometry = tum.join("odometry.txt");
    let steps: [Vec<&str>; 3] = [
        vec!["record", "--scene", "house:train/2", "--seed", "3", "--out", &r],
        vec!["export-tum", "--seq", &r, "--out", &t],
        vec!["map", "build", "--seq", &t, "--poses", odometry.to_str().unwrap(), "--out", &m],
    ];
    for args in &steps {
        let (code, _, err) = tlo2m(args);
        assert_eq!(code, 0, "{args:?}: {err}");
    }
    let (code, out, err) = tlo2m(&["home", "--map", &m, "--recording", &r, "--out", &h]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("house:train/2 tlo2m seed 3: SUCCESS (stopped: home)"), "{out}");
    let episode: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(home.join("episode.json")).unwrap()).unwrap();
    let rig = &episode["config"]["rig"];
    assert_eq!(rig["camera"]["pinhole"]["width"], 640, "homed with the map's camera: {rig}");
    assert_eq!(episode["result"]["frames"], episode["result"]["homing_actions"], "a frame every step");
}

#[test]
fn home_takes_the_fault_flags_of_bench() {
    let out = tmp("home-faults");
    let o = out.to_str().unwrap();
    let args = ["home", "--scene", "house:test/0", "--seed", "1", "--moved", "2", "--dropped", "0.3"];
    let (code, _, err) = tlo2m(&[&args[..], &["--bumper", "off", "--out", o]].concat());
    assert_eq!(code, 0, "{err}");
    let episode: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("episode.json")).unwrap()).unwrap();
    let (config, result) = (&episode["config"], &episode["result"]);
    assert_eq!(config["faults"]["changes"]["moved"], 2);
    assert_eq!(config["faults"]["bumper_off"], true);
    assert_eq!(result["changes"].as_array().map(Vec::len), Some(2), "{}", result["changes"]);
    let lost = result["outbound_frames_dropped"].as_u64().unwrap()
        + result["homing_frames_dropped"].as_u64().unwrap();
    assert!(lost > 0, "three frames in ten lost: {lost}");
    assert!(out.join("home.png").is_file() && out.join("map.tlo2m").is_file());
}

#[test]
fn a_saved_map_homes_later_from_where_its_recording_ended() {
    let dir = tmp("home-later");
    let (rec, other) = (dir.join("rec"), dir.join("other"));
    let (r, o) = (rec.to_str().unwrap(), other.to_str().unwrap());
    for (scene, seed, out) in [("house:test/0", "1", r), ("house:test/1", "2", o)] {
        let (code, _, err) = tlo2m(&["record", "--scene", scene, "--seed", seed, "--out", out]);
        assert_eq!(code, 0, "{err}");
    }
    let map = dir.join("rec.tlo2m");
    let m = map.to_str().unwrap();
    let (code, _, err) = tlo2m(&["map", "build", "--seq", r, "--out", m]);
    assert_eq!(code, 0, "{err}");
    let home = dir.join("home");
    let (code, out, err) = tlo2m(&["home", "--map", m, "--recording", r, "--out", home.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("house:test/0 tlo2m seed 1: SUCCESS (stopped: home)"), "{out}");
    assert!(home.join("episode.json").is_file() && home.join("home.png").is_file());
    assert!(!home.join("map.tlo2m").exists(), "the map is an input, not written again");
    // The fault flags of `bench` apply to a saved map's return too.
    let changed = dir.join("changed");
    let args = ["home", "--map", m, "--recording", r, "--removed", "1", "--kidnap", "1,45"];
    let (code, _, err) = tlo2m(&[&args[..], &["--out", changed.to_str().unwrap()]].concat());
    assert_eq!(code, 0, "{err}");
    let episode: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(changed.join("episode.json")).unwrap()).unwrap();
    assert_eq!(episode["config"]["faults"]["changes"]["removed"], 1);
    assert_eq!(
        episode["result"]["changes"].as_array().map(Vec::len),
        Some(1),
        "{}",
        episode["result"]["changes"]
    );
    assert!(episode["result"]["kidnapped_to"].is_object());
    // A map of another walk, a recording without its episode, and the flags alone.
    let x = dir.join("x");
    let x = x.to_str().unwrap();
    assert_clean_failure(
        &["home", "--map", m, "--recording", o, "--out", x],
        &["episode.json", "another walk"],
    );
    let bare = dir.join("bare");
    std::fs::create_dir_all(&bare).unwrap();
    assert_clean_failure(
        &["home", "--map", m, "--recording", bare.to_str().unwrap(), "--out", x],
        &["episode.json"],
    );
    assert_usage_error(&["home", "--map", m, "--out", x], &["--recording"]);
    assert_usage_error(&["home", "--scene", "house:test/0", "--moved", "51", "--out", x], &["--moved"]);
    assert_usage_error(
        &["home", "--map", m, "--recording", r, "--scene", "house:test/0", "--out", x],
        &["--scene"],
    );
}
