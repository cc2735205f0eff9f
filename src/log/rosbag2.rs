//! rosbag2 bag folders — what `ros2 bag record` writes: a folder with a `metadata.yaml` and the
//! bag's files, split by size or duration — read as one stream, and the formats haptimap does
//! not read recognised and named with the command that converts them.
//!
//! [`open`] looks at what a path is:
//! - an MCAP file (its magic), read as it is;
//! - a folder (or its `metadata.yaml`): the files its metadata lists, in order (`files[].path`,
//!   or `relative_file_paths`); without a `metadata.yaml`, the folder's `.mcap` files in the
//!   order of their split index (a warning says so). A listed file that is missing is damage,
//!   said, and the others are read. Files compressed whole (`compression_mode: FILE`,
//!   `name_0.mcap.zstd`) are decompressed as a stream; messages compressed one by one
//!   (`compression_mode: MESSAGE`) are decompressed before decoding;
//! - a rosbag2 bag in sqlite3 storage (`.db3`), a ROS 1 bag (`.bag`), or a folder of them:
//!   refused, with how to convert it (`ros2 bag convert`, `rosbags-convert`, `mcap convert`).
//!
//! The `metadata.yaml` is read with a loader that takes at most [`MAX_METADATA`] bytes,
//! [`MAX_NODES`] nodes and [`MAX_DEPTH`] levels, and refuses YAML aliases (rosbag2 writes
//! none; an alias is how a small file expands to a huge tree). A listed path must stay inside
//! the folder: no `..`, no absolute paths.

use super::reader::{self, Event, ReadOptions, ReadReport};
use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// The `custom_data` key of a bag folder's `metadata.yaml` that holds its tool (a [`crate::robot::Tool`] as
/// JSON).
pub const CUSTOM_TOOL: &str = "haptimap.tool";
/// The `custom_data` key that holds the mass below the sensor (a [`crate::robot::Payload`] as JSON).
pub const CUSTOM_PAYLOAD: &str = "haptimap.payload";

/// The name of a bag folder's metadata file.
pub const METADATA_FILE: &str = "metadata.yaml";
/// The largest `metadata.yaml` read \[bytes\] (1 MiB; rosbag2 writes a few KiB).
pub const MAX_METADATA: u64 = 1 << 20;
/// The most YAML nodes a `metadata.yaml` may have.
pub const MAX_NODES: usize = 100_000;
/// The deepest a `metadata.yaml` may nest.
pub const MAX_DEPTH: usize = 32;
/// The most files a bag folder may list.
pub const MAX_FILES: usize = 100_000;
/// The largest message decompressed from a bag compressed per message \[bytes\].
pub const MAX_MESSAGE: usize = 4 << 20;

/// What a file's first bytes say it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// MCAP.
    Mcap,
    /// SQLite 3 (rosbag2's sqlite3 storage, `.db3`).
    Sqlite,
    /// A ROS 1 bag (`#ROSBAG V2.0`).
    Ros1,
    /// A zstd frame.
    Zstd,
    /// An lz4 frame.
    Lz4,
    /// A gzip stream.
    Gzip,
    /// Something else.
    Unknown,
}

/// What `head` (a file's first bytes) is.
pub fn sniff(head: &[u8]) -> Kind {
    if head.starts_with(reader::MAGIC) {
        Kind::Mcap
    } else if head.starts_with(b"SQLite format 3\0") {
        Kind::Sqlite
    } else if head.starts_with(b"#ROSBAG V") {
        Kind::Ros1
    } else if head.starts_with(&[0x28, 0xB5, 0x2F, 0xFD]) {
        Kind::Zstd
    } else if head.starts_with(&[0x04, 0x22, 0x4D, 0x18]) {
        Kind::Lz4
    } else if head.starts_with(&[0x1F, 0x8B]) {
        Kind::Gzip
    } else {
        Kind::Unknown
    }
}

/// How to convert a bag of kind `kind` at `path` to MCAP, as a sentence; `None` for kinds that
/// are not bags.
pub fn conversion_hint(kind: Kind, path: &Path) -> Option<String> {
    let p = path.display();
    match kind {
        Kind::Sqlite => Some(format!(
            "it is a ROS 2 bag in sqlite3 storage (.db3), which haptimap does not read: convert it to MCAP storage with `rosbags-convert --src {p} --dst {p}-mcap --dst-storage mcap` (pip install rosbags), or in a ROS 2 workspace with `ros2 bag convert -i {p} -o convert.yaml` where convert.yaml holds `output_bags: [{{uri: out, storage_id: mcap}}]`, or `mcap convert {p} out.mcap`; then map the result"
        )),
        Kind::Ros1 => Some(format!(
            "it is a ROS 1 bag, which haptimap does not read: convert it to a ROS 2 bag in MCAP storage with `rosbags-convert --src {p} --dst {p}-ros2 --dst-storage mcap` (pip install rosbags), or to MCAP with `mcap convert {p} out.mcap`; then map the result"
        )),
        _ => None,
    }
}

/// A bag folder's `metadata.yaml`, as far as haptimap uses it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Metadata {
    /// Its format version.
    pub version: Option<u64>,
    /// `storage_identifier`: `mcap`, `sqlite3`.
    pub storage: Option<String>,
    /// The files, in order, relative to the folder.
    pub files: Vec<String>,
    /// `compression_format`: empty, `zstd`.
    pub compression_format: String,
    /// `compression_mode`: empty, `FILE`, `MESSAGE`.
    pub compression_mode: String,
    /// `custom_data`: free key–value pairs (haptimap keeps its tool there).
    pub custom_data: BTreeMap<String, String>,
    /// `message_count`.
    pub message_count: Option<u64>,
    /// The topics: name, type and message count.
    pub topics: Vec<(String, String, u64)>,
    /// `ros_distro`.
    pub ros_distro: Option<String>,
}

/// A YAML node: scalars kept as text, mappings in order.
#[derive(Clone, Debug, PartialEq)]
pub enum Yaml {
    /// An empty or `null`/`~` plain scalar.
    Null,
    /// A scalar.
    Str(String),
    /// A sequence.
    Seq(Vec<Yaml>),
    /// A mapping.
    Map(Vec<(String, Yaml)>),
}

impl Yaml {
    /// The value of `key` of a mapping.
    pub fn get(&self, key: &str) -> Option<&Yaml> {
        match self {
            Yaml::Map(m) => m.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    /// The text of a scalar.
    pub fn str(&self) -> Option<&str> {
        match self {
            Yaml::Str(s) => Some(s),
            _ => None,
        }
    }

    /// A scalar as an unsigned integer.
    pub fn u64(&self) -> Option<u64> {
        self.str().and_then(|s| s.trim().parse().ok())
    }

    /// The items of a sequence (none for anything else).
    pub fn items(&self) -> &[Yaml] {
        match self {
            Yaml::Seq(v) => v,
            _ => &[],
        }
    }
}

/// Parses YAML text into a tree, within [`MAX_NODES`] and [`MAX_DEPTH`], refusing aliases.
///
/// # Errors
/// A sentence with the line of the fault.
pub fn parse_yaml(text: &str) -> std::result::Result<Yaml, String> {
    use yaml_rust2::parser::{Event as Y, Parser};
    use yaml_rust2::scanner::TScalarStyle;
    enum Open {
        Seq(Vec<Yaml>),
        Map(Vec<(String, Yaml)>, Option<String>),
    }
    let mut parser = Parser::new_from_str(text);
    let mut stack: Vec<Open> = Vec::new();
    let mut root: Option<Yaml> = None;
    let mut nodes = 0usize;
    loop {
        let (ev, mark) = parser.next_token().map_err(|e| e.to_string())?;
        let at = || format!("line {}", mark.line());
        let node = match ev {
            Y::StreamEnd => break,
            Y::StreamStart | Y::DocumentStart | Y::DocumentEnd | Y::Nothing => continue,
            Y::Alias(_) => return Err(format!("{}: YAML aliases are not accepted", at())),
            Y::SequenceStart(..) | Y::MappingStart(..) => {
                if stack.len() >= MAX_DEPTH {
                    return Err(format!("{}: nested deeper than {MAX_DEPTH} levels", at()));
                }
                stack.push(match ev {
                    Y::SequenceStart(..) => Open::Seq(Vec::new()),
                    _ => Open::Map(Vec::new(), None),
                });
                continue;
            }
            Y::SequenceEnd => match stack.pop() {
                Some(Open::Seq(v)) => Yaml::Seq(v),
                _ => return Err(format!("{}: unbalanced sequence", at())),
            },
            Y::MappingEnd => match stack.pop() {
                Some(Open::Map(m, None)) => Yaml::Map(m),
                _ => return Err(format!("{}: unbalanced mapping", at())),
            },
            Y::Scalar(s, style, ..) => {
                let plain = style == TScalarStyle::Plain;
                if plain && matches!(s.as_str(), "" | "~" | "null" | "Null" | "NULL") {
                    Yaml::Null
                } else {
                    Yaml::Str(s)
                }
            }
        };
        nodes += 1;
        if nodes > MAX_NODES {
            return Err(format!("{}: more than {MAX_NODES} nodes", at()));
        }
        match stack.last_mut() {
            None => {
                if root.is_some() {
                    return Err(format!("{}: more than one document", at()));
                }
                root = Some(node);
            }
            Some(Open::Seq(v)) => v.push(node),
            Some(Open::Map(m, key)) => match key.take() {
                Some(k) => m.push((k, node)),
                None => match node {
                    Yaml::Str(k) => *key = Some(k),
                    Yaml::Null => *key = Some(String::new()),
                    _ => return Err(format!("{}: a mapping key must be a scalar", at())),
                },
            },
        }
    }
    Ok(root.unwrap_or(Yaml::Null))
}

impl Metadata {
    /// Parses a `metadata.yaml`'s text.
    ///
    /// # Errors
    /// A sentence: the YAML does not parse, or is not a rosbag2 metadata file.
    pub fn parse(text: &str) -> std::result::Result<Metadata, String> {
        let y = parse_yaml(text)?;
        let Some(info) = y.get("rosbag2_bagfile_information") else {
            return Err("it has no `rosbag2_bagfile_information` (not a rosbag2 metadata file)".into());
        };
        let mut m = Metadata {
            version: info.get("version").and_then(Yaml::u64),
            storage: info.get("storage_identifier").and_then(Yaml::str).map(str::to_string),
            compression_format: info.get("compression_format").and_then(Yaml::str).unwrap_or("").to_string(),
            compression_mode: info.get("compression_mode").and_then(Yaml::str).unwrap_or("").to_string(),
            message_count: info.get("message_count").and_then(Yaml::u64),
            ros_distro: info.get("ros_distro").and_then(Yaml::str).map(str::to_string),
            ..Default::default()
        };
        // `files[].path` is what rosbag2 reads (it is in split order); older versions have only
        // `relative_file_paths`.
        let from_files: Vec<String> = info
            .get("files")
            .map(Yaml::items)
            .unwrap_or_default()
            .iter()
            .filter_map(|f| f.get("path").and_then(Yaml::str).map(str::to_string))
            .collect();
        m.files = if from_files.is_empty() {
            info.get("relative_file_paths")
                .map(Yaml::items)
                .unwrap_or_default()
                .iter()
                .filter_map(|f| f.str().map(str::to_string))
                .collect()
        } else {
            from_files
        };
        if m.files.len() > MAX_FILES {
            return Err(format!("it lists {} files, more than {MAX_FILES}", m.files.len()));
        }
        for f in &m.files {
            check_relative(f)?;
        }
        if let Some(Yaml::Map(kv)) = info.get("custom_data") {
            for (k, v) in kv {
                if let Some(v) = v.str() {
                    m.custom_data.insert(k.clone(), v.to_string());
                }
            }
        }
        for t in info.get("topics_with_message_count").map(Yaml::items).unwrap_or_default() {
            let meta = t.get("topic_metadata");
            let name = meta.and_then(|m| m.get("name")).and_then(Yaml::str);
            let ty = meta.and_then(|m| m.get("type")).and_then(Yaml::str);
            if let (Some(n), Some(ty)) = (name, ty) {
                let count = t.get("message_count").and_then(Yaml::u64).unwrap_or(0);
                m.topics.push((n.to_string(), ty.to_string(), count));
            }
        }
        Ok(m)
    }
}

/// A listed file must be a plain path inside the folder.
fn check_relative(f: &str) -> std::result::Result<(), String> {
    let p = Path::new(f);
    let plain =
        !f.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
    if !plain {
        return Err(format!("it lists the file `{f}`, which is not a path inside the bag folder"));
    }
    Ok(())
}

/// A log to read: one MCAP file, or a bag folder's files.
#[derive(Clone, Debug, PartialEq)]
pub enum LogInput {
    /// An MCAP file (or a pipe).
    File(PathBuf),
    /// A rosbag2 folder.
    Folder(Box<Folder>),
}

/// A rosbag2 folder, opened.
#[derive(Clone, Debug, PartialEq)]
pub struct Folder {
    /// The folder.
    pub dir: PathBuf,
    /// Its metadata (none: the folder has no `metadata.yaml`).
    pub metadata: Option<Metadata>,
    /// The files to read, in order.
    pub files: Vec<PathBuf>,
    /// Listed files that are not there.
    pub missing: Vec<PathBuf>,
    /// What opening it found worth saying.
    pub warnings: Vec<String>,
}

impl LogInput {
    /// The path as given.
    pub fn path(&self) -> &Path {
        match self {
            LogInput::File(p) => p,
            LogInput::Folder(f) => &f.dir,
        }
    }

    /// The folder's metadata, if any.
    pub fn metadata(&self) -> Option<&Metadata> {
        match self {
            LogInput::Folder(f) => f.metadata.as_ref(),
            LogInput::File(_) => None,
        }
    }
}

fn bad(path: &Path, reason: impl Into<String>) -> Error {
    Error::BadLog { path: path.to_path_buf(), reason: reason.into() }
}

/// The first bytes of a file (up to 16).
fn head(path: &Path) -> Result<Vec<u8>> {
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut buf = Vec::with_capacity(16);
    f.take(16).read_to_end(&mut buf).map_err(|e| Error::io(path, e))?;
    Ok(buf)
}

/// Refuses a file that is a bag of a kind haptimap does not read, with how to convert it.
fn refuse_other_bags(path: &Path, head: &[u8]) -> Result<()> {
    match conversion_hint(sniff(head), path) {
        Some(hint) => Err(bad(path, hint)),
        None => Ok(()),
    }
}

/// Opens a log: a file, a bag folder or a folder's `metadata.yaml`.
///
/// # Errors
/// [`Error::Io`] when the path cannot be read; [`Error::BadLog`] for a sqlite3 or ROS 1 bag
/// (with how to convert it), a folder with no bag files, or a `metadata.yaml` that does not parse
/// or lists paths outside the folder.
pub fn open(path: &Path) -> Result<LogInput> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return open_folder(path).map(|f| LogInput::Folder(Box::new(f)));
    }
    if path.file_name().is_some_and(|n| n == METADATA_FILE) {
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        return open_folder(dir).map(|f| LogInput::Folder(Box::new(f)));
    }
    if meta.is_file() {
        refuse_other_bags(path, &head(path)?)?;
        use crate::input::kind::{expect, FileKind};
        expect(path, &[FileKind::Mcap], "a log (an MCAP file, or a rosbag2 bag folder)")?;
    }
    Ok(LogInput::File(path.to_path_buf()))
}

/// The split index of a rosbag2 file name (`name_12.mcap` → 12), for ordering.
fn split_index(name: &str) -> (String, u64) {
    let stem = name.split('.').next().unwrap_or(name);
    match stem.rsplit_once('_') {
        Some((base, n)) if n.chars().all(|c| c.is_ascii_digit()) && !n.is_empty() => {
            (base.to_string(), n.parse().unwrap_or(u64::MAX))
        }
        _ => (stem.to_string(), 0),
    }
}

fn open_folder(dir: &Path) -> Result<Folder> {
    let meta_path = dir.join(METADATA_FILE);
    let mut warnings = Vec::new();
    let metadata = if meta_path.exists() {
        let text = crate::input::read_text(&meta_path, MAX_METADATA)?;
        let m = Metadata::parse(crate::input::strip_bom(&text)).map_err(|e| bad(&meta_path, e))?;
        Some(m)
    } else {
        None
    };
    let mut files = Vec::new();
    let mut missing = Vec::new();
    match &metadata {
        Some(m) => {
            if let Some(s) = m.storage.as_deref().filter(|s| *s == "sqlite3") {
                let _ = s;
                return Err(bad(dir, conversion_hint(Kind::Sqlite, dir).unwrap_or_default()));
            }
            if m.files.is_empty() {
                return Err(bad(&meta_path, "it lists no files"));
            }
            for f in &m.files {
                let p = dir.join(f);
                if p.is_file() {
                    files.push(p);
                } else {
                    warnings.push(format!("{}: listed in {METADATA_FILE} but not there", p.display()));
                    missing.push(p);
                }
            }
        }
        None => {
            let mut found: Vec<(String, u64, PathBuf)> = Vec::new();
            let mut other: Option<(Kind, PathBuf)> = None;
            for e in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
                let e = e.map_err(|e| Error::io(dir, e))?;
                let p = e.path();
                let name = e.file_name().to_string_lossy().into_owned();
                if !p.is_file() {
                    continue;
                }
                if name.ends_with(".mcap") || name.ends_with(".mcap.zstd") {
                    let (base, k) = split_index(&name);
                    found.push((base, k, p));
                } else if name.ends_with(".db3") || name.ends_with(".bag") {
                    let kind = sniff(&head(&p)?);
                    if other.is_none() && matches!(kind, Kind::Sqlite | Kind::Ros1) {
                        other = Some((kind, p));
                    }
                }
            }
            if found.is_empty() {
                if let Some((kind, _)) = other {
                    return Err(bad(dir, conversion_hint(kind, dir).unwrap_or_default()));
                }
                return Err(bad(
                    dir,
                    format!(
                        "is a directory with neither a {METADATA_FILE} nor .mcap files: not a bag folder"
                    ),
                ));
            }
            found.sort();
            // Without a metadata.yaml, the files of one bag share its name (rosbag2 writes
            // `<name>_0.mcap`, `<name>_1.mcap`, ...); files of several names are separate logs.
            let mut names: Vec<&str> = found.iter().map(|f| f.0.as_str()).collect();
            names.dedup();
            if names.len() > 1 {
                let first = found[0].2.display();
                return Err(bad(
                    dir,
                    format!(
                        "is a directory of {} separate logs ({}), not a bag folder (it has no {METADATA_FILE}, and rosbag2 names a bag's files <name>_0.mcap, <name>_1.mcap, ...): map one at a time, e.g. `haptimap map {first}`",
                        names.len(),
                        names.iter().take(4).map(|n| format!("{n}*.mcap")).collect::<Vec<_>>().join(", ")
                            + if names.len() > 4 { ", ..." } else { "" }
                    ),
                ));
            }
            warnings.push(format!(
                "{}: no {METADATA_FILE}; read its {} .mcap files in the order of their names",
                dir.display(),
                found.len()
            ));
            files = found.into_iter().map(|f| f.2).collect();
        }
    }
    for f in &files {
        if !f.to_string_lossy().ends_with(".zstd") {
            refuse_other_bags(f, &head(f)?)?;
        }
    }
    if files.is_empty() {
        return Err(bad(dir, format!("none of the files its {METADATA_FILE} lists is there")));
    }
    Ok(Folder { dir: dir.to_path_buf(), metadata, files, missing, warnings })
}

/// Reads a log — a file, or a folder's files one after the other as one stream — handing every
/// event to `on_event`; each file starts with an [`Event::File`]. The reports of a folder's files
/// are summed (warnings name their file), and its missing files are damage.
///
/// # Errors
/// As [`reader::read`], for any of the files.
pub fn read(input: &LogInput, opts: &ReadOptions, mut on_event: impl FnMut(Event<'_>)) -> Result<ReadReport> {
    match input {
        LogInput::File(p) => {
            on_event(Event::File { index: 0, path: p });
            reader::read(p, opts, on_event)
        }
        LogInput::Folder(f) => {
            let mut total = ReadReport { path: f.dir.clone(), ..Default::default() };
            for w in &f.warnings {
                total.warnings.push(w.clone());
            }
            total.missing_files = f.missing.len() as u64;
            let per_message =
                f.metadata.as_ref().is_some_and(|m| m.compression_mode.eq_ignore_ascii_case("MESSAGE"));
            let mut buf = Vec::new();
            let mut undecompressed = 0u64;
            for (index, p) in f.files.iter().enumerate() {
                on_event(Event::File { index, path: p });
                let mut pass = |ev: Event<'_>| match ev {
                    Event::Message { channel, log_time, publish_time, data } if per_message => {
                        match decompress_message(data, &mut buf) {
                            Ok(()) => {
                                on_event(Event::Message { channel, log_time, publish_time, data: &buf })
                            }
                            Err(()) => undecompressed += 1,
                        }
                    }
                    ev => on_event(ev),
                };
                let r = if p.to_string_lossy().ends_with(".zstd") {
                    let file = std::fs::File::open(p).map_err(|e| Error::io(p, e))?;
                    let dec = zstd::Decoder::new(file).map_err(|e| Error::io(p, e))?;
                    reader::read_stream(dec, p, opts, &mut pass)?
                } else {
                    reader::read(p, opts, &mut pass)?
                };
                total.absorb(r, index == 0);
            }
            if undecompressed > 0 {
                total.messages_lost += undecompressed;
                total.warnings.push(format!(
                    "{undecompressed} messages of a per-message compressed bag did not decompress (or exceed {} MiB)",
                    MAX_MESSAGE >> 20
                ));
            }
            Ok(total)
        }
    }
}

/// One file of a bag folder, for its `metadata.yaml`.
#[derive(Clone, Debug, PartialEq)]
pub struct FileInfo {
    /// Its name in the folder.
    pub path: String,
    /// Its first message's time \[ns since the epoch\].
    pub start_ns: i64,
    /// From its first message to its last \[ns\].
    pub duration_ns: i64,
    /// Its messages.
    pub messages: u64,
}

/// One topic of a bag folder, for its `metadata.yaml`.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicInfo {
    /// Its name.
    pub name: String,
    /// Its type, `pkg/msg/Type`.
    pub type_name: String,
    /// Its messages.
    pub messages: u64,
}

/// A YAML single-quoted scalar.
fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', "''"))
}

/// The `metadata.yaml` of a bag folder in MCAP storage, as rosbag2 writes it (version 8: with
/// `custom_data` and `ros_distro`, no type hashes).
pub fn metadata_yaml(
    files: &[FileInfo],
    topics: &[TopicInfo],
    custom_data: &BTreeMap<String, String>,
) -> String {
    let start = files.iter().map(|f| f.start_ns).min().unwrap_or(0);
    let end = files.iter().map(|f| f.start_ns + f.duration_ns).max().unwrap_or(0);
    let count: u64 = files.iter().map(|f| f.messages).sum();
    let mut y = String::from("rosbag2_bagfile_information:\n  version: 8\n  storage_identifier: mcap\n");
    y.push_str(&format!("  duration:\n    nanoseconds: {}\n", end - start));
    y.push_str(&format!("  starting_time:\n    nanoseconds_since_epoch: {start}\n"));
    y.push_str(&format!("  message_count: {count}\n  topics_with_message_count:\n"));
    for t in topics {
        y.push_str(&format!(
            "    - topic_metadata:\n        name: {}\n        type: {}\n        serialization_format: cdr\n        offered_qos_profiles: ''\n      message_count: {}\n",
            quoted(&t.name),
            quoted(&t.type_name),
            t.messages
        ));
    }
    y.push_str("  compression_format: ''\n  compression_mode: ''\n  relative_file_paths:\n");
    for f in files {
        y.push_str(&format!("    - {}\n", quoted(&f.path)));
    }
    y.push_str("  files:\n");
    for f in files {
        y.push_str(&format!(
            "    - path: {}\n      starting_time:\n        nanoseconds_since_epoch: {}\n      duration:\n        nanoseconds: {}\n      message_count: {}\n",
            quoted(&f.path),
            f.start_ns,
            f.duration_ns,
            f.messages
        ));
    }
    if custom_data.is_empty() {
        y.push_str("  custom_data: ~\n");
    } else {
        y.push_str("  custom_data:\n");
        for (k, v) in custom_data {
            y.push_str(&format!("    {}: {}\n", quoted(k), quoted(v)));
        }
    }
    y.push_str("  ros_distro: haptimap\n");
    y
}

/// Decompresses one zstd-compressed message into `out`, at most [`MAX_MESSAGE`] bytes.
fn decompress_message(data: &[u8], out: &mut Vec<u8>) -> std::result::Result<(), ()> {
    out.clear();
    let dec = zstd::stream::read::Decoder::new(data).map_err(|_| ())?;
    let mut limited = dec.take(MAX_MESSAGE as u64 + 1);
    limited.read_to_end(out).map_err(|_| ())?;
    if out.len() > MAX_MESSAGE {
        return Err(());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROSBAG2: &str = "rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 10280000000
  starting_time:
    nanoseconds_since_epoch: 1410652800000000000
  message_count: 5142
  topics_with_message_count:
    - topic_metadata:
        name: /ft_sensor/wrench
        type: geometry_msgs/msg/WrenchStamped
        serialization_format: cdr
        offered_qos_profiles: \"- history: 3\\n  depth: 0\\n\"
        type_description_hash: RIHS01_8dc3
      message_count: 2571
  compression_format: \"\"
  compression_mode: \"\"
  relative_file_paths:
    - run_0.mcap
    - run_1.mcap
  files:
    - path: run_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1410652800000000000
      duration:
        nanoseconds: 5000000000
      message_count: 2500
    - path: run_1.mcap
      starting_time:
        nanoseconds_since_epoch: 1410652805000000000
      duration:
        nanoseconds: 5280000000
      message_count: 2642
  custom_data:
    haptimap.tool: '{\"shape\":\"roller\"}'
  ros_distro: jazzy
";

    #[test]
    fn a_rosbag2_metadata_file_parses() {
        let m = Metadata::parse(ROSBAG2).unwrap();
        assert_eq!(m.version, Some(9));
        assert_eq!(m.storage.as_deref(), Some("mcap"));
        assert_eq!(m.files, ["run_0.mcap", "run_1.mcap"]);
        assert_eq!(m.message_count, Some(5142));
        assert_eq!(m.topics, [("/ft_sensor/wrench".into(), "geometry_msgs/msg/WrenchStamped".into(), 2571)]);
        assert_eq!(m.custom_data["haptimap.tool"], "{\"shape\":\"roller\"}");
        assert_eq!(m.ros_distro.as_deref(), Some("jazzy"));
    }

    #[test]
    fn what_is_written_reads_back() {
        let files = vec![
            FileInfo { path: "run_0.mcap".into(), start_ns: 10, duration_ns: 5, messages: 3 },
            FileInfo { path: "it's_1.mcap".into(), start_ns: 16, duration_ns: 4, messages: 2 },
        ];
        let topics =
            vec![TopicInfo { name: "/tf".into(), type_name: "tf2_msgs/msg/TFMessage".into(), messages: 5 }];
        let custom =
            BTreeMap::from([("haptimap.tool".to_string(), "{\"radius\": 0.02, 'x': 1}".to_string())]);
        let m = Metadata::parse(&metadata_yaml(&files, &topics, &custom)).unwrap();
        assert_eq!(m.files, ["run_0.mcap", "it's_1.mcap"]);
        assert_eq!(m.message_count, Some(5));
        assert_eq!(m.topics, [("/tf".into(), "tf2_msgs/msg/TFMessage".into(), 5)]);
        assert_eq!(m.custom_data, custom);
        assert_eq!(m.storage.as_deref(), Some("mcap"));
    }

    #[test]
    fn hostile_metadata_is_refused() {
        let bomb = "a: &a [x, x, x]\nb: &b [*a, *a, *a]\nc: [*b, *b, *b]\n";
        assert!(parse_yaml(bomb).unwrap_err().contains("aliases"));
        let deep = format!("{}{}", "[".repeat(100), "]".repeat(100));
        assert!(parse_yaml(&deep).unwrap_err().contains("deeper"));
        let wide = format!("[{}]", vec!["1"; MAX_NODES + 1].join(","));
        assert!(parse_yaml(&wide).unwrap_err().contains("nodes"));
        for path in ["../etc/passwd", "/etc/passwd", "a/../../b", ""] {
            let text = format!("rosbag2_bagfile_information:\n  relative_file_paths:\n    - \"{path}\"\n");
            assert!(Metadata::parse(&text).unwrap_err().contains("not a path inside"), "{path}");
        }
        assert!(Metadata::parse("x: 1").unwrap_err().contains("not a rosbag2 metadata file"));
        assert!(parse_yaml("a: [1, 2").is_err());
    }

    #[test]
    fn formats_are_told_apart() {
        assert_eq!(sniff(b"\x89MCAP0\r\n..."), Kind::Mcap);
        assert_eq!(sniff(b"SQLite format 3\0xyz"), Kind::Sqlite);
        assert_eq!(sniff(b"#ROSBAG V2.0\n"), Kind::Ros1);
        assert_eq!(sniff(&[0x28, 0xB5, 0x2F, 0xFD, 0]), Kind::Zstd);
        assert_eq!(sniff(b"hello"), Kind::Unknown);
        let hint = conversion_hint(Kind::Sqlite, Path::new("bag")).unwrap();
        assert!(hint.contains("ros2 bag convert") && hint.contains("rosbags-convert"), "{hint}");
        let hint = conversion_hint(Kind::Ros1, Path::new("x.bag")).unwrap();
        assert!(hint.contains("rosbags-convert --src x.bag"), "{hint}");
    }

    #[test]
    fn split_files_sort_by_their_index() {
        let mut v: Vec<(String, u64)> =
            ["b_10.mcap", "b_2.mcap", "b_0.mcap", "b_1.mcap.zstd"].iter().map(|n| split_index(n)).collect();
        v.sort();
        assert_eq!(v.iter().map(|x| x.1).collect::<Vec<_>>(), [0, 1, 2, 10]);
    }
}
