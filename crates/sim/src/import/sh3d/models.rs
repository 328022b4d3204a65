//! Furniture models: where they are looked up (the home's archive, the folder of a bare
//! `Home.xml`, Sweet Home 3D's jar) and how the importer reads and caches them.

use super::importer::Importer;
use super::{JAR_NAME, SH3D_DIR_ENV, sh3d_install_dir};
use crate::error::{Result, SimError};
use crate::import::obj::{ObjPart, obj_parts};
use crate::import::zipfile::ZipArchive;
use std::cell::OnceCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// Opens Sweet Home 3D's jar, or says how to install it.
pub(super) fn open_jar() -> Result<ZipArchive> {
    let dir = sh3d_install_dir();
    let path = dir.join(JAR_NAME);
    if !path.is_file() {
        return Err(SimError::InvalidScene {
            scene: "sh3d".into(),
            message: format!(
                "Sweet Home 3D is not installed ({} not found): run scripts/setup-sh3d.sh, or set {SH3D_DIR_ENV} to its folder",
                path.display()
            ),
        });
    }
    ZipArchive::open(&path)
}

/// Where models are looked up, in order: the home's archive, the folder of a bare `Home.xml`,
/// Sweet Home 3D's jar (opened on first need).
pub(super) struct ModelSource {
    pub(super) archive: Option<Rc<ZipArchive>>,
    pub(super) dir: Option<PathBuf>,
    /// Sweet Home 3D's jar once looked for (`None` inside: not installed).
    pub(super) jar: OnceCell<Option<Rc<ZipArchive>>>,
}

impl ModelSource {
    /// The bytes of a model entry (`Ok(None)`: found nowhere).
    fn read(&self, entry: &str) -> Result<Option<Vec<u8>>> {
        if let Some(archive) = &self.archive
            && let Some(b) = archive.read(entry)?
        {
            return Ok(Some(b));
        }
        if let Some(dir) = &self.dir {
            let p = dir.join(entry);
            if p.is_file() {
                return tlo2m_sequence::read_input(&p)
                    .map(Some)
                    .map_err(|source| SimError::Io { path: p, source });
            }
        }
        match self.jar.get_or_init(|| open_jar().ok().map(Rc::new)) {
            Some(jar) => jar.read(entry),
            None => Ok(None),
        }
    }
}

/// A model entry name from a `model` attribute: the part after `!/` of a `jar:` URL, without a
/// leading `/`.
fn model_entry(model: &str) -> &str {
    let inner = model.rsplit_once("!/").map_or(model, |(_, e)| e);
    inner.trim_start_matches('/')
}

/// A parsed model (its parts in the model's own frame).
pub(super) type Model = Rc<Vec<ObjPart>>;

impl Importer<'_, '_> {
    /// The parsed model of a `model` attribute (cached; the error is the warning's text).
    pub(super) fn model(&mut self, model: &str) -> std::result::Result<Model, String> {
        if let Some(m) = self.model_cache.get(model) {
            return m.clone();
        }
        let entry = model_entry(model).to_string();
        let loaded = self.load_model(&entry);
        self.model_cache.insert(model.to_string(), loaded.clone());
        loaded
    }

    fn load_model(&mut self, entry: &str) -> std::result::Result<Model, String> {
        let bytes = match self.models.read(entry) {
            Ok(Some(b)) => b,
            Ok(None) => return Err(format!("model {entry} not found")),
            Err(e) => return Err(format!("model {entry}: {}", tlo2m_sequence::one_line(e))),
        };
        if !entry.to_ascii_lowercase().ends_with(".obj") {
            return Err(format!("model {entry}: only OBJ models are read"));
        }
        let dir = entry.rsplit_once('/').map_or("", |(d, _)| d).to_string();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let models = &self.models;
        let parts = obj_parts(&text, true, |mtl: &Path| {
            let name = mtl.to_string_lossy().replace('\\', "/");
            let full = if dir.is_empty() { name } else { format!("{dir}/{name}") };
            models.read(&full).ok().flatten()
        })
        .map_err(|e| format!("model {entry}: {}", tlo2m_sequence::one_line(e)))?;
        Ok(Rc::new(parts))
    }
}
