//! The view's front door: a TCP listener on the address the user gave, in front of the SDK's
//! server on a private loopback port. It passes the client's bytes to the server as they are,
//! with one change in the WebSocket handshake: the protocol's published name,
//! `foxglove.websocket.v1`, which the SDK no longer accepts (it negotiates `foxglove.sdk.v1`,
//! the same protocol under its new name), is offered to the SDK under the new name and answered
//! under the old one. Clients of either name connect.
//!
//! From the server to the client it passes whole WebSocket frames through an [`Outbox`] of its
//! own, read from the server as fast as they come: a stalled client fills only its outbox, whose
//! oldest message data is dropped (and counted) when it holds [`BACKLOG`] frames or
//! [`MAX_BYTES`]; nothing waits on the client anywhere else.

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};

/// The protocol's published subprotocol name.
pub const LEGACY: &str = "foxglove.websocket.v1";
/// The name the SDK negotiates.
pub const CURRENT: &str = "foxglove.sdk.v1";
/// The longest handshake head read \[bytes\].
const MAX_HEAD: usize = 16 * 1024;
/// Frames a client's outbox holds before its oldest message data is dropped.
pub const BACKLOG: usize = 1024;
/// Bytes a client's outbox holds before its oldest message data is dropped.
pub const MAX_BYTES: usize = 64 * 1024 * 1024;

/// Reads an HTTP head (up to and with the blank line) from `s`; `None` when the peer closes or
/// sends more than [`MAX_HEAD`] without one.
fn read_head(s: &mut TcpStream) -> Option<Vec<u8>> {
    let mut head = Vec::with_capacity(1024);
    let mut byte = [0u8; 1];
    while head.len() < MAX_HEAD {
        if s.read(&mut byte).ok()? == 0 {
            return None;
        }
        head.push(byte[0]);
        if head.ends_with(b"\r\n\r\n") {
            return Some(head);
        }
    }
    None
}

/// The request head with a legacy-only subprotocol offer renamed; whether it was.
pub fn rename_offer(head: &str) -> (String, bool) {
    let mut legacy = false;
    let lines: Vec<String> = head
        .split("\r\n")
        .map(|l| match l.split_once(':') {
            Some((k, v)) if k.trim().eq_ignore_ascii_case("sec-websocket-protocol") => {
                let offered: Vec<&str> = v.split(',').map(str::trim).collect();
                if offered.contains(&LEGACY) && !offered.iter().any(|o| o.starts_with("foxglove.sdk.")) {
                    legacy = true;
                    format!("{k}: {CURRENT}")
                } else {
                    l.to_string()
                }
            }
            _ => l.to_string(),
        })
        .collect();
    (lines.join("\r\n"), legacy)
}

/// The response head with the SDK's subprotocol answered under the legacy name.
pub fn rename_answer(head: &str) -> String {
    head.split("\r\n")
        .map(|l| match l.split_once(':') {
            Some((k, v))
                if k.trim().eq_ignore_ascii_case("sec-websocket-protocol") && v.trim() == CURRENT =>
            {
                format!("{k}: {LEGACY}")
            }
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\r\n")
}

/// One connection (on a thread of its own, at the view's lower priority): the handshake, then the client's bytes piped to the server as they are, and
/// the server's frames to the client through an [`Outbox`] (bounded; oldest message data dropped
/// and counted).
fn serve(mut client: TcpStream, inner: std::net::SocketAddr, stats: Arc<Stats>) {
    super::lower_priority();
    let Some(head) = read_head(&mut client) else { return };
    let (head, legacy) = rename_offer(&String::from_utf8_lossy(&head));
    let Ok(mut server) = TcpStream::connect(inner) else { return };
    let _ = server.set_nodelay(true);
    let _ = client.set_nodelay(true);
    if server.write_all(head.as_bytes()).is_err() {
        return;
    }
    let Some(answer) = read_head(&mut server) else { return };
    let answer = String::from_utf8_lossy(&answer).into_owned();
    let upgraded = answer.starts_with("HTTP/1.1 101");
    let answer = if legacy { rename_answer(&answer) } else { answer };
    if client.write_all(answer.as_bytes()).is_err() {
        return;
    }
    let (Ok(c2), Ok(s2)) = (client.try_clone(), server.try_clone()) else { return };
    let up = std::thread::spawn(move || {
        super::lower_priority();
        pump_up(c2, s2);
    });
    if upgraded {
        stats.connected.fetch_add(1, Ordering::Relaxed);
        let outbox = Arc::new(Outbox::new(BACKLOG, MAX_BYTES));
        let (o2, Ok(c3)) = (Arc::clone(&outbox), client.try_clone()) else { return };
        stats.open.fetch_add(1, Ordering::Relaxed);
        let counts = Arc::clone(&stats);
        let down = std::thread::spawn(move || {
            super::lower_priority();
            pump_down(&o2, c3);
            counts.open.fetch_sub(1, Ordering::Relaxed);
        });
        read_frames(&mut server, &outbox, &stats);
        // The server closed (or the client went): what is queued still goes to the client.
        outbox.finish();
        let _ = down.join();
    } else {
        let _ = std::io::copy(&mut server, &mut client);
        let _ = client.shutdown(Shutdown::Write);
    }
    let _ = server.shutdown(Shutdown::Both);
    // The client's socket is closed only once the client has closed its side (or gone quiet
    // for LINGER): closed with bytes from the client unread, it would be reset, and a reset
    // discards what the client has received but not yet read — the run's last messages.
    let _ = up.join();
}

/// How long a closing connection waits for the client to close its side.
const LINGER: std::time::Duration = std::time::Duration::from_secs(30);

/// Client to server, byte for byte, until the client closes its side. Once the server has gone,
/// the client's bytes are read and dropped (so that its socket closes cleanly).
fn pump_up(mut client: TcpStream, mut server: TcpStream) {
    let mut buf = vec![0u8; 16 * 1024];
    let mut server_gone = false;
    loop {
        match client.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => {
                if !server_gone && server.write_all(&buf[..n]).is_err() {
                    server_gone = true;
                    let _ = client.set_read_timeout(Some(LINGER));
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(_) => break,
        }
    }
    let _ = server.shutdown(Shutdown::Both);
}

/// The outbox to the client, until it is finished and empty or the client cannot be written;
/// then the client's side of the connection is half-closed (its unread bytes stay readable).
fn pump_down(outbox: &Outbox, mut client: TcpStream) {
    while let Some(frame) = outbox.pop() {
        if client.write_all(&frame.bytes).is_err() {
            break;
        }
    }
    outbox.close();
    let _ = client.shutdown(Shutdown::Write);
    let _ = client.set_read_timeout(Some(LINGER));
}

/// The server's frames into the outbox, counting what it drops, until the server closes (or the
/// outbox refuses: the client is gone, or reads nothing at all).
fn read_frames(server: &mut TcpStream, outbox: &Outbox, stats: &Stats) {
    let mut frames = Frames::default();
    let mut buf = vec![0u8; 64 * 1024];
    let mut slow = false;
    while let Ok(n) = server.read(&mut buf) {
        if n == 0 {
            return;
        }
        frames.push(&buf[..n]);
        while let Some(f) = frames.next_frame() {
            if f.droppable {
                stats.received.fetch_add(1, Ordering::Relaxed);
            }
            let Some(dropped) = outbox.push(f) else { return };
            stats.dropped.fetch_add(dropped, Ordering::Relaxed);
            if dropped > 0 && !slow {
                slow = true;
                stats.slow_clients.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

/// What the front door counts over its connections.
#[derive(Debug, Default)]
pub struct Stats {
    /// WebSocket connections made.
    pub connected: AtomicU64,
    /// Messages (data frames) the server sent towards the clients, summed over clients.
    pub received: AtomicU64,
    /// Messages dropped (oldest first) because a client read too slowly.
    pub dropped: AtomicU64,
    /// Connections that had messages dropped.
    pub slow_clients: AtomicU64,
    /// Connections whose outbox is still being sent.
    pub open: AtomicU64,
}

/// The front door: accepts on `listener` and passes each connection to `inner`, until `stop`.
pub fn run(listener: TcpListener, inner: std::net::SocketAddr, stop: Arc<AtomicBool>, stats: Arc<Stats>) {
    for conn in listener.incoming() {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        if let Ok(c) = conn {
            let stats = Arc::clone(&stats);
            std::thread::spawn(move || serve(c, inner, stats));
        }
    }
}

/// One WebSocket frame from the server, whole.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Its bytes, header and payload.
    pub bytes: Vec<u8>,
    /// Whether it may be dropped: a whole binary frame of message data (the protocol's binary
    /// opcode 1). Text frames (serverInfo, advertisements, status), control frames and the
    /// parts of fragmented messages are never dropped.
    pub droppable: bool,
}

/// Splits the server's byte stream into whole frames (RFC 6455 §5.2).
#[derive(Debug, Default)]
pub struct Frames {
    buf: Vec<u8>,
    /// Where the next frame starts in `buf` (the bytes before it are taken).
    at: usize,
}

impl Frames {
    /// Appends bytes read from the server (the frames taken are let go first: one move per
    /// read, not one per frame).
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.drain(..self.at);
        self.at = 0;
        self.buf.extend_from_slice(bytes);
    }

    /// The next whole frame, if all of it has arrived.
    pub fn next_frame(&mut self) -> Option<Frame> {
        let b = &self.buf[self.at..];
        if b.len() < 2 {
            return None;
        }
        let (mut head, len7) = (2usize, u64::from(b[1] & 0x7f));
        let len = match len7 {
            126 => {
                head += 2;
                u64::from(u16::from_be_bytes([*b.get(2)?, *b.get(3)?]))
            }
            127 => {
                head += 8;
                u64::from_be_bytes(b.get(2..10)?.try_into().ok()?)
            }
            n => n,
        };
        if b[1] & 0x80 != 0 {
            head += 4; // a mask key (servers send none, but a frame with one is still one frame)
        }
        let total = head.checked_add(usize::try_from(len).ok()?)?;
        if b.len() < total {
            return None;
        }
        let fin = b[0] & 0x80 != 0;
        let opcode = b[0] & 0x0f;
        let droppable = fin && opcode == 2 && b[1] & 0x80 == 0 && len > 0 && b[head] == 1;
        let bytes = b[..total].to_vec();
        self.at += total;
        Some(Frame { bytes, droppable })
    }
}

/// Frames waiting for a client, at most `max_frames` of them and `max_bytes` in all: when full,
/// the oldest droppable frame goes (and is counted) to make room.
#[derive(Debug)]
pub struct Outbox {
    state: Mutex<Queue>,
    ready: Condvar,
    max_frames: usize,
    max_bytes: usize,
}

#[derive(Debug, Default)]
struct Queue {
    frames: VecDeque<Frame>,
    bytes: usize,
    dropped: u64,
    closed: bool,
    finished: bool,
}

impl Outbox {
    /// An empty outbox of the given bounds.
    pub fn new(max_frames: usize, max_bytes: usize) -> Self {
        Outbox { state: Mutex::new(Queue::default()), ready: Condvar::new(), max_frames, max_bytes }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Queue> {
        self.state.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Queues `f`, dropping the oldest droppable frames while the bounds are passed; how many it
    /// dropped. `None` when the outbox is closed, or when only frames that may not be dropped
    /// fill it (the client reads nothing at all: the connection is to be closed).
    pub fn push(&self, f: Frame) -> Option<u64> {
        let mut q = self.lock();
        if q.closed || q.finished {
            return None;
        }
        q.bytes += f.bytes.len();
        q.frames.push_back(f);
        let mut dropped = 0;
        while q.frames.len() > self.max_frames || (q.bytes > self.max_bytes && q.frames.len() > 1) {
            // Never the newest: it is what the client should see next when it reads again.
            let Some(i) = q.frames.iter().take(q.frames.len() - 1).position(|f| f.droppable) else {
                q.closed = true;
                self.ready.notify_all();
                return None;
            };
            let gone = q.frames.remove(i).expect("the index is in the queue");
            q.bytes -= gone.bytes.len();
            dropped += 1;
        }
        q.dropped += dropped;
        self.ready.notify_one();
        Some(dropped)
    }

    /// The oldest frame, waiting for one; `None` once closed, or finished and empty.
    pub fn pop(&self) -> Option<Frame> {
        let mut q = self.lock();
        loop {
            if q.closed {
                return None;
            }
            if let Some(f) = q.frames.pop_front() {
                q.bytes -= f.bytes.len();
                return Some(f);
            }
            if q.finished {
                return None;
            }
            q = self.ready.wait(q).unwrap_or_else(std::sync::PoisonError::into_inner);
        }
    }

    /// Finishes it: pushes fail; pops give what is queued, then end.
    pub fn finish(&self) {
        self.lock().finished = true;
        self.ready.notify_all();
    }

    /// Closes it: pushes fail and pops end at once (the client is gone).
    pub fn close(&self) {
        self.lock().closed = true;
        self.ready.notify_all();
    }

    /// Frames dropped so far.
    pub fn dropped(&self) -> u64 {
        self.lock().dropped
    }

    /// Frames and bytes waiting.
    pub fn waiting(&self) -> (usize, usize) {
        let q = self.lock();
        (q.frames.len(), q.bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_legacy_offer_is_renamed_both_ways_and_a_current_one_is_left_alone() {
        let req = "GET / HTTP/1.1\r\nHost: x\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
        let (r, legacy) = rename_offer(req);
        assert!(legacy);
        assert!(r.contains("Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n"), "{r}");
        let both = "GET / HTTP/1.1\r\nsec-websocket-protocol: foxglove.websocket.v1, foxglove.sdk.v1\r\n\r\n";
        assert_eq!(rename_offer(both), (both.to_string(), false));
        let ans = "HTTP/1.1 101 Switching Protocols\r\nSec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n";
        assert!(rename_answer(ans).contains("Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n"));
    }

    /// A server frame (unmasked) of `opcode` and `payload`, as RFC 6455 §5.2 lays it out.
    fn frame(opcode: u8, payload: &[u8]) -> Vec<u8> {
        let mut f = vec![0x80 | opcode];
        match payload.len() {
            n @ 0..=125 => f.push(n as u8),
            n @ 126..=65535 => {
                f.push(126);
                f.extend_from_slice(&(n as u16).to_be_bytes());
            }
            n => {
                f.push(127);
                f.extend_from_slice(&(n as u64).to_be_bytes());
            }
        }
        f.extend_from_slice(payload);
        f
    }

    fn data(len: usize, tag: u8) -> Vec<u8> {
        let mut p = vec![1u8; len.max(2)];
        p[1] = tag;
        frame(2, &p)
    }

    #[test]
    fn frames_of_every_length_encoding_come_out_whole_however_the_bytes_are_cut() {
        let stream: Vec<Vec<u8>> = vec![
            frame(1, br#"{"op":"serverInfo"}"#),
            data(125, 1),
            data(126, 2),
            data(65535, 3),
            data(65536, 4),
            frame(9, b""),
            frame(2, &[2, 0, 0]), // binary, but a time message: not message data
        ];
        let all: Vec<u8> = stream.concat();
        for cut in [1usize, 2, 3, 7, 125, 4096, all.len()] {
            let mut fr = Frames::default();
            let mut out = Vec::new();
            for piece in all.chunks(cut) {
                fr.push(piece);
                while let Some(f) = fr.next_frame() {
                    out.push(f);
                }
            }
            let bytes: Vec<Vec<u8>> = out.iter().map(|f| f.bytes.clone()).collect();
            assert_eq!(bytes, stream, "cut every {cut} bytes");
            let droppable: Vec<bool> = out.iter().map(|f| f.droppable).collect();
            assert_eq!(droppable, [false, true, true, true, true, false, false]);
        }
    }

    #[test]
    fn a_fragment_is_never_droppable() {
        let mut f = frame(2, &[1, 0, 0]);
        f[0] &= 0x7f; // FIN clear: the first part of a fragmented message
        let mut fr = Frames::default();
        fr.push(&f);
        assert!(!fr.next_frame().unwrap().droppable);
    }

    fn droppable(tag: u8) -> Frame {
        Frame { bytes: vec![tag; 10], droppable: true }
    }

    #[test]
    fn a_full_outbox_drops_its_oldest_message_data_counts_it_and_keeps_the_rest_in_order() {
        let o = Outbox::new(3, usize::MAX);
        let text = Frame { bytes: vec![0; 10], droppable: false };
        assert!(o.push(text.clone()).is_some());
        for k in 1..=4 {
            assert!(o.push(droppable(k)).is_some());
        }
        // 5 pushed into 3 places: data 1 and 2 dropped, the advertisement kept.
        assert_eq!(o.dropped(), 2);
        let order: Vec<u8> =
            std::iter::from_fn(|| (o.waiting().0 > 0).then(|| o.pop().unwrap().bytes[0])).collect();
        assert_eq!(order, [0, 3, 4]);
    }

    #[test]
    fn the_outbox_is_bounded_in_bytes_and_closes_when_only_undroppable_frames_fill_it() {
        let o = Outbox::new(usize::MAX, 35);
        for k in 1..=10 {
            assert!(o.push(droppable(k)).is_some());
            assert!(o.waiting().1 <= 35, "{:?}", o.waiting());
        }
        assert_eq!(o.dropped(), 7);
        let c = Outbox::new(2, usize::MAX);
        let text = Frame { bytes: vec![0; 4], droppable: false };
        assert!(c.push(text.clone()).is_some() && c.push(text.clone()).is_some());
        assert!(c.push(text).is_none(), "a client that reads nothing is disconnected");
        assert_eq!(c.pop(), None);
    }

    #[test]
    fn pop_waits_for_a_frame_and_ends_when_closed() {
        let o = Arc::new(Outbox::new(8, usize::MAX));
        let o2 = Arc::clone(&o);
        let t = std::thread::spawn(move || (o2.pop(), o2.pop()));
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert!(o.push(droppable(7)).is_some());
        std::thread::sleep(std::time::Duration::from_millis(20));
        o.close();
        let (a, b) = t.join().unwrap();
        assert_eq!(a.unwrap().bytes[0], 7);
        assert_eq!(b, None);
    }

    #[test]
    fn a_finished_outbox_still_gives_what_it_holds() {
        let o = Outbox::new(8, usize::MAX);
        assert!(o.push(droppable(1)).is_some() && o.push(droppable(2)).is_some());
        o.finish();
        assert!(o.push(droppable(3)).is_none());
        assert_eq!(o.pop().map(|f| f.bytes[0]), Some(1));
        assert_eq!(o.pop().map(|f| f.bytes[0]), Some(2));
        assert_eq!(o.pop(), None);
    }
}
