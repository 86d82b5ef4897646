//! `cargo bench`: particle-steps per second of both backends on the shear
//! scene at about 12k and 50k particles (`rbc-sph bench` runs all sizes).

fn main() {
    let gpu = rbc_sph::gpu::GpuContext::new().is_ok();
    match rbc_sph::bench::throughput(&[1, 2], &[1], (true, gpu), &[], None) {
        Ok(rows) => println!(
            "{}",
            serde_json::to_string_pretty(&rows).unwrap_or_default()
        ),
        Err(e) => {
            eprintln!("bench: {e}");
            std::process::exit(1);
        }
    }
}
