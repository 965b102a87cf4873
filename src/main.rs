fn main() {
    std::process::exit(oprc::cli::main());
}
