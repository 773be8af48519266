//! Solve an SDPA `.dat-s` file with the per-iteration log: `cargo run -p ipm --example sdpa_verbose -- FILE`.
fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: sdpa_verbose FILE.dat-s");
    let p = ipm::io::sdpa::read_sdpa(std::path::Path::new(&path)).expect("readable SDPA file");
    let st = ipm::Settings {
        verbose: true,
        ..ipm::Settings::default()
    };
    let s = ipm::solve(&p.to_conic(), &st).expect("valid problem");
    println!(
        "{} {:.10} iterations {}",
        s.status, s.info.primal_objective, s.info.iterations
    );
}
