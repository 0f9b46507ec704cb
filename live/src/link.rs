//! The links NMEA lines travel on: an [`Inbox`] that listens on UDP or reads from TCP servers
//! (reconnecting with backoff when a server goes away) into one bounded queue, and an [`Outlet`]
//! that sends lines by UDP or to a TCP server (reconnecting the same way). Lines are bounded in
//! length and the queue in size: a burst beyond it is dropped and counted, never buffered without
//! bound.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::Error;
use crate::config::Endpoint;

/// The longest line kept, bytes (NMEA's limit is 82; AIS with tag blocks runs longer).
pub const MAX_LINE: usize = 1024;

/// Backoff between reconnection attempts: from the first to the longest, doubling.
pub const BACKOFF: (Duration, Duration) = (Duration::from_millis(100), Duration::from_secs(5));

/// A line as received: its text and when it arrived.
#[derive(Debug, Clone, PartialEq)]
pub struct Received {
    /// The line without its line ending.
    pub line: String,
    /// When it arrived.
    pub at: Instant,
}

/// What the links have done.
#[derive(Debug, Default)]
pub struct LinkCounts {
    /// Lines received.
    pub lines: AtomicUsize,
    /// Lines dropped because the queue was full (a burst beyond what the planner reads).
    pub dropped: AtomicUsize,
    /// Lines longer than [`MAX_LINE`], dropped.
    pub too_long: AtomicUsize,
    /// Connections made (TCP), the first included.
    pub connects: AtomicUsize,
    /// Connections lost or refused (TCP).
    pub disconnects: AtomicUsize,
}

/// Lines from every input, in order of arrival (module docs).
///
/// ```
/// use live::config::Endpoint;
/// use live::link::{Inbox, Outlet};
/// let port = std::net::UdpSocket::bind("127.0.0.1:0")?.local_addr()?.port();
/// let at: std::net::SocketAddr = format!("127.0.0.1:{port}").parse()?;
/// let inbox = Inbox::open(&[Endpoint::Udp(at)], 64)?;
/// let mut out = Outlet::open(Endpoint::Udp(at))?;
/// out.send(&["$GPHDT,90.0,T*0C".to_string()]);
/// let got = inbox.recv_until(std::time::Instant::now() + std::time::Duration::from_secs(2));
/// assert_eq!(got.map(|r| r.line).as_deref(), Some("$GPHDT,90.0,T*0C"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Inbox {
    rx: Receiver<Received>,
    tx: SyncSender<Received>,
    counts: Arc<LinkCounts>,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

impl Inbox {
    /// Listens on every UDP endpoint and connects to every TCP one; at most `capacity` lines wait.
    pub fn open(endpoints: &[Endpoint], capacity: usize) -> Result<Inbox, Error> {
        let (tx, rx) = sync_channel(capacity.max(1));
        let counts = Arc::new(LinkCounts::default());
        let stop = Arc::new(AtomicBool::new(false));
        let mut threads = vec![];
        for e in endpoints {
            let (tx, counts, stop) = (tx.clone(), counts.clone(), stop.clone());
            threads.push(match *e {
                Endpoint::Udp(addr) => {
                    let socket =
                        UdpSocket::bind(addr).map_err(|err| Error::io(format!("listening on udp://{addr}"), err))?;
                    socket
                        .set_read_timeout(Some(Duration::from_millis(50)))
                        .map_err(|err| Error::io(format!("udp://{addr}"), err))?;
                    std::thread::spawn(move || udp_lines(socket, &tx, &counts, &stop))
                }
                Endpoint::Tcp(addr) => std::thread::spawn(move || tcp_lines(addr, None, &tx, &counts, &stop)),
                Endpoint::Gpsd(addr) => {
                    std::thread::spawn(move || tcp_lines(addr, Some(crate::gpsd::WATCH), &tx, &counts, &stop))
                }
            });
        }
        Ok(Inbox { rx, tx, counts, stop, threads })
    }

    /// A handle that queues lines into this inbox from elsewhere (the ROS 1 node's subscribers).
    pub fn sender(&self) -> LineSender {
        LineSender { tx: self.tx.clone(), counts: self.counts.clone() }
    }

    /// Lines from the clients of a TCP server listening on `addr` (a boat's autopilot that takes
    /// orders from whoever connects); the [`Listening`] handle takes the server down and up again.
    pub fn listen_tcp(addr: SocketAddr, capacity: usize) -> Result<(Inbox, Listening), Error> {
        let (tx, rx) = sync_channel(capacity.max(1));
        let counts = Arc::new(LinkCounts::default());
        let stop = Arc::new(AtomicBool::new(false));
        let down = Arc::new(AtomicBool::new(false));
        let listener = bind_listener(addr)?;
        let (c, st, dn, t) = (counts.clone(), stop.clone(), down.clone(), tx.clone());
        let server = std::thread::spawn(move || serve_lines(listener, addr, &t, &c, &st, &dn));
        Ok((Inbox { rx, tx, counts, stop, threads: vec![server] }, Listening { down }))
    }

    /// The next line, waiting until `deadline` at most.
    pub fn recv_until(&self, deadline: Instant) -> Option<Received> {
        let wait = deadline.saturating_duration_since(Instant::now());
        self.rx.recv_timeout(wait).ok()
    }

    /// The next line if one is waiting.
    pub fn try_recv(&self) -> Option<Received> {
        self.rx.try_recv().ok()
    }

    /// What the links have done.
    pub fn counts(&self) -> &LinkCounts {
        &self.counts
    }
}

impl Drop for Inbox {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

/// Queues lines into an [`Inbox`] from another source; a full queue drops and counts them.
#[derive(Debug, Clone)]
pub struct LineSender {
    tx: SyncSender<Received>,
    counts: Arc<LinkCounts>,
}

impl LineSender {
    /// Queues `line` as received now.
    pub fn send(&self, line: String) {
        self.counts.lines.fetch_add(1, Ordering::Relaxed);
        if let Err(TrySendError::Full(_)) = self.tx.try_send(Received { line, at: Instant::now() }) {
            self.counts.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }
}

/// Takes a TCP server of [`Inbox::listen_tcp`] down (connections refused, clients dropped) and up.
#[derive(Debug, Clone)]
pub struct Listening {
    down: Arc<AtomicBool>,
}

impl Listening {
    /// Down (`true`) or up.
    pub fn set_down(&self, down: bool) {
        self.down.store(down, Ordering::Relaxed);
    }
}

fn bind_listener(addr: SocketAddr) -> Result<std::net::TcpListener, Error> {
    let listener = std::net::TcpListener::bind(addr).map_err(|e| Error::io(format!("listening on tcp://{addr}"), e))?;
    listener.set_nonblocking(true).map_err(|e| Error::io(format!("tcp://{addr}"), e))?;
    Ok(listener)
}

/// Accepts clients and reads their lines (one at a time: an autopilot has one master); while
/// `down`, the listening socket is closed, so connections are refused.
fn serve_lines(
    listener: std::net::TcpListener,
    addr: SocketAddr,
    tx: &SyncSender<Received>,
    counts: &LinkCounts,
    stop: &AtomicBool,
    down: &AtomicBool,
) {
    let mut listener = Some(listener);
    let mut client: Option<(TcpStream, Vec<u8>)> = None;
    let mut buf = vec![0u8; 16_384];
    while !stop.load(Ordering::Relaxed) {
        if down.load(Ordering::Relaxed) {
            if listener.take().is_some() | client.take().is_some() {
                counts.disconnects.fetch_add(1, Ordering::Relaxed);
            }
            std::thread::sleep(Duration::from_millis(10));
            continue;
        }
        if listener.is_none() {
            listener = bind_listener(addr).ok();
        }
        if let Some(l) = &listener
            && let Ok((stream, _)) = l.accept()
        {
            let _ = stream.set_nonblocking(false);
            let _ = stream.set_read_timeout(Some(Duration::from_millis(10)));
            counts.connects.fetch_add(1, Ordering::Relaxed);
            client = Some((stream, Vec::with_capacity(MAX_LINE + 1)));
        }
        let Some((stream, pending)) = client.as_mut() else {
            std::thread::sleep(Duration::from_millis(10));
            continue;
        };
        match stream.read(&mut buf) {
            Ok(0) => client = None,
            Ok(n) => queue_lines(&buf[..n], pending, tx, counts),
            Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
            Err(_) => client = None,
        }
    }
}

/// Splits `bytes` into lines, queues each (`pending`: an unfinished line from the last read).
fn queue_lines(bytes: &[u8], pending: &mut Vec<u8>, tx: &SyncSender<Received>, counts: &LinkCounts) {
    for &b in bytes {
        if b == b'\n' || b == b'\r' {
            if !pending.is_empty() {
                if pending.len() > MAX_LINE {
                    counts.too_long.fetch_add(1, Ordering::Relaxed);
                } else {
                    let line = String::from_utf8_lossy(pending).into_owned();
                    counts.lines.fetch_add(1, Ordering::Relaxed);
                    if let Err(TrySendError::Full(_)) = tx.try_send(Received { line, at: Instant::now() }) {
                        counts.dropped.fetch_add(1, Ordering::Relaxed);
                    }
                }
                pending.clear();
            }
        } else if pending.len() <= MAX_LINE {
            pending.push(b);
        }
    }
}

fn udp_lines(socket: UdpSocket, tx: &SyncSender<Received>, counts: &LinkCounts, stop: &AtomicBool) {
    let mut buf = vec![0u8; 65_536];
    let mut pending = Vec::with_capacity(MAX_LINE + 1);
    while !stop.load(Ordering::Relaxed) {
        if let Ok((n, _)) = socket.recv_from(&mut buf) {
            queue_lines(&buf[..n], &mut pending, tx, counts);
            // a datagram is a whole number of lines: a last one without its ending counts too
            queue_lines(b"\n", &mut pending, tx, counts);
        }
    }
}

/// Lines from a TCP server (`hello`: what to send it first, as gpsd's `?WATCH`), reconnected
/// with backoff.
fn tcp_lines(addr: SocketAddr, hello: Option<&str>, tx: &SyncSender<Received>, counts: &LinkCounts, stop: &AtomicBool) {
    let mut backoff = BACKOFF.0;
    let mut buf = vec![0u8; 16_384];
    while !stop.load(Ordering::Relaxed) {
        let Ok(mut stream) = TcpStream::connect_timeout(&addr, Duration::from_millis(500)) else {
            counts.disconnects.fetch_add(1, Ordering::Relaxed);
            sleep_unless_stopped(backoff, stop);
            backoff = (backoff * 2).min(BACKOFF.1);
            continue;
        };
        if hello.is_some_and(|h| stream.write_all(h.as_bytes()).is_err()) {
            counts.disconnects.fetch_add(1, Ordering::Relaxed);
            sleep_unless_stopped(backoff, stop);
            continue;
        }
        counts.connects.fetch_add(1, Ordering::Relaxed);
        backoff = BACKOFF.0;
        let _ = stream.set_read_timeout(Some(Duration::from_millis(50)));
        let mut pending = Vec::with_capacity(MAX_LINE + 1);
        while !stop.load(Ordering::Relaxed) {
            match stream.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => queue_lines(&buf[..n], &mut pending, tx, counts),
                Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
                Err(_) => break,
            }
        }
        counts.disconnects.fetch_add(1, Ordering::Relaxed);
    }
}

fn sleep_unless_stopped(d: Duration, stop: &AtomicBool) {
    let until = Instant::now() + d;
    while !stop.load(Ordering::Relaxed) && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(20).min(until.saturating_duration_since(Instant::now())));
    }
}

/// Where lines are sent (module docs); a TCP server that is down is retried with backoff, the
/// lines sent meanwhile are dropped and counted.
pub struct Outlet {
    endpoint: Endpoint,
    udp: Option<UdpSocket>,
    tcp: Option<TcpStream>,
    retry_at: Instant,
    backoff: Duration,
    /// Lines sent.
    pub sent: usize,
    /// Lines that could not be sent (the link down).
    pub failed: usize,
    /// Connections made (TCP).
    pub connects: usize,
}

impl Outlet {
    /// An outlet to `endpoint` (a TCP one connects at the first send).
    pub fn open(endpoint: Endpoint) -> Result<Outlet, Error> {
        let udp = match endpoint {
            Endpoint::Udp(addr) => {
                let any: SocketAddr = if addr.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" }
                    .parse()
                    .expect("a literal socket address parses");
                Some(UdpSocket::bind(any).map_err(|e| Error::io(format!("sending to udp://{addr}"), e))?)
            }
            Endpoint::Tcp(_) | Endpoint::Gpsd(_) => None,
        };
        Ok(Outlet {
            endpoint,
            udp,
            tcp: None,
            retry_at: Instant::now(),
            backoff: BACKOFF.0,
            sent: 0,
            failed: 0,
            connects: 0,
        })
    }

    /// Sends `lines` (each with `\r\n`, in one datagram or write); `false` if the link was down.
    pub fn send(&mut self, lines: &[String]) -> bool {
        if lines.is_empty() {
            return true;
        }
        let mut bytes = Vec::with_capacity(lines.iter().map(|l| l.len() + 2).sum());
        for l in lines {
            bytes.extend_from_slice(l.as_bytes());
            bytes.extend_from_slice(b"\r\n");
        }
        let ok = match (self.endpoint, &self.udp) {
            (Endpoint::Udp(addr), Some(s)) => datagrams(&bytes).all(|d| s.send_to(d, addr).is_ok()),
            (Endpoint::Tcp(addr) | Endpoint::Gpsd(addr), _) => self.send_tcp(addr, &bytes),
            _ => false,
        };
        if ok {
            self.sent += lines.len()
        } else {
            self.failed += lines.len()
        }
        ok
    }

    fn send_tcp(&mut self, addr: SocketAddr, bytes: &[u8]) -> bool {
        if self.tcp.is_none() {
            if Instant::now() < self.retry_at {
                return false;
            }
            match TcpStream::connect_timeout(&addr, Duration::from_millis(200)) {
                Ok(s) => {
                    let _ = s.set_write_timeout(Some(Duration::from_millis(200)));
                    let _ = s.set_nodelay(true);
                    self.tcp = Some(s);
                    self.connects += 1;
                    self.backoff = BACKOFF.0;
                }
                Err(_) => {
                    self.retry_at = Instant::now() + self.backoff;
                    self.backoff = (self.backoff * 2).min(BACKOFF.1);
                    return false;
                }
            }
        }
        let ok = self.tcp.as_mut().is_some_and(|s| s.write_all(bytes).is_ok());
        if !ok {
            self.tcp = None;
            self.retry_at = Instant::now() + self.backoff;
        }
        ok
    }
}

/// Most bytes in one datagram: lines beyond it go in the next (a UDP datagram holds 65 507 bytes
/// at most, and a receiver's buffer takes small ones best).
pub const MAX_DATAGRAM: usize = 8192;

/// `bytes` (whole lines, each ending in `\n`) cut at line ends into datagrams of at most
/// [`MAX_DATAGRAM`] bytes (a longer line alone in its own).
fn datagrams(bytes: &[u8]) -> impl Iterator<Item = &[u8]> {
    let mut rest = bytes;
    std::iter::from_fn(move || {
        if rest.is_empty() {
            return None;
        }
        let mut end = rest.len().min(MAX_DATAGRAM);
        if end < rest.len() {
            end = rest[..end].iter().rposition(|&b| b == b'\n').map_or(end, |k| k + 1);
        }
        let (d, r) = rest.split_at(end);
        rest = r;
        Some(d)
    })
}

/// A TCP server that sends every line given to it to each client connected (the companion boat
/// serving NMEA as a boat's multiplexer does); clients come and go.
pub struct TcpFanout {
    clients: Arc<Mutex<Vec<TcpStream>>>,
    stop: Arc<AtomicBool>,
    accept: Option<JoinHandle<()>>,
}

impl TcpFanout {
    /// Listens on `addr`.
    pub fn bind(addr: SocketAddr) -> Result<TcpFanout, Error> {
        let listener =
            std::net::TcpListener::bind(addr).map_err(|e| Error::io(format!("listening on tcp://{addr}"), e))?;
        listener.set_nonblocking(true).map_err(|e| Error::io(format!("tcp://{addr}"), e))?;
        let clients: Arc<Mutex<Vec<TcpStream>>> = Arc::default();
        let stop = Arc::new(AtomicBool::new(false));
        let (c, s) = (clients.clone(), stop.clone());
        let accept = std::thread::spawn(move || {
            while !s.load(Ordering::Relaxed) {
                match listener.accept() {
                    Ok((stream, _)) => {
                        let _ = stream.set_nonblocking(false);
                        let _ = stream.set_write_timeout(Some(Duration::from_millis(200)));
                        if let Ok(mut v) = c.lock() {
                            v.push(stream);
                        }
                    }
                    Err(_) => std::thread::sleep(Duration::from_millis(20)),
                }
            }
        });
        Ok(TcpFanout { clients, stop, accept: Some(accept) })
    }

    /// Sends `lines` to every client; a client that cannot take them is dropped.
    pub fn send(&self, lines: &[String]) {
        let mut bytes = vec![];
        for l in lines {
            bytes.extend_from_slice(l.as_bytes());
            bytes.extend_from_slice(b"\r\n");
        }
        if let Ok(mut v) = self.clients.lock() {
            v.retain_mut(|s| s.write_all(&bytes).is_ok());
        }
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.clients.lock().map_or(0, |v| v.len())
    }

    /// Drops every client (a multiplexer restarting); they reconnect.
    pub fn drop_clients(&self) {
        if let Ok(mut v) = self.clients.lock() {
            for s in v.drain(..) {
                let _ = s.shutdown(std::net::Shutdown::Both);
            }
        }
    }
}

impl Drop for TcpFanout {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        self.drop_clients();
        if let Some(t) = self.accept.take() {
            let _ = t.join();
        }
    }
}
