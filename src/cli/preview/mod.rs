//! `texl preview FILE.texl`: a local web page that re-renders the texture
//! on every save of the script, its imports or the scene, with controls
//! generated from the texture's parameters.
//!
//! `state` is what the HTTP side (`server`) and the render thread
//! (`session`) share; `params` builds the parameter document, `save` the
//! save button's files and command line, `probe` the pixel probe's seam;
//! `page/` is the page itself (plain HTML, CSS and JavaScript, embedded).

mod probe;
mod save;
mod server;
mod session;
mod state;

use super::quality_args::QualityArgs;
use super::watcher::{SAVE_QUIET, SourceWatcher};
use clap::Args;
use state::{Controls, PageEvents, RenderRequest, RenderRequests, Shared, View};
use std::collections::BTreeMap;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use texl::render::scene::default_scene::DefaultObject;

/// The preview's default image size: 4:3, small enough that the first
/// pass (a quarter of it per side, one sample) comes back within the latency
/// goal on two cores.
const DEFAULT_SIZE: (u32, u32) = (512, 384);
const DEFAULT_PORT: u16 = 8808;

#[derive(Args, Debug)]
pub struct PreviewArgs {
    /// The texture script to preview (it is watched, with its imports).
    pub file: PathBuf,
    /// Render this scene file (its materials may use the script) instead of
    /// the built-in scene; it is watched too.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The port to serve on (0: any free port; the URL is printed).
    #[arg(long, default_value_t = DEFAULT_PORT)]
    pub port: u16,
    /// Listen on this address instead of 127.0.0.1 (e.g. 0.0.0.0 to be
    /// reachable from other machines: anyone who can reach it can render
    /// and save images next to the script).
    #[arg(long, value_name = "ADDR")]
    pub listen: Option<IpAddr>,
    /// Open the page in the desktop's browser (xdg-open).
    #[arg(long)]
    pub open: bool,
    /// The full image size as WIDTHxHEIGHT (the first pass is a quarter of it per side).
    #[arg(long, value_parser = super::args::parse_size)]
    pub size: Option<(u32, u32)>,
    /// The built-in scene's first object (the page can change it).
    #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(DefaultObject::NAMES))]
    pub object: Option<String>,
    #[command(flatten)]
    pub quality: QualityArgs,
}

pub fn run(args: PreviewArgs) -> ExitCode {
    if !args.file.is_file() {
        eprintln!("error: {}: no such file", args.file.display());
        return ExitCode::from(2);
    }
    if let Some(scene) = &args.scene
        && !scene.is_file()
    {
        eprintln!("error: {}: no such file", scene.display());
        return ExitCode::from(2);
    }
    let size = args.size.unwrap_or(DEFAULT_SIZE);
    if let Err(error) = texl::render::film::validate_image_settings(size.0, size.1, 1) {
        eprintln!("error: --size: {error}");
        return ExitCode::from(2);
    }
    let address = SocketAddr::new(
        args.listen.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST)),
        args.port,
    );
    if let Some(listen) = args.listen
        && !listen.is_loopback()
    {
        eprintln!(
            "warning: listening on {listen}: anyone who can reach this address can use the preview \
             (render, and save images next to the script)"
        );
    }
    let server = match tiny_http::Server::http(address) {
        Ok(server) => Arc::new(server),
        Err(error) => {
            eprintln!(
                "error: cannot listen on {address}: {error} (try another --port, or --port 0)"
            );
            return ExitCode::from(2);
        }
    };
    let watcher = match SourceWatcher::new() {
        Ok(watcher) => Arc::new(watcher),
        Err(message) => {
            eprintln!("error: {message}");
            return ExitCode::from(2);
        }
    };
    let (requests, receiver) = RenderRequests::new();
    let script_directory = match args.file.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let quality_name = args
        .quality
        .quality
        .map(|preset| format!("{preset:?}").to_ascii_lowercase())
        .unwrap_or_else(|| "good".into());
    let shared = Arc::new(Shared {
        script: args.file.clone(),
        script_directory,
        scene: args.scene.clone(),
        size,
        extra_hosts: args
            .listen
            .filter(|listen| !listen.is_unspecified())
            .map(|listen| listen.to_string())
            .into_iter()
            .collect(),
        controls: Mutex::new(Controls {
            texture: None,
            object: args.object.clone().unwrap_or_else(|| "sphere".into()),
            view: View::Lit,
            quality: quality_name,
            time: 0.0,
            parameters: BTreeMap::new(),
        }),
        params_json: Mutex::new(None),
        texture_names: Mutex::new(Vec::new()),
        last_frame: Mutex::new(None),
        probe_target: Mutex::new(None),
        events: PageEvents::default(),
        requests,
    });
    let url = match server.server_addr().to_ip() {
        Some(bound) if bound.ip().is_unspecified() => {
            format!("http://127.0.0.1:{}/", bound.port())
        }
        Some(bound) => format!("http://{bound}/"),
        None => format!("http://{address}/"),
    };

    shared.requests.send(RenderRequest::FilesChanged);
    {
        let shared = Arc::clone(&shared);
        let watcher = Arc::clone(&watcher);
        let settings = session::SessionSettings {
            quality: args.quality.clone(),
        };
        std::thread::spawn(move || session::run_session(shared, receiver, watcher, settings));
    }
    {
        let shared = Arc::clone(&shared);
        let watcher = Arc::clone(&watcher);
        std::thread::spawn(move || {
            while watcher.next_change(SAVE_QUIET).is_some() {
                shared.requests.send(RenderRequest::FilesChanged);
            }
        });
    }
    println!("texl preview: {url} (Ctrl-C to stop)");
    if args.open
        && let Err(error) = std::process::Command::new("xdg-open").arg(&url).spawn()
    {
        eprintln!("warning: cannot open a browser ({error}); open {url}");
    }
    server::serve(server, shared);
    ExitCode::SUCCESS
}
