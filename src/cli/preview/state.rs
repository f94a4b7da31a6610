//! What the preview's HTTP handlers and its render session share: the
//! page's controls, the latest frame (for saving), the parameter JSON, the
//! page events and the queue of render requests with its cancel flag.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use texl::render::film::Image;
use texl::render::{RenderOptions, Scene};

/// Lit render of the scene, or the unlit slice z = 0 of the texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum View {
    #[default]
    Lit,
    Slice,
}

/// The page's controls: what to render. The page posts all of it on every
/// change; the session checks it against the script.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Controls {
    /// The texture of a multi-texture file (`None`: the last one, as
    /// `texl render` picks).
    pub texture: Option<String>,
    /// The built-in scene's object (`DefaultObject::NAMES`).
    pub object: String,
    pub view: View,
    /// `draft`, `good` or `best`.
    pub quality: String,
    pub time: f32,
    /// Parameter values by name: numbers, booleans or arrays of numbers.
    pub parameters: BTreeMap<String, serde_json::Value>,
}

/// A pushed frame, kept so the save button writes what the page shows.
#[derive(Clone, Debug)]
pub struct Frame {
    pub image: Image,
    pub controls: Controls,
    pub samples_per_pixel: u32,
    /// True for the last pass (the chosen quality).
    pub refined: bool,
}

/// The scene and settings of the last lit frame, full size: what the pixel
/// probe traces (the slice view has none).
#[derive(Clone)]
pub struct ProbeTarget {
    pub scene: Arc<Scene>,
    pub options: RenderOptions,
}

/// What makes the session render again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderRequest {
    /// The script, an import or the scene was saved: compile again.
    FilesChanged,
    /// The controls changed: specialise and render again.
    ControlsChanged,
}

/// The session's queue. Sending cancels the render in flight. One lock
/// covers queueing and setting the flag on one side and arming a fresh flag
/// and draining the queue on the other, so a request is either drained
/// before a render starts or left queued with that render cancelled.
pub struct RenderRequests {
    queue: Mutex<(Sender<RenderRequest>, Arc<AtomicBool>)>,
}

impl RenderRequests {
    pub fn new() -> (Self, Receiver<RenderRequest>) {
        let (sender, receiver) = std::sync::mpsc::channel();
        let requests = Self {
            queue: Mutex::new((sender, Arc::new(AtomicBool::new(false)))),
        };
        (requests, receiver)
    }

    pub fn send(&self, request: RenderRequest) {
        if let Ok(queue) = self.queue.lock() {
            let _ = queue.0.send(request);
            queue.1.store(true, Ordering::Relaxed);
        }
    }

    /// A fresh cancel flag for the next render, and every request queued
    /// now (`receiver` is the one [`Self::new`] returned).
    pub fn arm(&self, receiver: &Receiver<RenderRequest>) -> (Arc<AtomicBool>, Vec<RenderRequest>) {
        let flag = Arc::new(AtomicBool::new(false));
        let mut drained = Vec::new();
        if let Ok(mut queue) = self.queue.lock() {
            queue.1 = Arc::clone(&flag);
            drained.extend(receiver.try_iter());
        }
        (flag, drained)
    }
}

/// Most pages a preview serves at once; each holds one event stream.
pub const MAX_EVENT_STREAMS: usize = 16;

/// Server-sent events to every open page. The latest frame and the latest
/// diagnostics are kept and sent to a page when it connects.
#[derive(Default)]
pub struct PageEvents {
    streams: Mutex<Vec<SyncSender<Arc<str>>>>,
    latest_frame: Mutex<Option<Arc<str>>>,
    latest_diagnostics: Mutex<Option<Arc<str>>>,
}

impl PageEvents {
    /// A new page's stream, primed with the current frame and diagnostics;
    /// `None` when too many are open.
    pub fn subscribe(&self) -> Option<Receiver<Arc<str>>> {
        let mut streams = self.streams.lock().ok()?;
        streams.retain(|stream| stream.try_send(Arc::from(": keep-alive\n\n")).is_ok());
        if streams.len() >= MAX_EVENT_STREAMS {
            return None;
        }
        // Frames are large: a slow page drops them rather than queueing.
        let (sender, receiver) = std::sync::mpsc::sync_channel(8);
        for kept in [&self.latest_frame, &self.latest_diagnostics] {
            if let Some(event) = kept.lock().ok().and_then(|kept| kept.clone()) {
                let _ = sender.try_send(event);
            }
        }
        streams.push(sender);
        Some(receiver)
    }

    /// Sends `data` (one line of JSON) as event `name` to every page.
    pub fn publish(&self, name: &str, data: &str) {
        let event: Arc<str> = Arc::from(format!("event: {name}\ndata: {data}\n\n"));
        let kept = match name {
            "frame" => Some(&self.latest_frame),
            "diagnostics" => Some(&self.latest_diagnostics),
            _ => None,
        };
        if let Some(kept) = kept.and_then(|kept| kept.lock().ok()).as_mut() {
            **kept = Some(Arc::clone(&event));
        }
        if name == "frame" {
            // A new frame means the diagnostics shown were resolved.
            if let Ok(mut diagnostics) = self.latest_diagnostics.lock() {
                *diagnostics = None;
            }
        }
        if let Ok(mut streams) = self.streams.lock() {
            streams.retain(|stream| {
                !matches!(
                    stream.try_send(Arc::clone(&event)),
                    Err(TrySendError::Disconnected(_))
                )
            });
        }
    }
}

/// Everything the handlers and the session share.
pub struct Shared {
    /// The script as given on the command line (diagnostics name it so).
    pub script: PathBuf,
    /// Where saved images go.
    pub script_directory: PathBuf,
    pub scene: Option<PathBuf>,
    /// The preview's image size.
    pub size: (u32, u32),
    /// Host header values accepted besides the loopback names (the
    /// `--listen` address).
    pub extra_hosts: Vec<String>,
    pub controls: Mutex<Controls>,
    /// The last good `texl params --json` document of the script.
    pub params_json: Mutex<Option<String>>,
    /// The texture names of the last good compile.
    pub texture_names: Mutex<Vec<String>>,
    pub last_frame: Mutex<Option<Frame>>,
    pub probe_target: Mutex<Option<ProbeTarget>>,
    pub events: PageEvents,
    pub requests: RenderRequests,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_drained_when_arming_does_not_cancel_the_render_it_starts() {
        let (requests, receiver) = RenderRequests::new();
        requests.send(RenderRequest::FilesChanged);
        requests.send(RenderRequest::ControlsChanged);
        assert_eq!(receiver.recv(), Ok(RenderRequest::FilesChanged));
        let (flag, queued) = requests.arm(&receiver);
        assert_eq!(queued, vec![RenderRequest::ControlsChanged]);
        assert!(!flag.load(Ordering::Relaxed));
        // One sent after arming cancels that render and stays queued.
        requests.send(RenderRequest::ControlsChanged);
        assert!(flag.load(Ordering::Relaxed));
        assert_eq!(receiver.try_recv(), Ok(RenderRequest::ControlsChanged));
    }

    /// Many senders racing the session: whenever a render's flag is set,
    /// the request that set it is still queued (so the session renders
    /// again instead of leaving a cancelled render as the last word).
    #[test]
    fn a_cancelled_render_always_leaves_its_request_queued() {
        let (requests, receiver) = RenderRequests::new();
        let requests = Arc::new(requests);
        let senders: Vec<_> = (0..3)
            .map(|_| {
                let requests = Arc::clone(&requests);
                std::thread::spawn(move || {
                    for _ in 0..2000 {
                        requests.send(RenderRequest::ControlsChanged);
                        std::thread::yield_now();
                    }
                })
            })
            .collect();
        let mut received = 0;
        while received < 6000 {
            let Ok(_) = receiver.recv() else { break };
            received += 1;
            let (flag, queued) = requests.arm(&receiver);
            received += queued.len();
            std::thread::yield_now();
            if flag.load(Ordering::Relaxed) {
                let pending = receiver.try_recv();
                assert!(pending.is_ok(), "cancelled with nothing queued");
                received += 1;
            }
        }
        for sender in senders {
            sender.join().unwrap();
        }
        assert_eq!(received, 6000);
    }
}
