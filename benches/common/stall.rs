//! A client of the live view that subscribes to every channel and then reads nothing: the
//! worst a viewer can do to the run it watches. Speaks foxglove.websocket.v1 with `tungstenite`.

use std::net::TcpStream;
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

/// Connects to the view at `addr`, reads serverInfo and the advertisements (until none has come
/// for 0.3 s), subscribes to every channel, and hands back the connection, never to be read.
pub fn stalled_client(addr: &str) -> WebSocket<tungstenite::stream::MaybeTlsStream<TcpStream>> {
    let mut req = format!("ws://{addr}/").into_client_request().expect("a request");
    req.headers_mut().insert("Sec-WebSocket-Protocol", "foxglove.websocket.v1".parse().unwrap());
    let (mut ws, _) = tungstenite::connect(req).expect("the view answers");
    if let tungstenite::stream::MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(Duration::from_millis(100))).unwrap();
    }
    let mut channels = Vec::new();
    let mut last = Instant::now();
    while last.elapsed() < Duration::from_millis(300) {
        match ws.read() {
            Ok(Message::Text(t)) => {
                let v: serde_json::Value = serde_json::from_str(t.as_str()).unwrap();
                if v["op"] == "advertise" {
                    channels
                        .extend(v["channels"].as_array().unwrap().iter().map(|c| c["id"].as_u64().unwrap()));
                    last = Instant::now();
                }
            }
            Ok(_) => {}
            Err(tungstenite::Error::Io(e))
                if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
            Err(e) => panic!("the view: {e}"),
        }
    }
    assert!(!channels.is_empty(), "the view advertised no channel");
    let subs: Vec<serde_json::Value> = channels
        .iter()
        .enumerate()
        .map(|(i, c)| serde_json::json!({ "id": i + 1, "channelId": c }))
        .collect();
    let msg = serde_json::json!({ "op": "subscribe", "subscriptions": subs }).to_string();
    ws.send(Message::text(msg)).expect("subscribes");
    ws
}
