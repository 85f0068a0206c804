//! The `metro` command: the machinery's command line over this crate's
//! experiments.

fn main() {
    std::process::exit(metro::cli::main(metro_experiments::all));
}
