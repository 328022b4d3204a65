//! PNG reading and writing with errors that name the file, and atomic writes.

use crate::error::{Result, SequenceError};
use image::{ImageBuffer, Luma, Rgb};
use std::io::Write;
use std::path::Path;

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SequenceError + '_ {
    move |source| SequenceError::Io { path: path.to_path_buf(), source }
}

/// The largest file any command reads as an input (scene, map, model, dataset shard, list), bytes:
/// the budget of every input, [`tlo2m_core::budget::MAX_BYTES`] (2 GiB).
pub const MAX_INPUT_BYTES: u64 = tlo2m_core::budget::MAX_BYTES;

/// Reads an input file whole, refusing what is not a regular file (a folder, a device such as
/// `/dev/zero`, a pipe) and what is larger than [`MAX_INPUT_BYTES`], so that a wrong path cannot
/// make a command read without end. The errors are I/O errors, to be named with the path as any
/// other.
pub fn read_input(path: impl AsRef<Path>) -> std::io::Result<Vec<u8>> {
    use std::io::{Error, ErrorKind, Read};
    let file = std::fs::File::open(path.as_ref())?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(Error::new(ErrorKind::InvalidInput, "not a regular file (a folder, a device or a pipe)"));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidData,
            format!("{} bytes, more than the {MAX_INPUT_BYTES} an input may have", meta.len()),
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(Error::new(
            ErrorKind::InvalidData,
            "grew past the size an input may have while being read",
        ));
    }
    Ok(bytes)
}

/// [`read_input`] as UTF-8 text.
pub fn read_input_to_string(path: impl AsRef<Path>) -> std::io::Result<String> {
    String::from_utf8(read_input(path)?).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text: {}", crate::one_line(e)),
        )
    })
}

/// Writes `bytes` to `path` atomically: a temporary file beside it, flushed and synced, then
/// renamed over the target, so a reader never sees half a file and a failed write leaves the
/// old file as it was. Errors name `path` (the file the caller asked for, not the temporary one),
/// and a temporary file a failed step leaves behind (a full disk, say) is removed.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let mut f = std::fs::File::create(&tmp).map_err(io_err(path))?;
    let written = f.write_all(bytes).and_then(|()| f.sync_all()).and_then(|()| {
        drop(f);
        std::fs::rename(&tmp, path)
    });
    written.map_err(|source| {
        // Best effort: the error that matters is the write's.
        let _ = std::fs::remove_file(&tmp);
        SequenceError::Io { path: path.to_path_buf(), source }
    })
}

fn encode<P: image::PixelWithColorType>(path: &Path, img: &ImageBuffer<P, Vec<P::Subpixel>>) -> Result<()>
where
    [P::Subpixel]: image::EncodableLayout,
{
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| SequenceError::Image { path: path.to_path_buf(), message: e.to_string() })?;
    write_atomically(path, &bytes)
}

fn size_err(path: &Path, w: usize, h: usize, n: usize) -> SequenceError {
    SequenceError::Image {
        path: path.to_path_buf(),
        message: format!("{n} values do not fill a {w} × {h} image"),
    }
}

/// Writes an 8-bit RGB PNG from `3 · w · h` bytes.
pub fn write_png_rgb8(path: &Path, w: usize, h: usize, rgb: &[u8]) -> Result<()> {
    let img = ImageBuffer::<Rgb<u8>, _>::from_raw(w as u32, h as u32, rgb.to_vec())
        .ok_or_else(|| size_err(path, w, h, rgb.len()))?;
    encode(path, &img)
}

/// Writes an 8-bit greyscale PNG.
pub fn write_png_gray8(path: &Path, w: usize, h: usize, v: &[u8]) -> Result<()> {
    let img = ImageBuffer::<Luma<u8>, _>::from_raw(w as u32, h as u32, v.to_vec())
        .ok_or_else(|| size_err(path, w, h, v.len()))?;
    encode(path, &img)
}

/// Writes a 16-bit greyscale PNG.
pub fn write_png_u16(path: &Path, w: usize, h: usize, v: &[u16]) -> Result<()> {
    let img = ImageBuffer::<Luma<u16>, _>::from_raw(w as u32, h as u32, v.to_vec())
        .ok_or_else(|| size_err(path, w, h, v.len()))?;
    encode(path, &img)
}

/// Decodes a PNG within the memory budget: its header's size is checked against
/// [`tlo2m_core::budget`] (at 8 bytes a pixel, the widest PNG layout) before any pixel is
/// decoded, and the decoder's own allocations are capped at the same budget.
fn open(path: &Path) -> Result<image::DynamicImage> {
    let bytes = crate::read_input(path).map_err(io_err(path))?;
    let unreadable = |e: image::ImageError| SequenceError::Image {
        path: path.to_path_buf(),
        message: format!("not a readable PNG: {}", crate::one_line(e)),
    };
    let reader = || image::ImageReader::with_format(std::io::Cursor::new(&bytes), image::ImageFormat::Png);
    let (w, h) = reader().into_dimensions().map_err(unreadable)?;
    tlo2m_core::budget::bytes(|| format!("a {w} × {h} PNG"), &[w.into(), h.into(), 8])
        .map_err(|e| SequenceError::Image { path: path.to_path_buf(), message: e.to_string() })?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(tlo2m_core::budget::MAX_BYTES);
    let mut reader = reader();
    reader.limits(limits);
    reader.decode().map_err(unreadable)
}

/// Reads an 8-bit RGB PNG: (width, height, bytes). Other layouts are refused.
pub fn read_png_rgb8(path: &Path) -> Result<(usize, usize, Vec<u8>)> {
    match open(path)? {
        image::DynamicImage::ImageRgb8(img) => {
            Ok((img.width() as usize, img.height() as usize, img.into_raw()))
        }
        other => Err(SequenceError::Image {
            path: path.to_path_buf(),
            message: format!("expected an 8-bit RGB PNG, found {:?}", other.color()),
        }),
    }
}

/// Reads an 8-bit greyscale PNG.
pub fn read_png_gray8(path: &Path) -> Result<(usize, usize, Vec<u8>)> {
    match open(path)? {
        image::DynamicImage::ImageLuma8(img) => {
            Ok((img.width() as usize, img.height() as usize, img.into_raw()))
        }
        other => Err(SequenceError::Image {
            path: path.to_path_buf(),
            message: format!("expected an 8-bit greyscale PNG, found {:?}", other.color()),
        }),
    }
}

/// Reads a 16-bit greyscale PNG (depth). An 8-bit image is refused: its depth scale cannot be right.
pub fn read_png_u16(path: &Path) -> Result<(usize, usize, Vec<u16>)> {
    match open(path)? {
        image::DynamicImage::ImageLuma16(img) => {
            Ok((img.width() as usize, img.height() as usize, img.into_raw()))
        }
        other => Err(SequenceError::Image {
            path: path.to_path_buf(),
            message: format!(
                "expected a 16-bit greyscale depth PNG (millimetres), found {:?}",
                other.color()
            ),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_png_whose_header_asks_past_the_budget_is_refused_before_decoding() {
        let dir = std::env::temp_dir().join(format!("tlo2m-png-budget-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("small.png");
        write_png_rgb8(&path, 2, 1, &[1, 2, 3, 4, 5, 6]).unwrap();
        assert_eq!(read_png_rgb8(&path).unwrap(), (2, 1, vec![1, 2, 3, 4, 5, 6]));
        // The same file claiming 100 000 × 100 000 pixels (a valid IHDR, its CRC redone).
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[16..20].copy_from_slice(&100_000u32.to_be_bytes());
        bytes[20..24].copy_from_slice(&100_000u32.to_be_bytes());
        let crc = crc32fast::hash(&bytes[12..29]);
        bytes[29..33].copy_from_slice(&crc.to_be_bytes());
        let huge = dir.join("huge.png");
        std::fs::write(&huge, &bytes).unwrap();
        let e = read_png_rgb8(&huge).unwrap_err().to_string();
        assert!(
            e.contains("huge.png") && e.contains("100000 × 100000 PNG would need") && e.contains("2 GiB"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn inputs_are_regular_files() {
        let dir = std::env::temp_dir().join(format!("tlo2m-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.txt"), b"text").unwrap();
        assert_eq!(read_input_to_string(dir.join("a.txt")).unwrap(), "text");
        assert!(read_input(&dir).unwrap_err().to_string().contains("not a regular file"));
        if Path::new("/dev/zero").exists() {
            assert!(
                read_input(Path::new("/dev/zero")).unwrap_err().to_string().contains("not a regular file")
            );
        }
        assert!(read_input(dir.join("missing")).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn atomic_writes_name_the_target_and_leave_nothing_behind() {
        let dir = std::env::temp_dir().join(format!("tlo2m-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.bin");
        write_atomically(&target, b"first").unwrap();
        write_atomically(&target, b"second").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"second");
        // A folder where the file should go: the rename fails, the error names the target, and
        // neither a temporary file nor a change to the folder is left.
        let blocked = dir.join("blocked");
        std::fs::create_dir_all(blocked.join("inside")).unwrap();
        let e = write_atomically(&blocked, b"x").unwrap_err();
        assert!(matches!(&e, SequenceError::Io { path, .. } if *path == blocked), "{e}");
        // A missing folder: the error names the target too.
        let missing = dir.join("no-such-folder").join("out.bin");
        let e = write_atomically(&missing, b"x").unwrap_err();
        assert!(matches!(&e, SequenceError::Io { path, .. } if *path == missing), "{e}");
        let mut left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["blocked", "out.bin"]);
        assert!(blocked.join("inside").is_dir());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
