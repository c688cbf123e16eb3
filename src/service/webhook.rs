//! Callbacks: when a job with a `callback_url` ends, its job document is POSTed
//! there, signed with HMAC-SHA256 of the exact body under `webhooks.secret`
//! (header `webhooks.signature_header`, value `sha256=<hex>`). Deliveries are
//! durable (state in the job row) and retried with exponential backoff, so a
//! restart does not lose one. Only hosts in `webhooks.allowed_hosts` are
//! accepted, on the ports of `webhooks.allowed_ports` (or the one an entry
//! names), checked when the job is submitted; a host *name* must resolve to
//! public addresses only, checked when each delivery connects (so a name that
//! later resolves to 127.0.0.1 or 10.x reaches nothing), unless
//! `webhooks.allow_private_addresses`. An address the operator lists itself
//! (`"10.0.0.5"`) is taken as meant. `webhooks.concurrency` deliveries run at
//! once, at most `webhooks.per_host_concurrency` to one callback origin, so one slow
//! receiver, however many callbacks it has pending, does not hold up the others.

use std::time::Duration;

use hmac::{Hmac, Mac};
use sha2::Sha256;
use tokio::task::JoinHandle;

use super::api::JobDoc;
use super::clock::now_ms;
use super::config::WebhookSettings;
use super::photo::hex;
use super::state::AppState;

/// Why a callback URL is refused.
pub fn check_callback_url(url: &str, settings: &WebhookSettings) -> Result<(), String> {
    if settings.allowed_hosts.is_empty() {
        return Err("callbacks are not enabled on this server (webhooks.allowed_hosts is empty)".into());
    }
    let parsed = reqwest::Url::parse(url).map_err(|e| format!("not a valid URL: {e}"))?;
    match parsed.scheme() {
        "http" | "https" => {}
        s => return Err(format!("scheme {s:?} is neither http nor https")),
    }
    if !parsed.username().is_empty() || parsed.password().is_some() {
        return Err("credentials in the URL are not allowed".into());
    }
    let host = parsed
        .host_str()
        .ok_or("the URL has no host")?
        .to_ascii_lowercase();
    let port = parsed.port_or_known_default().unwrap_or(80);
    let with_port = format!("{host}:{port}");
    let entries: Vec<String> = settings
        .allowed_hosts
        .iter()
        .map(|h| h.trim().to_ascii_lowercase())
        .collect();
    if entries.contains(&with_port) {
        return Ok(());
    }
    if !entries.contains(&host) {
        return Err(format!("host {host:?} is not in webhooks.allowed_hosts"));
    }
    if settings.allowed_ports.contains(&port) {
        Ok(())
    } else {
        Err(format!(
            "port {port} is not allowed for callbacks (webhooks.allowed_ports: {:?}, or list \"{host}:{port}\" in webhooks.allowed_hosts)",
            settings.allowed_ports
        ))
    }
}

/// Whether `ip` is an address on the public internet: not loopback, private (RFC 1918,
/// unique local), link-local, carrier-grade NAT, unspecified, multicast, reserved or
/// documentation; IPv4-mapped and NAT64 addresses by their IPv4 part.
pub fn is_public_address(ip: std::net::IpAddr) -> bool {
    use std::net::{IpAddr, Ipv4Addr};
    fn v4(a: Ipv4Addr) -> bool {
        let o = a.octets();
        !(a.is_private()
            || a.is_loopback()
            || a.is_link_local()
            || a.is_unspecified()
            || a.is_broadcast()
            || a.is_multicast()
            || a.is_documentation()
            || o[0] == 0
            || (o[0] == 100 && (o[1] & 0xc0) == 64) // 100.64.0.0/10
            || (o[0] == 192 && o[1] == 0 && o[2] == 0) // 192.0.0.0/24
            || (o[0] == 198 && (o[1] & 0xfe) == 18) // 198.18.0.0/15 benchmarking
            || o[0] >= 240)
    }
    match ip {
        IpAddr::V4(a) => v4(a),
        IpAddr::V6(a) => {
            if let Some(m) = a.to_ipv4_mapped() {
                return v4(m);
            }
            let s = a.segments();
            if s[0] == 0x64 && s[1] == 0xff9b && s[2..6] == [0; 4] {
                let [a, b] = s[6].to_be_bytes();
                let [c, d] = s[7].to_be_bytes();
                return v4(Ipv4Addr::new(a, b, c, d));
            }
            !(a.is_loopback()
                || a.is_unspecified()
                || a.is_multicast()
                || (s[0] & 0xfe00) == 0xfc00 // unique local
                || (s[0] & 0xffc0) == 0xfe80 // link-local
                || (s[0] == 0x2001 && s[1] == 0x0db8) // documentation
                || s[..6] == [0; 6]) // IPv4-compatible, deprecated
        }
    }
}

/// The system resolver, keeping public addresses only: a callback host name that
/// resolves (or is made to resolve, by DNS rebinding) to a private address fails to
/// connect. IP literals in URLs do not go through a resolver.
struct PublicOnlyResolver;

impl reqwest::dns::Resolve for PublicOnlyResolver {
    fn resolve(&self, name: reqwest::dns::Name) -> reqwest::dns::Resolving {
        let host = name.as_str().to_string();
        Box::pin(async move {
            let all: Vec<std::net::SocketAddr> = tokio::net::lookup_host((host.as_str(), 0)).await?.collect();
            let public: Vec<std::net::SocketAddr> = all
                .iter()
                .copied()
                .filter(|a| is_public_address(a.ip()))
                .collect();
            if public.is_empty() {
                return Err(format!(
                    "callback host {host:?} resolves to no public address ({} private one(s) refused)",
                    all.len()
                )
                .into());
            }
            Ok(Box::new(public.into_iter()) as reqwest::dns::Addrs)
        })
    }
}

/// The client that posts callbacks: no redirects (a callback goes where it
/// was allowed to, nowhere else); https through rustls with the bundled
/// Mozilla roots.
pub fn http_client(settings: &WebhookSettings) -> reqwest::Result<reqwest::Client> {
    let builder = reqwest::Client::builder()
        .redirect(reqwest::redirect::Policy::none())
        .use_rustls_tls();
    if settings.allow_private_addresses {
        builder.build()
    } else {
        builder
            .dns_resolver(std::sync::Arc::new(PublicOnlyResolver))
            .build()
    }
}

/// `sha256=<hex>` of HMAC-SHA256(secret, body).
pub fn signature(secret: &str, body: &[u8]) -> String {
    let mut mac = Hmac::<Sha256>::new_from_slice(secret.as_bytes()).expect("HMAC takes any key length");
    mac.update(body);
    format!("sha256={}", hex(&mac.finalize().into_bytes()))
}

/// Backoff before attempt `n + 1` after `n` failed attempts (n ≥ 1).
pub fn backoff(settings: &WebhookSettings, failed_attempts: u32) -> Duration {
    let base = settings.initial_backoff_ms.max(1);
    let factor = 1u64 << failed_attempts.saturating_sub(1).min(20);
    Duration::from_millis(base.saturating_mul(factor)).min(Duration::from_secs(settings.max_backoff_seconds))
}

/// The origin of a callback URL as written: `scheme://authority`, up to the first `/`,
/// `?` or `#` after `://` (what the claim's SQL compares with the stored URL's start).
pub fn callback_origin(url: &str) -> &str {
    let start = url.find("://").map_or(0, |i| i + 3);
    let end = url[start..]
        .find(['/', '?', '#'])
        .map_or(url.len(), |i| start + i);
    &url[..end]
}

/// Deliveries in flight from this node, per callback origin.
#[derive(Default)]
struct InFlight {
    per_origin: std::sync::Mutex<std::collections::HashMap<String, usize>>,
    /// Held from reading the busy origins until the claimed delivery is counted, so the
    /// loops never put more than the limit on one origin.
    claiming: tokio::sync::Mutex<()>,
}

impl InFlight {
    /// The origins at `limit` deliveries (none when `limit` is 0).
    fn busy(&self, limit: usize) -> Vec<String> {
        if limit == 0 {
            return Vec::new();
        }
        let m = self.per_origin.lock().unwrap_or_else(|e| e.into_inner());
        m.iter()
            .filter(|(_, n)| **n >= limit)
            .map(|(o, _)| o.clone())
            .collect()
    }

    fn enter(self: &std::sync::Arc<Self>, origin: &str) -> OriginSlot {
        *self
            .per_origin
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .entry(origin.to_string())
            .or_default() += 1;
        OriginSlot {
            of: self.clone(),
            origin: origin.to_string(),
        }
    }
}

/// One delivery in flight to `origin`, counted until dropped.
struct OriginSlot {
    of: std::sync::Arc<InFlight>,
    origin: String,
}

impl Drop for OriginSlot {
    fn drop(&mut self) {
        let mut m = self.of.per_origin.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(n) = m.get_mut(&self.origin) {
            *n -= 1;
            if *n == 0 {
                m.remove(&self.origin);
            }
        }
    }
}

/// `webhooks.concurrency` delivery loops, at most `webhooks.per_host_concurrency` of
/// them on one callback origin at a time; aborting the returned task stops them all.
pub fn spawn_dispatcher(state: &AppState) -> JoinHandle<()> {
    let st = state.clone();
    tokio::spawn(async move {
        let mut loops = tokio::task::JoinSet::new();
        let in_flight = std::sync::Arc::new(InFlight::default());
        for _ in 0..st.settings.webhooks.concurrency.max(1) {
            let st = st.clone();
            let in_flight = in_flight.clone();
            loops.spawn(async move { dispatch_loop(st, in_flight).await });
        }
        // Dropped (aborted) with this task.
        while loops.join_next().await.is_some() {}
    })
}

async fn dispatch_loop(st: AppState, in_flight: std::sync::Arc<InFlight>) {
    let poll = Duration::from_millis(st.settings.webhooks.poll_interval_ms.max(10));
    loop {
        match deliver_one(&st, &in_flight).await {
            Ok(true) => continue,
            Ok(false) => {
                tokio::select! {
                    _ = st.job_ended.notified() => {}
                    _ = tokio::time::sleep(poll) => {}
                }
            }
            Err(e) => {
                tracing::warn!(error = %e, "webhook dispatch failed");
                tokio::time::sleep(poll).await;
            }
        }
    }
}

/// Deliver one due callback to an origin with a free slot; false when none is due.
async fn deliver_one(st: &AppState, in_flight: &std::sync::Arc<InFlight>) -> Result<bool, sqlx::Error> {
    let ws = &st.settings.webhooks;
    let now = now_ms();
    let hold = now + (ws.timeout_seconds as i64 + 5) * 1000;
    let (job, _slot) = {
        let _claiming = in_flight.claiming.lock().await;
        let busy = in_flight.busy(ws.per_host_concurrency);
        let Some(job) = st.db.claim_webhook(now, hold, &busy).await? else {
            return Ok(false);
        };
        // Counted from the claim: the next claim skips a full origin.
        let slot = in_flight.enter(callback_origin(job.callback_url.as_deref().unwrap_or_default()));
        (job, slot)
    };
    let Some(url) = job.callback_url.clone() else {
        st.db.webhook_attempted(&job.id, "failed", None).await?;
        return Ok(true);
    };
    let body = serde_json::to_vec(&JobDoc::from_record(&job)).expect("job serialises");
    let sig = signature(&ws.secret, &body);
    let res = st
        .http
        .post(&url)
        .timeout(Duration::from_secs(ws.timeout_seconds))
        .header("content-type", "application/json")
        .header(ws.signature_header.as_str(), sig)
        .header("x-gail-job", job.id.as_str())
        .header("x-gail-delivery-attempt", (job.webhook_attempts + 1).to_string())
        .body(body)
        .send()
        .await;
    let attempts = job.webhook_attempts as u32 + 1;
    let outcome = match res {
        Ok(r) if r.status().is_success() => Ok(()),
        Ok(r) => Err(format!("answered {}", r.status())),
        Err(e) => Err(e.to_string()),
    };
    match outcome {
        Ok(()) => {
            metrics::counter!("gail_webhooks_total", "outcome" => "delivered").increment(1);
            tracing::info!(job = %job.id, attempts, "callback delivered");
            st.db.webhook_attempted(&job.id, "delivered", None).await?;
        }
        Err(why) if attempts >= ws.max_attempts => {
            metrics::counter!("gail_webhooks_total", "outcome" => "failed").increment(1);
            tracing::warn!(job = %job.id, attempts, %why, "callback failed; giving up");
            st.db.webhook_attempted(&job.id, "failed", None).await?;
        }
        Err(why) => {
            metrics::counter!("gail_webhooks_total", "outcome" => "retry").increment(1);
            let next = now_ms() + backoff(ws, attempts).as_millis() as i64;
            tracing::info!(job = %job.id, attempts, %why, "callback failed; will retry");
            st.db.webhook_attempted(&job.id, "pending", Some(next)).await?;
        }
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::service::config::Settings;

    #[test]
    fn hosts_signatures_backoff() {
        let mut s = Settings::from_toml("").unwrap().webhooks;
        assert!(check_callback_url("http://127.0.0.1:9/x", &s).is_err());
        s.allowed_hosts = vec![
            "127.0.0.1:9".into(),
            "127.0.0.1".into(),
            "hooks.example.org:8080".into(),
        ];
        s.secret = "k".into();
        assert!(check_callback_url("http://127.0.0.1:9/x", &s).is_ok());
        // A listed host on a port neither listed nor in allowed_ports.
        assert!(check_callback_url("http://127.0.0.1:6379/x", &s).is_err());
        assert!(check_callback_url("http://127.0.0.1/x", &s).is_ok());
        assert!(check_callback_url("http://hooks.example.org:8080/x", &s).is_ok());
        assert!(check_callback_url("http://hooks.example.org/x", &s).is_err());
        assert!(check_callback_url("http://evil.example/x", &s).is_err());
        assert!(check_callback_url("ftp://127.0.0.1/x", &s).is_err());
        assert!(check_callback_url("https://127.0.0.1/x", &s).is_ok());
        // hooks.example.org is allowed on port 8080 only; https defaults to 443.
        assert!(check_callback_url("https://hooks.example.org/x", &s).is_err());
        assert!(check_callback_url("http://u:p@127.0.0.1/x", &s).is_err());
        assert!(check_callback_url("not a url", &s).is_err());
        // RFC 4231 test case 2.
        let mac = signature("Jefe", b"what do ya want for nothing?");
        assert_eq!(
            mac,
            "sha256=5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843"
        );
        s.initial_backoff_ms = 100;
        s.max_backoff_seconds = 1;
        assert_eq!(backoff(&s, 1), Duration::from_millis(100));
        assert_eq!(backoff(&s, 3), Duration::from_millis(400));
        assert_eq!(backoff(&s, 30), Duration::from_secs(1));
    }

    #[test]
    fn callback_origins() {
        assert_eq!(
            callback_origin("http://127.0.0.1:9/hook?x=1"),
            "http://127.0.0.1:9"
        );
        assert_eq!(
            callback_origin("https://hooks.example.org"),
            "https://hooks.example.org"
        );
        assert_eq!(callback_origin("http://h:1?q"), "http://h:1");
        assert_eq!(callback_origin("http://h:1#f"), "http://h:1");
    }

    #[test]
    fn public_addresses() {
        for public in [
            "8.8.8.8",
            "1.1.1.1",
            "2606:4700::1111",
            "::ffff:8.8.8.8",
            "64:ff9b::808:808",
        ] {
            assert!(is_public_address(public.parse().unwrap()), "{public}");
        }
        for private in [
            "127.0.0.1",
            "10.1.2.3",
            "172.16.0.1",
            "192.168.1.1",
            "169.254.169.254",
            "100.64.0.1",
            "0.0.0.0",
            "255.255.255.255",
            "224.0.0.1",
            "192.0.2.1",
            "::1",
            "::",
            "fd00::1",
            "fe80::1",
            "::ffff:127.0.0.1",
            "::ffff:10.0.0.1",
            "64:ff9b::a00:1",
            "2001:db8::1",
        ] {
            assert!(!is_public_address(private.parse().unwrap()), "{private}");
        }
    }

    /// A callback host name resolving to a loopback address (here `localhost`) is not
    /// connected to: the resolver refuses it before any connection.
    #[tokio::test]
    async fn names_resolving_to_private_addresses_reach_nothing() {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let port = listener.local_addr().unwrap().port();
        let settings = Settings::from_toml("").unwrap().webhooks;
        let client = http_client(&settings).unwrap();
        let sent = client
            .post(format!("http://localhost:{port}/hook"))
            .timeout(Duration::from_secs(5))
            .body("{}")
            .send()
            .await;
        let err = sent.expect_err("refused");
        assert!(format!("{err:?}").contains("no public address"), "{err:?}");
        let accepted = tokio::time::timeout(Duration::from_millis(200), listener.accept()).await;
        assert!(accepted.is_err(), "no connection was made");
    }

    /// An https callback is posted over TLS: the receiver's first bytes are a
    /// TLS handshake record (0x16, version 3.x), not an HTTP request line.
    #[tokio::test]
    async fn https_callbacks_speak_tls() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = listener.local_addr().unwrap().port();
        let receiver = std::thread::spawn(move || {
            use std::io::Read;
            let (mut conn, _) = listener.accept().unwrap();
            let mut first = [0u8; 3];
            conn.read_exact(&mut first).unwrap();
            first
        });
        let settings = Settings::from_toml("").unwrap().webhooks;
        let client = http_client(&settings).unwrap();
        let sent = client
            .post(format!("https://127.0.0.1:{port}/hook"))
            .timeout(Duration::from_secs(5))
            .body("{}")
            .send();
        // The receiver never answers the handshake: the post fails, after
        // the ClientHello went out.
        let (posted, first) = tokio::join!(
            sent,
            tokio::task::spawn_blocking(move || receiver.join().unwrap())
        );
        assert!(posted.is_err());
        let first = first.unwrap();
        assert_eq!(first[0], 0x16, "a TLS handshake record");
        assert_eq!(first[1], 0x03);
    }
}
