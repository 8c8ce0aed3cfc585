//! `vibrobot serve`: the interactive page (crate `vibrobot-serve`).

use std::net::SocketAddr;
use std::process::Stdio;

use anyhow::Context;

pub fn serve(addr: SocketAddr, open: bool, max_request_s: f64) -> anyhow::Result<()> {
    if !(max_request_s > 0.0 && max_request_s.is_finite()) {
        anyhow::bail!("--max-request-s {max_request_s}: must be a positive number of seconds");
    }
    let limits = vibrobot_serve::Limits { max_request_s, ..vibrobot_serve::Limits::default() };
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the server's runtime")?;
    rt.block_on(vibrobot_serve::serve(addr, limits, |bound| {
        let url = format!("http://{bound}/");
        println!("vibrobot serve: {url} (Ctrl-C stops)");
        if open {
            open_browser(url);
        }
    }))
    .with_context(|| format!("serving on {addr}"))
}

/// Opens `url` with `xdg-open` in a thread of its own; its messages are not shown: where no
/// browser opens, one line says so and gives the address.
fn open_browser(url: String) {
    std::thread::spawn(move || {
        let status = std::process::Command::new("xdg-open")
            .arg(&url)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
        if !status.is_ok_and(|s| s.success()) {
            eprintln!("no browser could be opened: open {url} yourself");
        }
    });
}
