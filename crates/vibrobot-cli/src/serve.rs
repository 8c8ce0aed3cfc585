//! `vibrobot serve`: the interactive page (crate `vibrobot-serve`).

use std::net::SocketAddr;

use anyhow::Context;

pub fn serve(addr: SocketAddr, open: bool) -> anyhow::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the server's runtime")?;
    rt.block_on(vibrobot_serve::serve(addr, |bound| {
        let url = format!("http://{bound}/");
        println!("vibrobot serve: {url} (Ctrl-C stops)");
        if open {
            if let Err(e) = std::process::Command::new("xdg-open").arg(&url).spawn() {
                eprintln!("could not open a browser ({e}); open {url} yourself");
            }
        }
    }))
    .with_context(|| format!("serving on {addr}"))
}
