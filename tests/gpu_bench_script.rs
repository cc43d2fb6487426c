//! scripts/gpu_bench.sh is for numbers from a GPU: on a CPU adapter (lavapipe here, CI's too) it
//! refuses without --allow-cpu, saying why, before it benchmarks anything. (Its --allow-cpu
//! --quick smoke run takes minutes on lavapipe: run by hand, its output is in docs/results.md.)

mod common;

#[test]
fn the_gpu_script_refuses_a_cpu_adapter_without_allow_cpu() {
    let ctx = common::context();
    if ctx.info.device_type != wgpu::DeviceType::Cpu {
        cssm::testing::skip("the adapter is a GPU, so the script would run its whole benchmark");
        return;
    }
    let out = std::env::temp_dir().join("cssm_gpu_bench_refusal.md");
    let run = std::process::Command::new("bash")
        .arg(common::repo().join("scripts/gpu_bench.sh"))
        .args(["--out", out.to_str().unwrap()])
        .env("CSSM_BIN", env!("CARGO_BIN_EXE_cssm"))
        .output()
        .expect("bash runs the script");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        !run.status.success(),
        "the script ran on a CPU adapter: {stderr}"
    );
    assert!(
        stderr.contains("--require-gpu: the adapter is a CPU rasteriser"),
        "it says why: {stderr}"
    );
}
