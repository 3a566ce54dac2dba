//! An FMU opened for co-simulation: its archive unpacked (into a temporary folder removed
//! with the [`Fmu`]), its model description read, this platform's shared object loaded,
//! and the `file://` URI of its `resources` folder (FMI 2.0, 2.3: what `fmi2Instantiate`
//! is given).

use crate::description::Description;
use crate::error::EngineError;
use fmi_import::{Instantiation, Library, LogSink, Slave};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The folder under `binaries/` of this platform (FMI 2.0, 2.3).
pub const PLATFORM: &str = if cfg!(all(target_os = "windows", target_pointer_width = "64")) {
    "win64"
} else if cfg!(target_os = "windows") {
    "win32"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else if cfg!(target_pointer_width = "64") {
    "linux64"
} else {
    "linux32"
};

/// The file name extension of a shared object on this platform.
const LIBRARY_EXTENSION: &str = std::env::consts::DLL_EXTENSION;

/// Where the unpacked files live: a temporary folder of ours, or the caller's.
enum Folder {
    Temporary(tempfile::TempDir),
    Given(PathBuf),
}

impl Folder {
    fn path(&self) -> &Path {
        match self {
            Self::Temporary(t) => t.path(),
            Self::Given(p) => p,
        }
    }
}

/// An FMI 2.0 Co-Simulation FMU, ready to instantiate.
pub struct Fmu {
    source: String,
    folder: Option<Folder>,
    description: Description,
    library: Library,
    resources_uri: String,
}

impl Fmu {
    /// Opens a `.fmu` file (or an unpacked FMU folder).
    pub fn open(path: &Path) -> Result<Self, EngineError> {
        if path.is_dir() {
            return Self::unpacked(path, Folder::Given(path.to_path_buf()));
        }
        let io = |source| EngineError::Io {
            path: path.display().to_string(),
            source,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let mut archive = zip::ZipArchive::new(file).map_err(|source| EngineError::Zip {
            path: path.display().to_string(),
            source,
        })?;
        let dir = tempfile::Builder::new()
            .prefix("cosim-fmu-")
            .tempdir()
            .map_err(io)?;
        archive
            .extract(dir.path())
            .map_err(|source| EngineError::Zip {
                path: path.display().to_string(),
                source,
            })?;
        let root = dir.path().to_path_buf();
        let mut fmu = Self::unpacked(&root, Folder::Temporary(dir))?;
        fmu.source = path.display().to_string();
        Ok(fmu)
    }

    fn unpacked(root: &Path, folder: Folder) -> Result<Self, EngineError> {
        let xml_path = root.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path).map_err(|source| EngineError::Io {
            path: xml_path.display().to_string(),
            source,
        })?;
        let description = Description::parse(&xml).map_err(|source| EngineError::Description {
            path: root.display().to_string(),
            source,
        })?;
        let binary = root.join("binaries").join(PLATFORM).join(format!(
            "{}.{LIBRARY_EXTENSION}",
            description.model_identifier
        ));
        if !binary.is_file() {
            return Err(EngineError::Load(format!(
                "{}: no binary for this platform ({} is missing)",
                root.display(),
                binary.strip_prefix(root).unwrap_or(&binary).display()
            )));
        }
        let library = Library::load(&binary).map_err(EngineError::Load)?;
        let resources_uri = file_uri(&root.join("resources"));
        Ok(Self {
            source: root.display().to_string(),
            folder: Some(folder),
            description,
            library,
            resources_uri,
        })
    }

    /// A shared object built outside an FMU archive, described by the variable table it
    /// was built from (the workspace's tests, benchmarks and tools use the libraries cargo
    /// builds).
    pub fn from_table(
        library: &Path,
        info: &model_description::ModelInfo,
    ) -> Result<Self, EngineError> {
        let description =
            Description::of_table(info).map_err(|source| EngineError::Description {
                path: library.display().to_string(),
                source,
            })?;
        Ok(Self {
            source: library.display().to_string(),
            folder: None,
            description,
            library: Library::load(library).map_err(EngineError::Load)?,
            resources_uri: "file:///nonexistent/resources".into(),
        })
    }

    /// The file or folder it was opened from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The folder it is unpacked in (none for [`Fmu::from_table`]).
    pub fn folder(&self) -> Option<&Path> {
        self.folder.as_ref().map(Folder::path)
    }

    /// Its model description.
    pub fn description(&self) -> &Description {
        &self.description
    }

    /// The `file://` URI of its resources folder, as given to `fmi2Instantiate`.
    pub fn resources_uri(&self) -> &str {
        &self.resources_uri
    }

    /// A new Co-Simulation instance with a log sink of its own.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Slave, EngineError> {
        self.instantiate_into(name, logging_on, Arc::default())
    }

    /// A new Co-Simulation instance whose log lines go to `sink`.
    pub fn instantiate_into(
        &self,
        name: &str,
        logging_on: bool,
        sink: Arc<LogSink>,
    ) -> Result<Slave, EngineError> {
        self.library
            .instantiate_with(&Instantiation {
                name,
                guid: &self.description.guid,
                resources_uri: &self.resources_uri,
                logging_on,
                sink: Some(sink),
            })
            .map_err(|e| EngineError::Load(format!("{}: {e}", self.source)))
    }
}

/// The model description of a `.fmu` file (or an unpacked FMU folder), without
/// unpacking or loading anything else.
pub fn read_description(path: &Path) -> Result<Description, EngineError> {
    let io = |source| EngineError::Io {
        path: path.display().to_string(),
        source,
    };
    let xml = if path.is_dir() {
        std::fs::read_to_string(path.join("modelDescription.xml")).map_err(io)?
    } else {
        let zip_error = |source| EngineError::Zip {
            path: path.display().to_string(),
            source,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let mut archive = zip::ZipArchive::new(file).map_err(zip_error)?;
        let mut entry = archive.by_name("modelDescription.xml").map_err(zip_error)?;
        let mut xml = String::new();
        std::io::Read::read_to_string(&mut entry, &mut xml).map_err(io)?;
        xml
    };
    Description::parse(&xml).map_err(|source| EngineError::Description {
        path: path.display().to_string(),
        source,
    })
}

/// The `file://` URI of an absolute path (RFC 8089), bytes outside the unreserved set and
/// `/` percent-encoded.
pub fn file_uri(path: &Path) -> String {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let text = absolute.to_string_lossy().replace('\\', "/");
    let mut uri = String::from(if text.starts_with('/') {
        "file://"
    } else {
        "file:///"
    });
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/:".contains(&b) {
            uri.push(char::from(b));
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}
