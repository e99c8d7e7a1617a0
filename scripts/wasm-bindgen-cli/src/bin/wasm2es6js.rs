//! `wasm2es6js`: the CLI crate's converter, unchanged.
fn main() -> anyhow::Result<()> {
    env_logger::init();
    wasm_bindgen_cli::wasm2es6js::run_cli_with_args(std::env::args_os())
}
