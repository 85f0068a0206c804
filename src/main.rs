fn main() {
    std::process::exit(metro::cli::main());
}
