fn main() {
    let seed: u64 = std::env::args().nth(1).unwrap().parse().unwrap();
    print!("{}", flexloop_testkit::random_mechanism(seed));
}
