//! The fuzz targets without libFuzzer, from the repository's root:
//! - `cargo run --release -p tlo2m-fuzz --example fuzz -- seeds fuzz/corpus` writes the seed
//!   corpora (`fuzz/corpus/TARGET/`): small valid files of every format, made with the
//!   library's own writers from the `two_rooms` scene, and a few near misses;
//! - `cargo run --release -p tlo2m-fuzz --example fuzz -- replay TARGET FILE…` runs a target on
//!   files and prints each one's time (with `TLO2M_FUZZ_VERBOSE=1`, the errors they get): a crash
//!   that `scripts/fuzz.sh` found replays here with a plain backtrace.

use std::path::{Path, PathBuf};
use tlo2m_core::{Action, Equirect, Pinhole, Se2};
use tlo2m_fuzz::bundle::join;
use tlo2m_learn::dataset::{PanoramaShard, Sample, ScoreShard};
use tlo2m_nav::{DepthCheck, MemoryConfig, Method, map_sequence};
use tlo2m_sequence::{
    CameraInfo, Observation, PinholeCameraInfo, SequenceReader, SequenceWriter, TumWriter,
    pinhole_from_panorama, write_png_gray8, write_png_rgb8, write_png_u16,
};
use tlo2m_sim::{RenderConfig, Renderer, Scene, two_rooms};

type Res<T> = Result<T, Box<dyn std::error::Error>>;

const USAGE: &str = "usage: fuzz seeds OUT_DIR | fuzz replay TARGET FILE...";

fn main() -> Res<()> {
    let mut args = std::env::args().skip(1);
    match args.next().as_deref() {
        Some("seeds") => seeds(&PathBuf::from(args.next().ok_or(USAGE)?)),
        Some("replay") => {
            let name = args.next().ok_or(USAGE)?;
            let target = tlo2m_fuzz::target(&name).ok_or_else(|| format!("no target {name:?}"))?;
            for file in args {
                let data = std::fs::read(&file).map_err(|e| format!("{file}: {e}"))?;
                let t = std::time::Instant::now();
                target.run(&data);
                println!("{file}: ok, {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
            }
            Ok(())
        }
        _ => Err(USAGE.into()),
    }
}

fn seeds(out: &Path) -> Res<()> {
    let tmp = std::env::temp_dir().join(format!("tlo2m-make-seeds-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;
    let scene = two_rooms(0.9);
    let put = |target: &str, name: &str, bytes: &[u8]| -> Res<()> {
        let dir = out.join(target);
        std::fs::create_dir_all(&dir)?;
        std::fs::write(dir.join(name), bytes)?;
        Ok(())
    };

    // Scenes.
    let (obj, mtl) = obj_text(&scene);
    put("obj", "two-rooms", &join(&[obj.as_bytes(), mtl.as_bytes()]))?;
    put("obj", "no-mtl", obj.as_bytes())?;
    put("obj", "one-face", b"v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n")?;
    let (doc, bin) = gltf_parts(&scene, Some("scene.bin"));
    put("gltf", "two-rooms", &join(&[doc.as_bytes(), &bin]))?;
    let (doc, bin) = gltf_parts(&scene, None);
    put("glb", "two-rooms", &glb(&doc, &bin))?;
    put("sh3d_xml", "two-rooms", HOME_XML.as_bytes())?;
    put("sh3d_xml", "arc-wall", ARC_XML.as_bytes())?;
    put(
        "sh3d_zip",
        "two-rooms",
        &stored_zip(&[("Home.xml", HOME_XML.as_bytes()), ("models/cube.obj", CUBE_OBJ)]),
    )?;

    // Frames of the scene: a small panorama, and a pinhole view cut from a full-size one.
    let small = Equirect { width: 64, height: 16, ..Equirect::default() };
    let pose = Se2::new(1.5, 0.6, 0.3);
    let pano_small = observe(&scene, small, &pose);
    let pano = observe(&scene, Equirect::default(), &pose);
    let pinhole = Pinhole::from_hfov(32, 24, 1.5);
    let view = pinhole_from_panorama(&pano, &Equirect::default(), &pinhole, 0.0);

    // PNG frames.
    let png = |name: &str, write: &dyn Fn(&Path) -> Res<()>| -> Res<Vec<u8>> {
        let p = tmp.join(name);
        write(&p)?;
        Ok(std::fs::read(p)?)
    };
    let (w, h) = (pano_small.width, pano_small.height);
    let rgb = png("rgb.png", &|p| Ok(write_png_rgb8(p, w, h, &pano_small.rgb)?))?;
    let mm: Vec<u16> = pano_small.depth_m.iter().map(|&d| tlo2m_sequence::depth_mm_from_m(d)).collect();
    let depth = png("depth.png", &|p| Ok(write_png_u16(p, w, h, &mm)?))?;
    let sem = png("sem.png", &|p| Ok(write_png_gray8(p, w, h, &pano_small.semantic)?))?;
    put("png", "rgb8", &rgb)?;
    put("png", "u16", &depth)?;
    put("png", "gray8", &sem)?;

    // A tlo2m recording of one frame, and the map built from it.
    let rec = tmp.join("rec");
    let camera = CameraInfo {
        equirect: small,
        height_m: tlo2m_sim::CAMERA_HEIGHT_M,
        depth_units_per_m: 1000.0,
        min_depth_m: 0.1,
        max_depth_m: 10.0,
    };
    let mut writer = SequenceWriter::create(&rec, camera)?;
    writer.push(&pano_small, Action::Stop, false)?;
    writer.finish(1.0, serde_json::json!({"scene": "two_rooms"}))?;
    let read = |name: &str| std::fs::read(rec.join(name));
    let files = ["sequence.json", "actions.txt", "rgb/000000.png", "depth/000000.png", "semantic/000000.png"];
    let parts: Vec<Vec<u8>> = files.iter().map(|f| read(f)).collect::<Result<_, _>>()?;
    let refs: Vec<&[u8]> = parts.iter().map(Vec::as_slice).collect();
    put("recording", "one-frame", &join(&refs))?;
    let reader = SequenceReader::open(&rec)?;
    let memory =
        map_sequence(&reader, Method::DistanceOnly, MemoryConfig::default(), None, DepthCheck::Skip)?;
    let map = memory.to_bytes()?;
    put("map", "one-node", &map)?;
    put("map_body", "one-node", &map[24..])?;

    // A TUM folder of one pinhole frame with odometry.
    let tum = tmp.join("tum");
    let cam = PinholeCameraInfo { pinhole, height_m: 1.25, pitch_rad: 0.0, depth_units_per_m: 5000.0 };
    let mut writer = TumWriter::create(&tum, cam, false)?;
    writer.push(0.0, &view, Some(Se2::IDENTITY))?;
    writer.finish(serde_json::json!({}))?;
    let list = |name: &str, folder: &str| -> Res<String> {
        let text = std::fs::read_to_string(tum.join(name))?;
        Ok(text
            .lines()
            .map(|l| if l.starts_with('#') { l.to_string() } else { format!("0.000000 {folder}/0.png") })
            .collect::<Vec<_>>()
            .join("\n"))
    };
    let only = |folder: &str| -> Res<Vec<u8>> {
        let entry = std::fs::read_dir(tum.join(folder))?.next().ok_or("no frame")??;
        Ok(std::fs::read(entry.path())?)
    };
    let (rgb_txt, depth_txt) = (list("rgb.txt", "rgb")?, list("depth.txt", "depth")?);
    let camera_json = std::fs::read(tum.join("camera.json"))?;
    let odometry = std::fs::read(tum.join("odometry.txt"))?;
    let (rgb_png, depth_png) = (only("rgb")?, only("depth")?);
    let parts: [&[u8]; 6] =
        [rgb_txt.as_bytes(), depth_txt.as_bytes(), &camera_json, &odometry, &rgb_png, &depth_png];
    put("tum_folder", "one-frame", &join(&parts))?;
    put("tum_text", "list", rgb_txt.as_bytes())?;
    put("tum_text", "trajectory", &odometry)?;

    // Dataset shards and a manifest.
    let sample = |scene: u32| Sample { scene, pose: [1.5, 0.6, 0.3], observation: pano_small.clone() };
    let shard = PanoramaShard { first: 4, samples: vec![sample(0), sample(1)] };
    put("shard", "panoramas", &shard.to_bytes()?)?;
    let scores =
        ScoreShard { first: 4, refs: 2, indices: vec![4, 5, 5, 4], scores: vec![1.0, 0.4, 1.0, 0.4] };
    put("shard", "scores", &scores.to_bytes()?)?;
    put("manifest", "dataset", MANIFEST.as_bytes())?;

    std::fs::remove_dir_all(&tmp).ok();
    println!("seeds written under {}", out.display());
    Ok(())
}

/// The scene's panorama at `pose`, its masks the true classes.
fn observe(scene: &Scene, camera: Equirect, pose: &Se2) -> Observation {
    let bvh = tlo2m_sim::Bvh::build(scene);
    let config = RenderConfig { camera, ..RenderConfig::default() };
    let f = Renderer::new(scene, &bvh, config).render_serial(pose, 1);
    Observation { width: f.width, height: f.height, rgb: f.rgb, depth_m: f.depth_m, semantic: f.class_id }
}

/// The scene as OBJ (one `o` group per object, class names kept) and its material library.
fn obj_text(scene: &Scene) -> (String, String) {
    let mut obj = String::from("mtllib scene.mtl\n");
    for p in &scene.positions {
        obj.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for (k, o) in scene.objects.iter().enumerate() {
        obj.push_str(&format!("o {}\nusemtl grey\n", o.name));
        for (t, tri) in scene.triangles.iter().enumerate() {
            if scene.triangle_object[t] as usize == k {
                obj.push_str(&format!("f {} {} {}\n", tri[0] + 1, tri[1] + 1, tri[2] + 1));
            }
        }
    }
    (obj, "newmtl grey\nKd 0.7 0.7 0.7\n".to_string())
}

/// The scene as a glTF document (one node and mesh per object) and its binary buffer; the
/// buffer is named by `uri`, or is the GLB's own when `None`.
fn gltf_parts(scene: &Scene, uri: Option<&str>) -> (String, Vec<u8>) {
    let mut bin: Vec<u8> =
        scene.positions.iter().flat_map(|p| p.to_array()).flat_map(f32::to_le_bytes).collect();
    let (lo, hi) = scene.bounds();
    let mut views = vec![serde_json::json!({"buffer": 0, "byteOffset": 0, "byteLength": bin.len()})];
    let mut accessors = vec![serde_json::json!({"bufferView": 0, "componentType": 5126,
        "count": scene.positions.len(), "type": "VEC3", "min": lo.to_array(), "max": hi.to_array()})];
    let (mut nodes, mut meshes) = (Vec::new(), Vec::new());
    for (k, o) in scene.objects.iter().enumerate() {
        let idx: Vec<u8> = (scene.triangles.iter().enumerate())
            .filter(|(t, _)| scene.triangle_object[*t] as usize == k)
            .flat_map(|(_, tri)| *tri)
            .flat_map(u32::to_le_bytes)
            .collect();
        views.push(serde_json::json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": idx.len()}));
        accessors.push(serde_json::json!({"bufferView": views.len() - 1, "componentType": 5125,
            "count": idx.len() / 4, "type": "SCALAR"}));
        bin.extend_from_slice(&idx);
        meshes.push(serde_json::json!({"primitives": [{"attributes": {"POSITION": 0}, "indices": accessors.len() - 1}]}));
        nodes.push(serde_json::json!({"name": o.name, "mesh": k}));
    }
    let buffer = match uri {
        Some(u) => serde_json::json!({"byteLength": bin.len(), "uri": u}),
        None => serde_json::json!({"byteLength": bin.len()}),
    };
    let doc = serde_json::json!({
        "asset": {"version": "2.0"}, "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes, "meshes": meshes, "buffers": [buffer],
        "bufferViews": views, "accessors": accessors,
    });
    (doc.to_string(), bin)
}

/// A GLB container of `doc` and `bin`.
fn glb(doc: &str, bin: &[u8]) -> Vec<u8> {
    let pad = |mut v: Vec<u8>, with: u8| {
        while !v.len().is_multiple_of(4) {
            v.push(with);
        }
        v
    };
    let (json, bin) = (pad(doc.as_bytes().to_vec(), b' '), pad(bin.to_vec(), 0));
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// A zip archive of `entries`, stored (not compressed), so that mutations of the XML stay XML.
fn stored_zip(entries: &[(&str, &[u8])]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data) in entries {
        let offset = out.len() as u32;
        let crc = crc32fast::hash(data);
        let common = |v: &mut Vec<u8>| {
            v.extend_from_slice(&20u16.to_le_bytes()); // version needed
            v.extend_from_slice(&0u16.to_le_bytes()); // flags
            v.extend_from_slice(&0u16.to_le_bytes()); // stored
            v.extend_from_slice(&0u32.to_le_bytes()); // time, date
            v.extend_from_slice(&crc.to_le_bytes());
            v.extend_from_slice(&(data.len() as u32).to_le_bytes());
            v.extend_from_slice(&(data.len() as u32).to_le_bytes());
            v.extend_from_slice(&(name.len() as u16).to_le_bytes());
            v.extend_from_slice(&0u16.to_le_bytes()); // extra
        };
        out.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        common(&mut out);
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(data);
        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&20u16.to_le_bytes()); // version made by
        common(&mut central);
        central.extend_from_slice(&[0; 6]); // comment length, disk, internal attributes
        central.extend_from_slice(&0u32.to_le_bytes()); // external attributes
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let (at, size) = (out.len() as u32, central.len() as u32);
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&[0; 4]);
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    out.extend_from_slice(&size.to_le_bytes());
    out.extend_from_slice(&at.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out
}

const HOME_XML: &str = "<?xml version='1.0'?>
<home version='7000' name='two-rooms.sh3d' wallHeight='250.0'>
  <wall id='w0' wallAtEnd='w1' wallAtStart='w3' xStart='0' yStart='0' xEnd='600' yEnd='0' thickness='10' height='250'/>
  <wall id='w1' wallAtStart='w0' wallAtEnd='w2' xStart='600' yStart='0' xEnd='600' yEnd='300' thickness='10'/>
  <wall id='w2' wallAtStart='w1' wallAtEnd='w3' xStart='600' yStart='300' xEnd='0' yEnd='300' thickness='10'/>
  <wall id='w3' wallAtStart='w2' wallAtEnd='w0' xStart='0' yStart='300' xEnd='0' yEnd='0' thickness='10'/>
  <wall id='mid' xStart='300' yStart='0' xEnd='300' yEnd='120' thickness='10'/>
  <doorOrWindow name='Door' model='models/cube.obj' x='300' y='160' width='80' depth='10' height='210' doorOrWindow='true'/>
  <room name='Kitchen'><point x='5' y='5'/><point x='295' y='5'/><point x='295' y='295'/><point x='5' y='295'/></room>
  <room name='Living room'><point x='305' y='5'/><point x='595' y='5'/><point x='595' y='295'/><point x='305' y='295'/></room>
  <pieceOfFurniture catalogId='eTeks#armchair' name='Armchair' model='models/cube.obj' x='450' y='150' angle='0.5' width='80' depth='90' height='85'/>
  <pieceOfFurniture name='Table' model='models/cube.obj' x='150' y='150' width='100' depth='80' height='75' color='FF0000FF'/>
</home>
";

const ARC_XML: &str = "<home wallHeight='250'><wall xStart='0' yStart='0' xEnd='400' yEnd='0' thickness='10' height='250' arcExtent='1.5707964'/>
<wall xStart='400' yStart='0' xEnd='400' yEnd='400' thickness='10'/>
<room><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='400'/><point x='0' y='400'/></room></home>";

const CUBE_OBJ: &[u8] = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1
f 1 2 3 4\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

const MANIFEST: &str = r#"{"format":"tlo2m-localizability","scenes":["house:train/0","house:train/1"],"samples":6,"refs":2,"seed":1,"shard_size":4,"detector":"default","scoring":{}}"#;
