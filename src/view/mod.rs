//! The live view: a Foxglove WebSocket server (the Foxglove SDK's, protocol
//! `foxglove.websocket.v1`) that serves a run's log channels as they are written — the same
//! topics, JSON encodings, JSON Schemas and message bytes as the MCAP log, through the log's
//! [`Tap`].
//!
//! **The run never waits for a viewer.** Each client has a bounded queue (the front door's
//! [`proxy::Outbox`]: [`BACKLOG`] messages, [`proxy::MAX_BYTES`]); when a slow or stalled
//! client's queue is full, its oldest messages are dropped and counted ([`Counts`]). A
//! client that disconnects or sends garbage is the server's business, on its own threads; the
//! run only hands messages over.
//!
//! Clients connect through a front door ([`proxy`]) that also takes the protocol's published
//! subprotocol name, `foxglove.websocket.v1`, beside the SDK's `foxglove.sdk.v1`.
//!
//! **A client that connects late** gets, on subscribing, the last message of each topic of
//! [`KEEP_LAST`] (the whole picture `/map/full`, the scan's cloud) and every message so far of
//! each of [`KEEP_ALL`] (the scan's scene: its objects, each sweep's track, the edges): the scene
//! and the map so far.

pub mod pace;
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
pub const BACKLOG: usize = proxy::BACKLOG;

/// The topics whose last message a late client gets at once.
pub const KEEP_LAST: &[&str] = &["/map/full", "/scan/cloud"];

/// The topics whose every message a late client gets at once, in order: scene updates of
/// entities that each stay (a few dozen in a run).
pub const KEEP_ALL: &[&str] = &["/scan/scene"];

/// How long a stopping view waits for the server when nothing more reaches the front door.
pub const DRAIN_QUIET: std::time::Duration = std::time::Duration::from_millis(500);
/// The longest a stop waits for the server to drain.
pub const DRAIN_MAX: std::time::Duration = std::time::Duration::from_secs(3);

/// A held message: its channel, bytes and log time.
type Held = (Arc<RawChannel>, Vec<u8>, u64);

/// What the tap and the server's listener share.
#[derive(Default)]
struct Shared {
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, Arc<RawChannel>>,
    /// The messages a late subscriber gets, by the SDK's channel id.
    latched: HashMap<u64, Vec<Held>>,
    /// Clients subscribed to each channel, by the SDK's channel id.
    subscribers: HashMap<u64, u64>,
    /// Messages the server was to send, summed over the clients subscribed when each was
    /// handed over (the held ones a late subscriber gets included).
    expected: u64,
    /// Messages handed to the server.
    pub sent: u64,
    /// Their bytes.
    pub sent_bytes: u64,
}

/// The live view's server.
pub struct View {
    server: Option<WebSocketServerHandle>,
    context: Arc<Context>,
    shared: Arc<Mutex<Shared>>,
    addr: String,
    /// Tells the front door to stop accepting.
    stop: Arc<std::sync::atomic::AtomicBool>,
    /// The front door's counts.
    stats: Arc<proxy::Stats>,
    /// The server's runtime.
    runtime: Option<tokio::runtime::Runtime>,
    /// Messages from the run to the feed's thread.
    feed: Arc<Feed>,
    /// The feed's thread.
    feeder: Option<std::thread::JoinHandle<()>>,
}

/// Messages the feed from the run to the server holds before its oldest are dropped.
pub const FEED_BACKLOG: usize = 4096;

/// How much nicer than the run the view's threads are (the server's and the front door's): on
/// a loaded machine the control loop gets the processor first.
pub const NICE: i32 = 10;

/// Lowers the calling thread's priority by [`NICE`] (Linux: a thread's nice value is its own).
/// Not to the idle class: on a machine loaded by other programs (Foxglove itself, say) an idle
/// thread would not run at all, and the view would show nothing.
pub fn lower_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: gettid and setpriority take and return plain integers; a failure leaves the
    // thread's priority as it was.
    unsafe {
        let tid = libc::syscall(libc::SYS_gettid) as libc::id_t;
        let _ = libc::setpriority(libc::PRIO_PROCESS, tid, NICE);
    }
}

/// The tap that feeds a [`View`]: give it to the log writer.
struct ViewTap {
    context: Arc<Context>,
    shared: Arc<Mutex<Shared>>,
    feed: Arc<Feed>,
    /// The feed's thread, to wake.
    wake: Option<std::thread::Thread>,
}

/// The run's hand-over to the view: a lock-free ring of [`FEED_BACKLOG`] messages (the oldest
/// dropped and counted when full), and the thread that empties it. The run's side takes no lock
/// and never waits: a lock held by the view's low-priority threads could otherwise hold up the
/// control loop behind them.
struct Feed {
    ring: crossbeam_queue::ArrayQueue<(u16, u64, Vec<u8>)>,
    dropped: std::sync::atomic::AtomicU64,
    finished: std::sync::atomic::AtomicBool,
}

impl Feed {
    fn new() -> Self {
        Feed {
            ring: crossbeam_queue::ArrayQueue::new(FEED_BACKLOG),
            dropped: std::sync::atomic::AtomicU64::new(0),
            finished: std::sync::atomic::AtomicBool::new(false),
        }
    }

    /// The run's side: `m` queued (the oldest dropped if full), the feed's thread woken.
    fn push(&self, m: (u16, u64, Vec<u8>), wake: Option<&std::thread::Thread>) {
        if self.ring.force_push(m).is_some() {
            self.dropped.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        if let Some(t) = wake {
            t.unpark();
        }
    }
}

/// Hands a late subscriber the latched message of its channel.
struct Latch {
    shared: Arc<Mutex<Shared>>,
}

impl ServerListener for Latch {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        // Sent holding the lock the tap logs under: a message the tap logs meanwhile comes
        // after these, never before (the client's last message of a topic is its newest).
        let mut guard = self.shared.lock().expect("the view's lock is never poisoned");
        let s = &mut *guard;
        let id = u64::from(channel.id());
        *s.subscribers.entry(id).or_default() += 1;
        if let (Some(held), Some(sink)) = (s.latched.get(&id), client.sink_id()) {
            s.expected += held.len() as u64;
            for (ch, bytes, t) in held {
                ch.log_with_meta_to_sink(bytes, PartialMetadata { log_time: Some(*t) }, Some(sink));
            }
        }
    }

    fn on_unsubscribe(&self, _client: Client, channel: ChannelView) {
        let mut s = self.shared.lock().expect("the view's lock is never poisoned");
        if let Some(n) = s.subscribers.get_mut(&u64::from(channel.id())) {
            *n = n.saturating_sub(1);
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
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("haptimap-view")
            .on_thread_start(lower_priority)
            .enable_all()
            .build()
            .map_err(|e| Error::Live(format!("--view {addr}: cannot start the server's runtime: {e}")))?;
        // The SDK's server on a private port; the front door passes clients to it.
        let server = WebSocketServer::new()
            .name(name)
            .bind("127.0.0.1", 0)
            .tokio_runtime(runtime.handle())
            .context(&context)
            .message_backlog_size(BACKLOG)
            .listener(Arc::new(Latch { shared: Arc::clone(&shared) }))
            .start_blocking()
            .map_err(|e| Error::Live(format!("--view {addr}: cannot start the server: {e}")))?;
        let inner = std::net::SocketAddr::from(([127, 0, 0, 1], server.port()));
        let at = front.local_addr().map_err(|e| Error::Live(format!("--view {addr}: {e}")))?;
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let door = Arc::clone(&stop);
        let stats = Arc::new(proxy::Stats::default());
        let counts = Arc::clone(&stats);
        std::thread::spawn(move || proxy::run(front, inner, door, counts));
        let feed = Arc::new(Feed::new());
        let (f2, s2) = (Arc::clone(&feed), Arc::clone(&shared));
        let feeder = std::thread::Builder::new()
            .name("haptimap-view-feed".into())
            .spawn(move || {
                lower_priority();
                self::feed(&f2, &s2);
            })
            .map_err(|e| Error::Live(format!("--view {addr}: cannot start the view's feed: {e}")))?;
        Ok(View {
            server: Some(server),
            context,
            shared,
            addr: at.to_string(),
            stop,
            stats,
            runtime: Some(runtime),
            feed,
            feeder: Some(feeder),
        })
    }

    /// Where it listens, `HOST:PORT`.
    pub fn addr(&self) -> &str {
        &self.addr
    }

    /// The tap to give the log writer.
    pub fn tap(&self) -> Box<dyn Tap> {
        let wake = self.feeder.as_ref().map(|f| f.thread().clone());
        Box::new(ViewTap {
            context: Arc::clone(&self.context),
            shared: Arc::clone(&self.shared),
            feed: Arc::clone(&self.feed),
            wake,
        })
    }

    /// The tap, paced: each message waits until the wall clock since now has caught up with its
    /// log time divided by `factor` (4: four times faster than real time). For a stream that
    /// runs ahead of the view — a scan's, whose sweeps are done before they are shown. Once
    /// `hurry` is set (Ctrl-C), nothing more waits.
    pub fn tap_paced(&self, factor: f64, hurry: &'static std::sync::atomic::AtomicBool) -> Box<dyn Tap> {
        Box::new(pace::Paced::new(self.tap(), factor, hurry))
    }

    /// Messages handed to the server so far.
    fn sent(&self) -> u64 {
        self.shared.lock().expect("the view's lock is never poisoned").sent
    }

    /// Bytes of the messages handed to the server so far.
    fn sent_bytes(&self) -> u64 {
        self.shared.lock().expect("the view's lock is never poisoned").sent_bytes
    }

    /// How many clients connected, over the run.
    fn clients(&self) -> u64 {
        self.stats.connected.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Messages that reached the front door from the server, summed over clients (a message
    /// the SDK's own queue dropped never does).
    fn received(&self) -> u64 {
        self.stats.received.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Messages dropped for slow clients (oldest first), and how many clients had some dropped.
    fn dropped(&self) -> (u64, u64) {
        use std::sync::atomic::Ordering::Relaxed;
        (self.stats.dropped.load(Relaxed), self.stats.slow_clients.load(Relaxed))
    }

    /// Stops the server (its clients are disconnected), once what it still holds has gone out
    /// (the SDK's server drops what it has queued when it stops): it waits until every message
    /// the server was to send has reached the front door, or none has for [`DRAIN_QUIET`], at
    /// most [`DRAIN_MAX`]. What has reached the front door then goes to each client that reads it
    /// within [`DRAIN_MAX`].
    pub fn stop(mut self) -> Counts {
        self.feed.finished.store(true, std::sync::atomic::Ordering::Release);
        if let Some(f) = self.feeder.take() {
            f.thread().unpark();
            let _ = f.join();
        }
        // What the server holds still goes to the front door: wait until everything it was to
        // send has reached it, or nothing more has for DRAIN_QUIET (the rest was dropped by
        // its queues), at most DRAIN_MAX.
        let began = std::time::Instant::now();
        let (mut seen, mut since) = (self.received(), std::time::Instant::now());
        while began.elapsed() < DRAIN_MAX && since.elapsed() < DRAIN_QUIET {
            let expected = self.shared.lock().expect("the view's lock is never poisoned").expected;
            let now = self.received();
            if now >= expected {
                break;
            }
            if now != seen {
                (seen, since) = (now, std::time::Instant::now());
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        // Wake the front door's accept so that it sees the flag.
        let _ = std::net::TcpStream::connect(&self.addr);
        if let Some(s) = self.server.take() {
            s.stop().wait_blocking();
        }
        if let Some(r) = self.runtime.take() {
            r.shutdown_background();
        }
        // Each client's outbox goes out before the process ends, for a client that reads it
        // within DRAIN_MAX; a client stalled longer loses what its outbox holds.
        let began = std::time::Instant::now();
        while self.stats.open.load(std::sync::atomic::Ordering::Relaxed) > 0 && began.elapsed() < DRAIN_MAX {
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        let (dropped, slow_clients) = self.dropped();
        let expected = self.shared.lock().expect("the view's lock is never poisoned").expected;
        let received = self.received();
        Counts {
            sent: self.sent() + self.feed.dropped.load(std::sync::atomic::Ordering::Relaxed),
            sent_bytes: self.sent_bytes(),
            clients: self.clients(),
            received,
            server_dropped: self.feed.dropped.load(std::sync::atomic::Ordering::Relaxed)
                + expected.saturating_sub(received),
            dropped,
            slow_clients,
            cut: self.stats.open.load(std::sync::atomic::Ordering::Relaxed),
        }
    }
}

/// What a view served over its run, as its stop counts it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Counts {
    /// Messages the run handed to the view.
    pub sent: u64,
    /// Bytes of those the view handed to the server.
    pub sent_bytes: u64,
    /// Clients that connected.
    pub clients: u64,
    /// Messages that reached the front door, summed over clients.
    pub received: u64,
    /// Messages dropped (oldest first) because the view fell behind the run: from the feed to
    /// the server when it held [`FEED_BACKLOG`], and in the server's own queues (those it was to
    /// send to the clients subscribed, less those that reached the front door; a client that
    /// leaves counts what was in flight to it).
    pub server_dropped: u64,
    /// Messages dropped (oldest first) from slow clients' queues.
    pub dropped: u64,
    /// Clients that had messages dropped.
    pub slow_clients: u64,
    /// Clients still not reading when the view stopped: what their queue held was not sent.
    pub cut: u64,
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
        // The run's side: a copy into the feed, no more (the feed's thread does the rest).
        self.feed.push((channel, log_time_ns, json.to_vec()), self.wake.as_ref());
    }
}

/// The feed's thread: each message handed to the server (and held for late subscribers), until
/// the feed is finished and empty.
fn feed(feed: &Feed, shared: &Mutex<Shared>) {
    loop {
        let Some((channel, t, json)) = feed.ring.pop() else {
            if feed.finished.load(std::sync::atomic::Ordering::Acquire) && feed.ring.is_empty() {
                return;
            }
            std::thread::park_timeout(std::time::Duration::from_millis(20));
            continue;
        };
        let mut s = shared.lock().expect("the view's lock is never poisoned");
        let Some(ch) = s.channels.get(&channel).cloned() else { continue };
        ch.log_with_meta(&json, PartialMetadata { log_time: Some(t) });
        s.sent += 1;
        s.sent_bytes += json.len() as u64;
        let key = u64::from(ch.id());
        s.expected += s.subscribers.get(&key).copied().unwrap_or(0);
        if KEEP_LAST.contains(&ch.topic()) {
            s.latched.insert(key, vec![(ch, json, t)]);
        } else if KEEP_ALL.contains(&ch.topic()) {
            s.latched.entry(key).or_default().push((ch, json, t));
        }
    }
}
