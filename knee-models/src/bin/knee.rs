//! The `knee` command: tools for the knee models (`knee geometry fit|path|show`).

#[path = "../cli/mod.rs"]
mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
