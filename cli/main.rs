//! The `metro` command: the machinery's command line over the
//! experiments and the coursework's assignments.

fn main() {
    std::process::exit(metro::cli::main(
        metro_experiments::all,
        metro_assignments::all,
    ));
}
