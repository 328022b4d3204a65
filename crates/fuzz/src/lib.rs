//! Fuzz targets: each takes arbitrary bytes and hands them to one of tlo2m's parsers or loaders
//! the way a user's file reaches it (written to a file, read through the library's public API),
//! then does with the result what the command-line tool does next (a scene is prepared for
//! simulation, a map is drawn, a recording is mapped). A target fails by panicking; an error
//! returned by the library is the expected answer to bad input, and is checked to read as one
//! line for people ([`check_error`]).
//!
//! The coverage-guided driver (libFuzzer, built on the stable toolchain) lives in `fuzz/` at the
//! repository's root and is run by `scripts/fuzz.sh TARGET SECONDS`; this crate holds what the
//! driver calls, so that the targets build and their committed corpora and regression inputs
//! replay in every `cargo test` (tests/corpus.rs).
//!
//! Inputs of targets that read several files are [bundles](bundle): files cut apart by
//! [`bundle::SEPARATOR`], in the order the target lists.

pub mod bundle;
mod dataset;
mod map;
mod recording;
mod scene;

use std::fmt::Display;

/// One fuzz target.
pub struct Target {
    /// Its name (`scripts/fuzz.sh NAME`, and the folder of its corpus).
    pub name: &'static str,
    /// What it feeds where.
    pub about: &'static str,
    /// The largest input the driver generates, bytes.
    pub max_len: usize,
    run: fn(&[u8]),
}

impl Target {
    /// Runs the target on one input; a panic is a finding.
    pub fn run(&self, data: &[u8]) {
        (self.run)(data)
    }
}

/// Every target.
pub const TARGETS: &[Target] = &[
    Target {
        name: "obj",
        about: "bundle scene.obj, scene.mtl: load_scene_file, then World::from_scene and its info",
        max_len: 16 << 10,
        run: scene::obj,
    },
    Target {
        name: "gltf",
        about: "bundle scene.gltf, scene.bin: load_scene_file, then World::from_scene",
        max_len: 16 << 10,
        run: scene::gltf,
    },
    Target {
        name: "glb",
        about: "scene.glb: load_scene_file, then World::from_scene",
        max_len: 16 << 10,
        run: scene::glb,
    },
    Target {
        name: "sh3d_xml",
        about: "Home.xml: import_sh3d, then World::from_scene",
        max_len: 16 << 10,
        run: scene::sh3d_xml,
    },
    Target {
        name: "sh3d_zip",
        about: "home.sh3d (a zip with Home.xml and models): import_sh3d, then World::from_scene",
        max_len: 32 << 10,
        run: scene::sh3d_zip,
    },
    Target {
        name: "tum_text",
        about: "a TUM list and trajectory: parse_tum_list, parse_tum_trajectory",
        max_len: 8 << 10,
        run: recording::tum_text,
    },
    Target {
        name: "tum_folder",
        about: "bundle rgb.txt, depth.txt, camera.json, poses.txt, rgb/0.png, depth/0.png: TumSequence::open, every frame, map_tum",
        max_len: 32 << 10,
        run: recording::tum_folder,
    },
    Target {
        name: "recording",
        about: "bundle sequence.json, actions.txt, rgb, depth and semantic PNG of frame 0: SequenceReader::open, every frame, map_sequence",
        max_len: 64 << 10,
        run: recording::recording,
    },
    Target {
        name: "png",
        about: "frame.png: read_png_rgb8, read_png_gray8, read_png_u16",
        max_len: 16 << 10,
        run: recording::png,
    },
    Target {
        name: "map",
        about: "a .tlo2m file: Memory::read_file, then its summary and image (map show)",
        max_len: 256 << 10,
        run: map::file,
    },
    Target {
        name: "map_body",
        about: "a .tlo2m body, sealed in a valid envelope (header, length, CRC) so that mutations reach the decoder: as map",
        max_len: 256 << 10,
        run: map::body,
    },
    Target {
        name: "shard",
        about: "a dataset shard: PanoramaShard::read, ScoreShard::read, as it is and sealed with a valid checksum",
        max_len: 64 << 10,
        run: dataset::shard,
    },
    Target {
        name: "manifest",
        about: "a dataset folder's dataset.json: Manifest::read",
        max_len: 8 << 10,
        run: dataset::manifest,
    },
];

/// The target named `name`.
pub fn target(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

/// The longest error message a person should be shown, characters (a path and a sentence or
/// two; a longer one is a dump).
pub const MAX_ERROR_CHARS: usize = 1000;

/// Checks that an error reads as one line of bounded length, as the command-line tool prints it
/// (no `Debug` dump of a buffer, no multi-line message); panics otherwise.
pub fn check_error(e: &dyn Display) {
    let text = e.to_string();
    assert!(!text.trim().is_empty(), "an empty error message");
    assert!(!text.contains('\n'), "an error of several lines: {text}");
    let chars = text.chars().count();
    assert!(
        chars <= MAX_ERROR_CHARS,
        "an error of {chars} characters: {}…",
        text.chars().take(200).collect::<String>()
    );
}

/// Checks a result's error, if any ([`check_error`]), and returns its value. With
/// `TLO2M_FUZZ_VERBOSE` set, the error is printed to stderr (to see how far a seed gets).
pub fn checked<T, E: Display>(r: Result<T, E>) -> Option<T> {
    r.map_err(|e| {
        check_error(&e);
        if std::env::var_os("TLO2M_FUZZ_VERBOSE").is_some() {
            eprintln!("error: {e}");
        }
    })
    .ok()
}
