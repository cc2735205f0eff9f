//! What kind of file a path holds, told from its first bytes: so that a file handed to the
//! wrong command is named for what it is (a log given to `export`, a map given to `map`, a 3D
//! scene given to `explore`) instead of failing on what it is not.

use crate::error::{Error, Result};
use std::io::Read;
use std::path::Path;

/// The kinds of file haptimap reads or writes, and a few it is often handed by mistake.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// Nothing at that path.
    Missing,
    /// A directory with a rosbag2 `metadata.yaml`.
    BagFolder,
    /// Another directory.
    Directory,
    /// An MCAP file (a haptimap log, a scan's log, a ROS 2 bag in MCAP storage).
    Mcap,
    /// A ROS 2 bag in sqlite3 storage (`.db3`).
    Sqlite,
    /// A ROS 1 bag.
    Ros1Bag,
    /// A 2D map (`haptimap.map`).
    Map2d,
    /// A 3D map (`haptimap.map3d`).
    Map3d,
    /// A 2D scene file (an `objects` list of polygons, no `format`).
    Scene2d,
    /// A 3D scene file (`haptimap.scene3d`).
    Scene3d,
    /// A truth file (`traversed_profile_xz`).
    Truth,
    /// A sweep plan (its `scenes` and the other axes).
    SweepPlan,
    /// Another JSON document.
    Json,
    /// A picture (PNG, SVG).
    Picture,
    /// A CSV table.
    Csv,
    /// Anything else.
    Other,
}

impl FileKind {
    /// The kind, in words, with an article: "a 2D map (haptimap.map)".
    pub fn describe(self) -> &'static str {
        match self {
            FileKind::Missing => "nothing (no such file)",
            FileKind::BagFolder => "a rosbag2 bag folder",
            FileKind::Directory => "a directory",
            FileKind::Mcap => "an MCAP log",
            FileKind::Sqlite => "a ROS 2 bag in sqlite3 storage",
            FileKind::Ros1Bag => "a ROS 1 bag",
            FileKind::Map2d => "a 2D map (haptimap.map)",
            FileKind::Map3d => "a 3D map (haptimap.map3d)",
            FileKind::Scene2d => "a 2D scene file",
            FileKind::Scene3d => "a 3D scene file (haptimap.scene3d)",
            FileKind::Truth => "a ground-truth file",
            FileKind::SweepPlan => "a sweep plan",
            FileKind::Json => "a JSON file",
            FileKind::Picture => "a picture",
            FileKind::Csv => "a CSV table",
            FileKind::Other => "a file of another kind",
        }
    }

    /// The command that takes such a file, for `path`: `haptimap map PATH` for a log.
    pub fn command(self, path: &Path) -> Option<String> {
        let p = path.display();
        Some(match self {
            FileKind::BagFolder | FileKind::Mcap => format!("map it with `haptimap map {p}`"),
            FileKind::Map2d => format!("draw or convert it with `haptimap export {p} --format svg`"),
            FileKind::Map3d => format!("convert it with `haptimap export {p} --format ply`"),
            FileKind::Scene2d => format!("explore it with `haptimap explore --scene {p}`"),
            FileKind::Scene3d => format!("scan it with `haptimap scan --scene {p}`"),
            FileKind::Truth => format!("compare a map with it: `haptimap map LOG --truth {p}`"),
            FileKind::SweepPlan => format!("run it with `haptimap sweep --plan {p}`"),
            FileKind::Sqlite => {
                "convert it to MCAP first: `ros2 bag convert` (see `haptimap map`'s message for it)".into()
            }
            FileKind::Ros1Bag => "convert it to a ROS 2 bag first (`rosbags-convert`)".into(),
            _ => return None,
        })
    }
}

/// Checks that `path` holds one of the kinds `wanted` (`what` names them: "a map file"): a
/// file of another known kind is refused, named for what it is, with the command that takes
/// it. An unknown JSON document, a missing file or one of no known kind passes: its reader says
/// what is wrong with it.
///
/// # Errors
/// [`Error::WrongKind`].
pub fn expect(path: &Path, wanted: &[FileKind], what: &'static str) -> Result<()> {
    let kind = sniff(path);
    if wanted.contains(&kind) || matches!(kind, FileKind::Missing | FileKind::Json | FileKind::Other) {
        return Ok(());
    }
    Err(Error::WrongKind {
        path: path.to_path_buf(),
        found: kind.describe(),
        wanted: what,
        hint: kind.command(path),
    })
}

/// The kind of what `path` holds (a regular file's first 64 KiB read, never a pipe's; a JSON document up to 16 MiB parsed
/// for its `format` and top-level keys).
pub fn sniff(path: &Path) -> FileKind {
    let Ok(meta) = std::fs::metadata(path) else { return FileKind::Missing };
    if meta.is_dir() {
        return if path.join("metadata.yaml").is_file() { FileKind::BagFolder } else { FileKind::Directory };
    }
    if !meta.is_file() {
        // A pipe or a device (`/dev/stdin`): what it holds is read once, by its reader.
        return FileKind::Other;
    }
    let mut head = Vec::new();
    let Ok(f) = std::fs::File::open(path) else { return FileKind::Other };
    if f.take(64 * 1024).read_to_end(&mut head).is_err() {
        return FileKind::Other;
    }
    sniff_bytes(&head, path)
}

/// The kind of a file whose first bytes are `head` (the whole file is read again for JSON).
fn sniff_bytes(head: &[u8], path: &Path) -> FileKind {
    if head.starts_with(b"\x89MCAP0\r\n") {
        return FileKind::Mcap;
    }
    if head.starts_with(b"SQLite format 3\0") {
        return FileKind::Sqlite;
    }
    if head.starts_with(b"#ROSBAG") {
        return FileKind::Ros1Bag;
    }
    if head.starts_with(b"\x89PNG") {
        return FileKind::Picture;
    }
    let text = String::from_utf8_lossy(head);
    let text = text.trim_start_matches('\u{feff}').trim_start();
    if text.starts_with("<?xml") || text.starts_with("<svg") {
        return FileKind::Picture;
    }
    if text.starts_with('{') {
        return json_kind(path);
    }
    let first = text.lines().next().unwrap_or("");
    if first.contains(',') && first.split(',').count() >= 3 && !first.contains('{') {
        return FileKind::Csv;
    }
    FileKind::Other
}

/// The kind of a JSON document: by its `format`, or by its top-level keys.
fn json_kind(path: &Path) -> FileKind {
    #[derive(serde::Deserialize)]
    struct Head {
        format: Option<serde_json::Value>,
        objects: Option<serde::de::IgnoredAny>,
        traversed_profile_xz: Option<serde::de::IgnoredAny>,
        scenes: Option<serde::de::IgnoredAny>,
    }
    let Ok(text) = super::read_text(path, super::MAX_JSON_FILE) else { return FileKind::Json };
    let Ok(h) = serde_json::from_str::<Head>(super::strip_bom(&text)) else { return FileKind::Json };
    match h.format.as_ref().and_then(|f| f.as_str()) {
        Some("haptimap.map") => FileKind::Map2d,
        Some("haptimap.map3d") => FileKind::Map3d,
        Some("haptimap.scene3d") => FileKind::Scene3d,
        Some(_) => FileKind::Json,
        None if h.traversed_profile_xz.is_some() => FileKind::Truth,
        None if h.objects.is_some() => FileKind::Scene2d,
        None if h.scenes.is_some() => FileKind::SweepPlan,
        None => FileKind::Json,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kind_of(name: &str, bytes: &[u8]) -> FileKind {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        sniff(&p)
    }

    #[test]
    fn each_kind_is_told_from_its_bytes() {
        assert_eq!(kind_of("a.mcap", b"\x89MCAP0\r\n\x01rest"), FileKind::Mcap);
        assert_eq!(kind_of("a.db3", b"SQLite format 3\0...."), FileKind::Sqlite);
        assert_eq!(kind_of("a.bag", b"#ROSBAG V2.0\n"), FileKind::Ros1Bag);
        assert_eq!(kind_of("m.json", br#"{"format": "haptimap.map", "version": 1}"#), FileKind::Map2d);
        assert_eq!(kind_of("m.json", b"\xef\xbb\xbf{\"format\": \"haptimap.map3d\"}"), FileKind::Map3d);
        assert_eq!(kind_of("s.json", br#"{"format": "haptimap.scene3d", "objects": []}"#), FileKind::Scene3d);
        assert_eq!(kind_of("s.json", br#"{"name": "x", "objects": []}"#), FileKind::Scene2d);
        assert_eq!(kind_of("t.json", br#"{"traversed_profile_xz": [], "corners": []}"#), FileKind::Truth);
        assert_eq!(kind_of("x.json", br#"{"a": 1}"#), FileKind::Json);
        assert_eq!(kind_of("x.json", b"{ not json"), FileKind::Json);
        assert_eq!(kind_of("x.svg", b"<?xml version=\"1.0\"?><svg/>"), FileKind::Picture);
        assert_eq!(kind_of("x.csv", b"t,x,z,fx\n0,1,2,3\n"), FileKind::Csv);
        assert_eq!(kind_of("x.txt", b"hello"), FileKind::Other);
        let d = tempfile::tempdir().unwrap();
        assert_eq!(sniff(d.path()), FileKind::Directory);
        std::fs::write(d.path().join("metadata.yaml"), "x").unwrap();
        assert_eq!(sniff(d.path()), FileKind::BagFolder);
        assert_eq!(sniff(&d.path().join("nothing")), FileKind::Missing);
        assert!(FileKind::Mcap.command(Path::new("a.mcap")).unwrap().contains("haptimap map a.mcap"));
    }
}
