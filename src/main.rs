//! The `oddrod` command-line tool. It parses arguments, reads and writes files, and
//! reports; the physics lives in the library.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
