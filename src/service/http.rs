//! The HTTP listener: accepts connections and serves them with hyper's HTTP/1, with the
//! limits `axum::serve` lacks.
//!
//! - **Header read timeout** (`server.header_read_timeout_seconds`): a request's head
//!   must arrive within it, and a kept-alive connection must start its next request
//!   within it, or the connection is closed (a slow or idle client holds no socket for
//!   good). hyper runs the timer from the moment it waits for a head, idle time included.
//! - **Connection cap** (`server.max_connections`): at the cap, a new connection closes
//!   the one idle the longest (no request in flight: waiting for a head, a slow client's
//!   partial head included) to make room, and is itself closed only when every
//!   connection is busy. Running out of file descriptors is handled the same way: an
//!   idle connection is closed and the accept retried, so `/healthz` still answers
//!   while idle connections hold every descriptor.
//! - **Graceful stop**: no new connections; open ones finish their request and close.

use std::collections::HashMap;
use std::convert::Infallible;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::Body;
use axum::extract::Request;
use hyper_util::rt::{TokioIo, TokioTimer};
use tokio::net::TcpListener;
use tokio::sync::{Notify, watch};
use tower::ServiceExt;

/// What the listener enforces.
#[derive(Clone, Copy, Debug)]
pub struct ConnectionLimits {
    pub header_read_timeout: Duration,
    pub max_connections: usize,
}

/// One open connection, as the accept loop sees it.
struct Connection {
    in_flight: AtomicUsize,
    /// Milliseconds since the listener started, at the last request's end.
    idle_since_ms: AtomicU64,
    close: Notify,
}

/// The open connections, and which one to close to make room.
#[derive(Default)]
struct Connections {
    open: Mutex<HashMap<u64, Arc<Connection>>>,
    next_id: AtomicU64,
}

impl Connections {
    fn len(&self) -> usize {
        self.open.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    /// Close the connection idle the longest; false when every one is busy.
    fn evict_idle(&self) -> bool {
        let open = self.open.lock().unwrap_or_else(|e| e.into_inner());
        let oldest = open
            .values()
            .filter(|c| c.in_flight.load(Ordering::SeqCst) == 0)
            .min_by_key(|c| c.idle_since_ms.load(Ordering::SeqCst));
        match oldest {
            Some(c) => {
                // notify_one keeps the permit if the task is not waiting yet.
                c.close.notify_one();
                true
            }
            None => false,
        }
    }
}

/// Counts a request in flight on its connection while it is answered.
struct Busy {
    conn: Arc<Connection>,
    started: Instant,
}

impl Drop for Busy {
    fn drop(&mut self) {
        let ms = self.started.elapsed().as_millis() as u64;
        self.conn.idle_since_ms.fetch_max(ms, Ordering::SeqCst);
        self.conn.in_flight.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Whether an accept error is the process running out of descriptors (or the system
/// out of memory for sockets): room is made by closing an idle connection.
fn is_resource_exhaustion(e: &std::io::Error) -> bool {
    matches!(e.raw_os_error(), Some(23 | 24 | 105 | 12))
}

/// Serve `app` on `listener` until `stop` is notified, then let open connections finish
/// their requests (they are closed after them) and return when all are closed.
pub async fn serve(listener: TcpListener, app: Router, limits: ConnectionLimits, stop: Arc<Notify>) {
    let started = Instant::now();
    let conns = Arc::new(Connections::default());
    let (stopping_tx, stopping_rx) = watch::channel(false);
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(limits.header_read_timeout)
        .keep_alive(true);
    let stopped = stop.notified();
    tokio::pin!(stopped);
    loop {
        let accepted = tokio::select! {
            _ = &mut stopped => break,
            a = listener.accept() => a,
        };
        let stream = match accepted {
            Ok((stream, _)) => stream,
            Err(e) if is_resource_exhaustion(&e) => {
                let evicted = conns.evict_idle();
                tracing::warn!(error = %e, evicted, "accept failed: closing an idle connection");
                tokio::time::sleep(Duration::from_millis(if evicted { 5 } else { 100 })).await;
                continue;
            }
            Err(e) => {
                // Per-connection errors (reset before accept): nothing to do but go on.
                tracing::debug!(error = %e, "accept failed");
                continue;
            }
        };
        if conns.len() >= limits.max_connections && !conns.evict_idle() {
            tracing::warn!(
                max = limits.max_connections,
                "connection cap reached with every connection busy: new connection closed"
            );
            drop(stream);
            continue;
        }
        let _ = stream.set_nodelay(true);
        let id = conns.next_id.fetch_add(1, Ordering::SeqCst);
        let conn = Arc::new(Connection {
            in_flight: AtomicUsize::new(0),
            idle_since_ms: AtomicU64::new(started.elapsed().as_millis() as u64),
            close: Notify::new(),
        });
        conns
            .open
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(id, conn.clone());
        let app = app.clone();
        let conns = conns.clone();
        let builder = builder.clone();
        let mut stopping = stopping_rx.clone();
        tokio::spawn(async move {
            let counted = conn.clone();
            let service = hyper::service::service_fn(move |req: Request<hyper::body::Incoming>| {
                counted.in_flight.fetch_add(1, Ordering::SeqCst);
                let busy = Busy {
                    conn: counted.clone(),
                    started,
                };
                let app = app.clone();
                async move {
                    let res = app.oneshot(req.map(Body::new)).await;
                    drop(busy);
                    res.map_err(|e: Infallible| match e {})
                }
            });
            let served = builder.serve_connection(TokioIo::new(stream), service);
            tokio::pin!(served);
            let mut shutting_down = false;
            loop {
                tokio::select! {
                    r = served.as_mut() => {
                        if let Err(e) = r {
                            tracing::debug!(error = %e, "connection ended with an error");
                        }
                        break;
                    }
                    _ = conn.close.notified() => break,
                    changed = stopping.changed(), if !shutting_down => {
                        shutting_down = true;
                        if changed.is_ok() {
                            served.as_mut().graceful_shutdown();
                        }
                    }
                }
            }
            conns.open.lock().unwrap_or_else(|e| e.into_inner()).remove(&id);
        });
    }
    drop(listener);
    let _ = stopping_tx.send(true);
    // Connections close after their current request; the caller bounds the wait.
    while conns.len() > 0 {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_idle_connection_idle_longest_is_evicted_never_a_busy_one() {
        let conns = Connections::default();
        let add = |id: u64, in_flight: usize, idle_since_ms: u64| {
            let c = Arc::new(Connection {
                in_flight: AtomicUsize::new(in_flight),
                idle_since_ms: AtomicU64::new(idle_since_ms),
                close: Notify::new(),
            });
            conns.open.lock().unwrap().insert(id, c.clone());
            c
        };
        let busy_old = add(0, 1, 0);
        let idle_new = add(1, 0, 50);
        let idle_old = add(2, 0, 10);
        assert!(conns.evict_idle());
        let notified = |c: &Connection| {
            let f = c.close.notified();
            tokio::pin!(f);
            f.as_mut().enable()
        };
        assert!(notified(&idle_old));
        assert!(!notified(&idle_new) && !notified(&busy_old));
        conns
            .open
            .lock()
            .unwrap()
            .retain(|_, c| c.in_flight.load(Ordering::SeqCst) > 0);
        assert!(!conns.evict_idle(), "every remaining connection is busy");
    }
}
