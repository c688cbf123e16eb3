//! This node's part in the cluster (`service::cluster`): the versions of the locations
//! it holds, the catalog as last read, what it is loading and what failed. State only:
//! the sync that changes it is `service::cluster`'s.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Mutex;

use tokio::sync::{Notify, watch};

use super::clock::now_ms;

/// What this node holds and is doing, beside the localizer.
pub struct Cluster {
    pub node_id: String,
    pub(super) started_at: i64,
    /// The catalog version each location loaded here was loaded at; "" for one this
    /// node alone has (a configured folder on SQLite, a test localizer's own).
    pub(super) versions: Mutex<BTreeMap<String, String>>,
    /// The catalog's versions as last read.
    pub(super) catalog: Mutex<BTreeMap<String, String>>,
    /// Locations being loaded in the background now.
    pub(super) loading: Mutex<BTreeSet<String>>,
    /// Locations that failed to load, and why.
    pub(super) failed: Mutex<BTreeMap<String, String>>,
    /// Wakes the sync task: a change made here, or a notification.
    pub changed: Notify,
    /// True once the first sync (configured folders, then the catalog) is over.
    pub(super) initial: watch::Sender<bool>,
    pub(super) addr: Mutex<String>,
    /// Held while this node writes what it holds (`cluster::report`: the heartbeat and
    /// the sync both do): two writes at once, each deleting the node's rows and inserting
    /// its own, collided on the table's key under PostgreSQL's read-committed isolation.
    pub(super) reporting: tokio::sync::Mutex<()>,
}

impl Cluster {
    pub fn new(node_id: String) -> Self {
        Self {
            node_id,
            started_at: now_ms(),
            versions: Mutex::new(BTreeMap::new()),
            catalog: Mutex::new(BTreeMap::new()),
            loading: Mutex::new(BTreeSet::new()),
            failed: Mutex::new(BTreeMap::new()),
            changed: Notify::new(),
            initial: watch::channel(false).0,
            addr: Mutex::new(String::new()),
            reporting: tokio::sync::Mutex::new(()),
        }
    }

    pub fn set_addr(&self, addr: String) {
        *lock(&self.addr) = addr;
    }

    /// Whether `name`, loaded here, is at the catalog's version as last read (or is
    /// not in the catalog: this node's own).
    pub fn is_current(&self, name: &str) -> bool {
        // One lock at a time: the sync takes them in its own order.
        let published = lock(&self.catalog).get(name).cloned();
        published.is_none_or(|v| lock(&self.versions).get(name) == Some(&v))
    }

    pub fn loading(&self) -> Vec<String> {
        lock(&self.loading).iter().cloned().collect()
    }

    pub fn failed(&self) -> BTreeMap<String, String> {
        lock(&self.failed).clone()
    }

    pub fn initial_load_done(&self) -> bool {
        *self.initial.borrow()
    }

    /// Wait until the first sync is over (tests; a `gail serve` answers /readyz meanwhile).
    pub async fn wait_initial_load(&self) {
        let mut rx = self.initial.subscribe();
        let _ = rx.wait_for(|done| *done).await;
    }

    /// The version of `name` loaded here, if any.
    pub fn version_of(&self, name: &str) -> Option<String> {
        lock(&self.versions).get(name).cloned()
    }

    pub(super) fn set_version(&self, name: &str, version: &str) {
        lock(&self.versions).insert(name.to_string(), version.to_string());
    }

    pub(super) fn forget(&self, name: &str) {
        lock(&self.versions).remove(name);
        lock(&self.catalog).remove(name);
    }
}

pub(super) fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
