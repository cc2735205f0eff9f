//! The live view: a Foxglove WebSocket server (the Foxglove SDK's, protocol
//! `foxglove.websocket.v1`) that serves a run's log channels as they are written — the same
//! topics, JSON encodings, JSON Schemas and message bytes as the MCAP log, through the log's
//! [`Tap`].
//!
//! **The run never waits for a viewer.** Each client has a bounded queue
//! ([`BACKLOG`] messages); when a slow or stalled client's queue is full, its oldest messages
//! are dropped. A client that disconnects or sends garbage is the server's business, on its own
//! threads; the run only hands messages over.
//!
//! Clients connect through a front door ([`proxy`]) that also takes the protocol's published
//! subprotocol name, `foxglove.websocket.v1`, beside the SDK's `foxglove.sdk.v1`.
//!
//! **A client that connects late** gets, on subscribing, the last message of each latched topic
//! (the whole picture `/map/full`, the scan's cloud and edges): the scene and the map so far.

pub mod proxy;

use crate::error::{Error, Result};
use crate::log::mcap_json::Tap;
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{
    ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer, WebSocketServerHandle,
};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Messages each client's queue holds before its oldest are dropped.
pub const BACKLOG: usize = 1024;

/// The topics whose last message a late client gets at once.
pub const LATCHED: &[&str] = &["/map/full", "/scan/cloud", "/scan/edges", "/scan/surface"];

/// What the tap and the server's listener share.
#[derive(Default)]
struct Shared {
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, Arc<RawChannel>>,
    /// The last message of each latched channel, by the SDK's channel id: (bytes, log time).
    latched: HashMap<u64, (Arc<RawChannel>, Vec<u8>, u64)>,
    /// Messages handed to the server.
    pub sent: u64,
}

/// The live view's server.
pub struct View {
    server: Option<WebSocketServerHandle>,
    context: Arc<Context>,
    shared: Arc<Mutex<Shared>>,
    addr: String,
    /// Tells the front door to stop accepting.
    stop: Arc<std::sync::atomic::AtomicBool>,
}

/// The tap that feeds a [`View`]: give it to the log writer.
struct ViewTap {
    context: Arc<Context>,
    shared: Arc<Mutex<Shared>>,
}

/// Hands a late subscriber the latched message of its channel.
struct Latch {
    shared: Arc<Mutex<Shared>>,
}

impl ServerListener for Latch {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        let held = {
            let s = self.shared.lock().expect("the view's lock is never poisoned");
            s.latched.get(&u64::from(channel.id())).cloned()
        };
        if let (Some((ch, bytes, t)), Some(sink)) = (held, client.sink_id()) {
            ch.log_with_meta_to_sink(&bytes, PartialMetadata { log_time: Some(t) }, Some(sink));
        }
    }
}

/// `HOST:PORT`, as `--view` takes it.
///
/// # Errors
/// A sentence for an address that is not one.
pub fn parse_addr(s: &str) -> std::result::Result<(String, u16), String> {
    let (host, port) =
        s.rsplit_once(':').ok_or_else(|| format!("`{s}` is not HOST:PORT (e.g. 127.0.0.1:8765)"))?;
    let port: u16 = port.parse().map_err(|_| format!("`{s}`: `{port}` is not a port (0 to 65535)"))?;
    if host.is_empty() {
        return Err(format!("`{s}`: no host"));
    }
    Ok((host.trim_start_matches('[').trim_end_matches(']').to_string(), port))
}

impl View {
    /// Starts the server on `addr` (`HOST:PORT`; port 0 picks a free one).
    ///
    /// # Errors
    /// [`Error::Live`] naming the address when it cannot listen there (a busy port).
    pub fn start(addr: &str, name: &str) -> Result<Self> {
        let (host, port) = parse_addr(addr).map_err(Error::Live)?;
        let front = std::net::TcpListener::bind((host.as_str(), port)).map_err(|e| {
            Error::Live(format!(
                "--view {addr}: cannot listen there: {e} (is another view or a Foxglove bridge running? give another port)"
            ))
        })?;
        let context = Context::new();
        let shared = Arc::new(Mutex::new(Shared::default()));
        // The SDK's server on a private port; the front door passes clients to it.
        let server = WebSocketServer::new()
            .name(name)
            .bind("127.0.0.1", 0)
            .context(&context)
            .message_backlog_size(BACKLOG)
            .listener(Arc::new(Latch { shared: Arc::clone(&shared) }))
            .start_blocking()
            .map_err(|e| Error::Live(format!("--view {addr}: cannot start the server: {e}")))?;
        let inner = std::net::SocketAddr::from(([127, 0, 0, 1], server.port()));
        let at = front.local_addr().map_err(|e| Error::Live(format!("--view {addr}: {e}")))?;
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let door = Arc::clone(&stop);
        std::thread::spawn(move || proxy::run(front, inner, door));
        Ok(View { server: Some(server), context, shared, addr: at.to_string(), stop })
    }

    /// Where it listens, `HOST:PORT`.
    pub fn addr(&self) -> &str {
        &self.addr
    }

    /// The tap to give the log writer.
    pub fn tap(&self) -> Box<dyn Tap> {
        Box::new(ViewTap { context: Arc::clone(&self.context), shared: Arc::clone(&self.shared) })
    }

    /// Messages handed to the server so far.
    pub fn sent(&self) -> u64 {
        self.shared.lock().expect("the view's lock is never poisoned").sent
    }

    /// How many clients are connected.
    pub fn clients(&self) -> usize {
        self.server.as_ref().map_or(0, |s| s.client_count())
    }

    /// Stops the server (its clients are disconnected).
    pub fn stop(mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        // Wake the front door's accept so that it sees the flag.
        let _ = std::net::TcpStream::connect(&self.addr);
        if let Some(s) = self.server.take() {
            s.stop().wait_blocking();
        }
    }
}

impl Tap for ViewTap {
    fn schema(&mut self, id: u16, name: &str, text: &str) {
        let mut s = self.shared.lock().expect("the view's lock is never poisoned");
        s.schemas.insert(id, (name.to_string(), text.to_string()));
    }

    fn channel(&mut self, id: u16, schema: u16, topic: &str) {
        let mut s = self.shared.lock().expect("the view's lock is never poisoned");
        let schema =
            s.schemas.get(&schema).map(|(n, t)| Schema::new(n.clone(), "jsonschema", t.clone().into_bytes()));
        let built = ChannelBuilder::new(topic)
            .context(&self.context)
            .message_encoding("json")
            .schema(schema)
            .build_raw();
        if let Ok(ch) = built {
            s.channels.insert(id, ch);
        }
    }

    fn message(&mut self, channel: u16, log_time_ns: u64, json: &[u8]) {
        let mut s = self.shared.lock().expect("the view's lock is never poisoned");
        let Some(ch) = s.channels.get(&channel).cloned() else { return };
        ch.log_with_meta(json, PartialMetadata { log_time: Some(log_time_ns) });
        s.sent += 1;
        if LATCHED.contains(&ch.topic()) {
            let key = u64::from(ch.id());
            s.latched.insert(key, (ch, json.to_vec(), log_time_ns));
        }
    }
}
