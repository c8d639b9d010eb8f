//! Archives from elsewhere (FMUs, SSPs) unpacked so that nothing in them reaches outside them:
//! every entry's name stays inside the unpacked folder (no `..`, no absolute path, no drive),
//! symbolic links are refused, and sizes are bounded before anything is inflated. Paths that the
//! archive's own files name (an SSD's component `source`, an FMU's `modelIdentifier`) are
//! resolved inside it by [`inside`] and [`library_name`].
//!
//! The bounds are set by two environment variables (README "Reliability"):
//! `DRILLSIM_MAX_UNPACKED_MB` (everything one archive unpacks to, default 2048 MB) and
//! `DRILLSIM_MAX_DESCRIPTION_MB` (one `modelDescription.xml` or `SystemStructure.ssd`, default
//! 64 MB). What drillsim's own FMUs unpack to, far below both, is measured in master/README.md.

use std::io::{Read, Write};
use std::path::{Component, Path, PathBuf};

use crate::error::Error;

const MB: u64 = 1 << 20;
const DEFAULT_UNPACKED_MB: u64 = 2048;
const DEFAULT_DESCRIPTION_MB: u64 = 64;

/// The size bounds, from the environment.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    pub unpacked_bytes: u64,
    pub description_bytes: u64,
}

impl Limits {
    pub fn from_env() -> Result<Limits, Error> {
        let read = |name: &str, default: u64| -> Result<u64, Error> {
            match std::env::var(name) {
                Err(_) => Ok(default * MB),
                Ok(text) => match text.trim().parse::<u64>() {
                    Ok(mb) if mb > 0 => Ok(mb.saturating_mul(MB)),
                    _ => Err(Error::options(format!(
                        "{name}={text}: expected a whole number of megabytes > 0"
                    ))),
                },
            }
        };
        Ok(Limits {
            unpacked_bytes: read("DRILLSIM_MAX_UNPACKED_MB", DEFAULT_UNPACKED_MB)?,
            description_bytes: read("DRILLSIM_MAX_DESCRIPTION_MB", DEFAULT_DESCRIPTION_MB)?,
        })
    }
}

/// An unpacked archive in a temporary directory, removed when dropped.
pub struct Unpacked(pub PathBuf);

impl Drop for Unpacked {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn open(archive: &Path) -> Result<zip::ZipArchive<std::fs::File>, Error> {
    let file = std::fs::File::open(archive).map_err(|e| {
        let message = format!("cannot open {}: {e}", archive.display());
        Error::io(archive, message, e)
    })?;
    zip::ZipArchive::new(file).map_err(|e| {
        Error::archive(
            archive,
            format!("{} is not a zip archive: {e}", archive.display()),
        )
    })
}

fn unique() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

/// An entry name as a relative path inside the archive, or why it is refused.
fn entry_path(name: &str) -> Result<PathBuf, String> {
    let path = Path::new(name);
    let mut relative = PathBuf::new();
    for part in path.components() {
        match part {
            Component::Normal(p) => relative.push(p),
            Component::CurDir => {}
            Component::ParentDir => return Err("it climbs out with '..'".into()),
            Component::RootDir | Component::Prefix(_) => {
                return Err("it is an absolute path".into())
            }
        }
    }
    if name.contains('\\') || name.contains('\0') {
        return Err("it holds a backslash or NUL".into());
    }
    Ok(relative)
}

/// Unpack `archive` into a new temporary directory. Every entry is checked before anything is
/// written: its name (inside the archive, see [`entry_path`]), not a symbolic link, and the
/// declared sizes against [`Limits::unpacked_bytes`]; while inflating, the bytes written are
/// counted too, so an entry that lies about its size is stopped at the bound.
pub fn unpack(archive: &Path) -> Result<Unpacked, Error> {
    let limits = Limits::from_env()?;
    let mut zip = open(archive)?;
    let shown = archive.display();
    let refused = |message: String| Error::archive(archive, message);
    let mut declared: u64 = 0;
    for i in 0..zip.len() {
        let entry = zip
            .by_index_raw(i)
            .map_err(|e| refused(format!("{shown}: entry {i}: {e}")))?;
        let name = entry.name().to_string();
        entry_path(&name)
            .map_err(|why| refused(format!("{shown}: entry '{name}' is refused: {why}")))?;
        if entry.is_symlink() {
            return Err(refused(format!(
                "{shown}: entry '{name}' is refused: it is a symbolic link"
            )));
        }
        declared = declared.saturating_add(entry.size());
    }
    if declared > limits.unpacked_bytes {
        return Err(refused(format!(
            "{shown} would unpack to {} MB, more than the {} MB allowed (DRILLSIM_MAX_UNPACKED_MB)",
            declared / MB,
            limits.unpacked_bytes / MB
        )));
    }
    let stem = archive
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("archive");
    let stem: String = stem
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect();
    let dir = std::env::temp_dir().join(format!(
        "drillsim-{}-{stem}-{}",
        std::process::id(),
        unique()
    ));
    std::fs::create_dir_all(&dir).map_err(|e| {
        let message = format!("cannot create {}: {e}", dir.display());
        Error::io(&dir, message, e)
    })?;
    let unpacked = Unpacked(dir.clone());
    let mut budget = limits.unpacked_bytes;
    for i in 0..zip.len() {
        let mut entry = zip
            .by_index(i)
            .map_err(|e| refused(format!("{shown}: entry {i}: {e}")))?;
        let name = entry.name().to_string();
        let target = dir.join(
            entry_path(&name).map_err(|why| refused(format!("{shown}: entry '{name}': {why}")))?,
        );
        let written = |e: std::io::Error| {
            let message = format!("cannot unpack {shown} into {}: {e}", dir.display());
            Error::io(&dir, message, e)
        };
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(written)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(written)?;
        }
        // create_new: two entries of one name (a zip may hold both) do not overwrite each other.
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&target)
            .map_err(|e| {
                let message = format!("{shown}: entry '{name}': {e}");
                Error::io(&target, message, e)
            })?;
        let copied = copy_bounded(&mut entry, &mut file, budget).map_err(|e| {
            let message = format!(
                "cannot unpack {shown} (entry '{name}') into {}: {e}",
                dir.display()
            );
            Error::io(&dir, message, e)
        })?;
        let Some(copied) = copied else {
            return Err(refused(format!(
                "{shown}: entry '{name}' inflates past the {} MB allowed (DRILLSIM_MAX_UNPACKED_MB)",
                limits.unpacked_bytes / MB
            )));
        };
        budget -= copied;
    }
    Ok(unpacked)
}

/// Copy at most `budget` bytes; `None` if there were more.
fn copy_bounded(
    from: &mut impl Read,
    to: &mut impl Write,
    budget: u64,
) -> std::io::Result<Option<u64>> {
    let copied = std::io::copy(&mut from.take(budget), to)?;
    let mut probe = [0u8; 1];
    if copied == budget && from.read(&mut probe)? > 0 {
        return Ok(None);
    }
    to.flush()?;
    Ok(Some(copied))
}

/// The text of one entry (a description: `modelDescription.xml`), read without unpacking the
/// archive and refused past [`Limits::description_bytes`].
pub fn read_text(archive: &Path, name: &str) -> Result<String, Error> {
    let limits = Limits::from_env()?;
    let mut zip = open(archive)?;
    let shown = archive.display();
    let entry = zip.by_name(name).map_err(|_| {
        Error::archive(
            archive,
            format!("{shown}: no {name} at the top of the archive"),
        )
    })?;
    read_bounded(entry, name, limits.description_bytes)
        .map_err(|e| Error::archive(archive, format!("{shown}: {e}")))
}

fn read_bounded(from: impl Read, name: &str, bound: u64) -> Result<String, String> {
    let mut bytes = Vec::new();
    from.take(bound + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {name}: {e}"))?;
    if bytes.len() as u64 > bound {
        return Err(format!(
            "{name} is larger than the {} MB allowed (DRILLSIM_MAX_DESCRIPTION_MB)",
            bound / MB
        ));
    }
    String::from_utf8(bytes).map_err(|_| format!("{name} is not UTF-8 text"))
}

/// A path an archive's file names (an SSD's component `source`), resolved inside the unpacked
/// `dir`: relative, without `..`, no URI scheme, and (after following any link) still inside.
pub fn inside(dir: &Path, relative: &str) -> Result<PathBuf, Error> {
    resolve_inside(dir, relative).map_err(|e| Error::archive(dir, e))
}

fn resolve_inside(dir: &Path, relative: &str) -> Result<PathBuf, String> {
    if let Some((scheme, _)) = relative.split_once(':') {
        if scheme.len() > 1
            && scheme
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        {
            return Err(format!(
                "'{relative}' is a URI ({scheme}:), not a file inside the archive"
            ));
        }
    }
    let path = entry_path(relative).map_err(|why| format!("'{relative}' is refused: {why}"))?;
    let joined = dir.join(&path);
    let real = joined
        .canonicalize()
        .map_err(|e| format!("'{relative}' is not in the archive: {e}"))?;
    let root = dir
        .canonicalize()
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    if !real.starts_with(&root) {
        return Err(format!("'{relative}' leads outside the archive"));
    }
    Ok(real)
}

/// An FMU's `modelIdentifier` checked as the standard defines it (a C function prefix and a
/// file name), so the library path made from it stays in `binaries/<platform>/`.
pub fn library_name(model_identifier: &str) -> Result<&str, Error> {
    let mut chars = model_identifier.chars();
    let first_ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if first_ok && chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        Ok(model_identifier)
    } else {
        Err(Error::fmu(format!(
            "modelIdentifier \"{model_identifier}\" is not a C identifier (FMI 2.0 §2.2: it names the \
             functions and the binary), so no library is loaded from it"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write_zip(path: &Path, entries: &[(&str, &[u8])], link: Option<(&str, &str)>) {
        let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        let options = zip::write::SimpleFileOptions::default();
        for (name, data) in entries {
            zip.start_file(*name, options).unwrap();
            zip.write_all(data).unwrap();
        }
        if let Some((name, target)) = link {
            zip.add_symlink(name, target, options).unwrap();
        }
        zip.finish().unwrap();
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "drillsim-archive-test-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn entries_that_climb_out_or_are_absolute_or_links_are_refused_by_name() {
        let dir = scratch("refused");
        let absolute = dir.join("evil.txt").to_string_lossy().into_owned();
        for (entry, why) in [("../evil.txt", ".."), (absolute.as_str(), "absolute")] {
            let zip = dir.join("a.zip");
            write_zip(&zip, &[("ok.txt", b"x"), (entry, b"y")], None);
            let e = unpack(&zip).err().expect("refused");
            assert!(matches!(&e, Error::Archive { path, .. } if *path == zip));
            let e = e.to_string();
            assert!(e.contains(entry) && e.contains(why), "{e}");
        }
        let zip = dir.join("link.zip");
        write_zip(
            &zip,
            &[("ok.txt", b"x")],
            Some((
                "resources/config.json",
                &*dir.join("outside.txt").to_string_lossy(),
            )),
        );
        let e = unpack(&zip).err().expect("refused").to_string();
        assert!(
            e.contains("resources/config.json") && e.contains("symbolic link"),
            "{e}"
        );
    }

    #[test]
    fn a_plain_archive_unpacks_and_is_removed_when_dropped() {
        let dir = scratch("plain");
        let zip = dir.join("p.zip");
        write_zip(&zip, &[("a/b.txt", b"hello"), ("c.txt", b"")], None);
        let unpacked = unpack(&zip).expect("unpacks");
        let root = unpacked.0.clone();
        assert_eq!(std::fs::read(root.join("a/b.txt")).unwrap(), b"hello");
        assert_eq!(
            inside(&root, "a/b.txt").unwrap(),
            root.join("a/b.txt").canonicalize().unwrap()
        );
        drop(unpacked);
        assert!(!root.exists());
    }

    #[test]
    fn sources_outside_the_archive_are_refused() {
        let dir = scratch("inside");
        std::fs::write(dir.join("x.fmu"), b"").unwrap();
        // A real file outside, by absolute path and by URI.
        let absolute = dir.join("x.fmu").to_string_lossy().into_owned();
        let uri = format!("file://{absolute}");
        for bad in ["../x.fmu", &absolute, &uri, "resources/../../x.fmu"] {
            assert!(inside(&dir.join("sub"), bad).is_err(), "{bad} accepted");
        }
        assert!(inside(&dir, "./x.fmu").is_ok());
    }

    #[test]
    fn model_identifiers_are_c_identifiers() {
        assert!(library_name("bha").is_ok());
        assert!(library_name("_x9").is_ok());
        for bad in ["../../evil", "a/b", "", "9x", "a.b", "a b"] {
            assert!(library_name(bad).is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn bounded_copies_stop_at_the_bound() {
        let data = vec![7u8; 1000];
        let mut out = Vec::new();
        assert_eq!(
            copy_bounded(&mut &data[..], &mut out, 1000).unwrap(),
            Some(1000)
        );
        out.clear();
        assert_eq!(copy_bounded(&mut &data[..], &mut out, 999).unwrap(), None);
        let e = read_bounded(&data[..], "modelDescription.xml", 10).unwrap_err();
        assert!(
            e.contains("modelDescription.xml") && e.contains("DRILLSIM_MAX_DESCRIPTION_MB"),
            "{e}"
        );
    }
}
