//! The byte sources the reader frames records on: a file (seekable, its size known), a pipe or
//! a stream (neither), bytes in memory — and reading a bounded number of bytes from any of them.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};

/// A byte source: a file (seekable) or a stream.
pub(super) trait Input: Read {
    /// Moves to `pos`; false when the input cannot seek.
    fn seek_to(&mut self, pos: u64) -> std::io::Result<bool>;

    /// Skips `n` bytes (by seeking where the input can); returns how many were there.
    fn skip(&mut self, n: u64) -> std::io::Result<u64> {
        std::io::copy(&mut self.take(n), &mut std::io::sink())
    }
}

/// A file, or a pipe that cannot seek.
pub(super) struct FileInput {
    /// The file, buffered.
    pub(super) r: BufReader<File>,
    /// Whether it is a regular file (a pipe or a FIFO is not).
    pub(super) seekable: bool,
}

impl Read for FileInput {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.r.read(buf)
    }
}

impl Input for FileInput {
    fn seek_to(&mut self, pos: u64) -> std::io::Result<bool> {
        if !self.seekable {
            return Ok(false);
        }
        self.r.seek(SeekFrom::Start(pos)).map(|_| true)
    }

    fn skip(&mut self, n: u64) -> std::io::Result<u64> {
        // The caller checked that the bytes are there (the file's size is known when it seeks).
        match (self.seekable, i64::try_from(n)) {
            (true, Ok(k)) => self.r.seek_relative(k).map(|_| n),
            _ => std::io::copy(&mut (&mut self.r).take(n), &mut std::io::sink()),
        }
    }
}

impl Input for std::io::Cursor<&[u8]> {
    fn seek_to(&mut self, pos: u64) -> std::io::Result<bool> {
        self.set_position(pos);
        Ok(true)
    }
}

/// A byte stream that cannot seek (a decompressor, a socket).
pub(super) struct StreamInput<R: Read>(pub(super) R);

impl<R: Read> Read for StreamInput<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.0.read(buf)
    }
}

impl<R: Read> Input for StreamInput<R> {
    fn seek_to(&mut self, _pos: u64) -> std::io::Result<bool> {
        Ok(false)
    }
}

/// Reads up to `n` bytes (fewer at the end of the input).
pub(super) fn read_up_to(input: &mut impl Read, n: u64, buf: &mut Vec<u8>) -> std::io::Result<()> {
    buf.clear();
    input.take(n).read_to_end(buf)?;
    Ok(())
}
