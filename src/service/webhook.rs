//! Callbacks: when a job with a `callback_url` ends, its job document is POSTed
//! there, signed with HMAC-SHA256 of the exact body under `webhooks.secret`
//! (header `webhooks.signature_header`, value `sha256=<hex>`). Deliveries are
//! durable (state in the job row) and retried with exponential backoff, so a
//! restart does not lose one. Only hosts in `webhooks.allowed_hosts` are
//! accepted, checked when the job is submitted.

use std::time::Duration;

use hmac::{Hmac, Mac};
use sha2::Sha256;
use tokio::task::JoinHandle;

use super::api::JobDoc;
use super::config::WebhookSettings;
use super::photo::hex;
use super::state::{AppState, now_ms};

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
    let allowed = settings.allowed_hosts.iter().any(|h| {
        let h = h.trim().to_ascii_lowercase();
        h == host || h == with_port
    });
    if allowed {
        Ok(())
    } else {
        Err(format!("host {host:?} is not in webhooks.allowed_hosts"))
    }
}

/// The client that posts callbacks: no redirects (a callback goes where it
/// was allowed to, nowhere else); https through rustls with the bundled
/// Mozilla roots.
pub fn http_client() -> reqwest::Result<reqwest::Client> {
    reqwest::Client::builder()
        .redirect(reqwest::redirect::Policy::none())
        .use_rustls_tls()
        .build()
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

pub fn spawn_dispatcher(state: &AppState) -> JoinHandle<()> {
    let st = state.clone();
    tokio::spawn(async move {
        let poll = Duration::from_millis(st.settings.webhooks.poll_interval_ms.max(10));
        loop {
            match deliver_one(&st).await {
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
    })
}

/// Deliver one due callback; false when none is due.
async fn deliver_one(st: &AppState) -> Result<bool, sqlx::Error> {
    let ws = &st.settings.webhooks;
    let now = now_ms();
    let hold = now + (ws.timeout_seconds as i64 + 5) * 1000;
    let Some(job) = st.db.claim_webhook(now, hold).await? else {
        return Ok(false);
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
        s.allowed_hosts = vec!["127.0.0.1".into(), "hooks.example.org:8080".into()];
        s.secret = "k".into();
        assert!(check_callback_url("http://127.0.0.1:9/x", &s).is_ok());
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
        let client = http_client().unwrap();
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
