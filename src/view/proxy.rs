//! The view's front door: a TCP listener on the address the user gave, in front of the SDK's
//! server on a private loopback port. It passes every connection through byte for byte, with
//! one change in the WebSocket handshake: the protocol's published name,
//! `foxglove.websocket.v1`, which the SDK no longer accepts (it negotiates `foxglove.sdk.v1`,
//! the same protocol under its new name), is offered to the SDK under the new name and answered
//! under the old one. Clients of either name connect.
//!
//! A stalled client blocks only its own pipe: the SDK's queue for it fills and drops its oldest
//! messages; nothing waits on it anywhere else.

use std::io::{Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The protocol's published subprotocol name.
pub const LEGACY: &str = "foxglove.websocket.v1";
/// The name the SDK negotiates.
pub const CURRENT: &str = "foxglove.sdk.v1";
/// The longest handshake head read \[bytes\].
const MAX_HEAD: usize = 16 * 1024;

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

/// One connection: the handshake, then both directions piped until either closes.
fn serve(mut client: TcpStream, inner: std::net::SocketAddr) {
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
    let answer = if legacy { rename_answer(&answer) } else { answer };
    if client.write_all(answer.as_bytes()).is_err() {
        return;
    }
    let (Ok(mut c2), Ok(mut s2)) = (client.try_clone(), server.try_clone()) else { return };
    let up = std::thread::spawn(move || {
        let _ = std::io::copy(&mut c2, &mut s2);
        let _ = s2.shutdown(Shutdown::Both);
    });
    let _ = std::io::copy(&mut server, &mut client);
    let _ = client.shutdown(Shutdown::Both);
    let _ = up.join();
}

/// The front door: accepts on `listener` and passes each connection to `inner`, until `stop`.
pub fn run(listener: TcpListener, inner: std::net::SocketAddr, stop: Arc<AtomicBool>) {
    for conn in listener.incoming() {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        if let Ok(c) = conn {
            std::thread::spawn(move || serve(c, inner));
        }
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
}
