//! `dpna-web`: the desktop application in a browser page. `bash web/build.sh` builds it for
//! `wasm32-unknown-unknown` and writes the static site; the work is in `dpna::app::web`.

fn main() {
    #[cfg(target_arch = "wasm32")]
    dpna::app::web::start();
    #[cfg(not(target_arch = "wasm32"))]
    eprintln!("dpna-web runs in a browser: build it with `bash web/build.sh` (see README.md)");
}
