//! `dgpmp2 run` under load (`live::runner` in this process, the companion boat a `dgpmp2 boat`
//! process, on loopback UDP): the WAM-V with D-GPMP2-COLREGs among 50 live AIS targets (20 × 6 m,
//! 2–6 m/s, on random courses 0.5–2.5 km around its route, each reporting every 2 s), fixes at
//! 10 Hz, replans at 10 Hz:
//!
//! - latency: 30 s at real time; the time from a fix's arrival to the autopilot order made from it
//!   (p50, p99, max), and the replans' (run with `-- latency`);
//! - soak: one simulated hour at 30× real time (two minutes); the process's resident memory after
//!   the first minute and at the end, the tracks held, and the same latencies (`-- soak`).
//!
//! `cargo bench --bench live` runs both; medians and quantiles are printed with the reference
//! workload's time (`benches/timing`: this machine's speed drifts up to 2x).

mod timing;

use std::net::UdpSocket;
use std::time::Instant;

use live::config::LiveMission;
use live::runner::{RunOptions, RunSummary};

fn free_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0").and_then(|s| s.local_addr()).map(|a| a.port()).expect("a free port")
}

/// A 10 km open-water route north with `n` targets around it (seeded).
fn scenario(n: usize) -> String {
    let mut rng = 0x9E37_79B9_7F4A_7C15u64;
    let mut uniform = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut s = String::from(
        "name = \"fifty targets\"\n[map]\nwidth_m = 10000.0\nheight_m = 10000.0\ncell_m = 20.0\n\
         origin_x_m = -5000.0\norigin_y_m = -5000.0\n[start]\nx_m = 0.0\ny_m = -4800.0\nvy_mps = 1.9\n\
         [goal]\nx_m = 0.0\ny_m = 4800.0\nvy_mps = 1.9\n[planner]\ntotal_time_s = 5050.0\nintervals = 40\n",
    );
    for _ in 0..n {
        let (bearing, range) = (uniform() * std::f64::consts::TAU, 500.0 + 2000.0 * uniform());
        let (x, y) = (range * bearing.sin(), -4300.0 + range * bearing.cos());
        let (speed, course) = (2.0 + 4.0 * uniform(), 360.0 * uniform());
        s += &format!(
            "[[targets]]\nx_m = {x:.1}\ny_m = {y:.1}\nspeed_mps = {speed:.2}\ncourse_deg = {course:.1}\nlength_m = 20.0\nwidth_m = 6.0\n"
        );
    }
    s
}

fn rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn quantiles(v: &[f64]) -> (f64, f64, f64) {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let q = |p: f64| s.get(((s.len() as f64 - 1.0) * p).round() as usize).copied().unwrap_or(f64::NAN);
    (q(0.5), q(0.99), s.last().copied().unwrap_or(f64::NAN))
}

/// The planner here, the boat a `dgpmp2 boat` process (so the memory measured is the planner's).
fn fly(time_scale: f64, mission_s: f64, watch_memory: bool) -> (RunSummary, Option<(u64, u64)>) {
    let dir = std::env::temp_dir().join(format!("dgpmp2-live-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    std::fs::write(dir.join("fifty.toml"), scenario(50)).expect("the scenario");
    let (nmea, orders) = (free_port(), free_port());
    let text = format!(
        "scenario = \"fifty.toml\"\nhull = \"wamv\"\ncolregs = true\nreplan_hz = 10.0\norder_hz = 10.0\n\
         [input]\nnmea = [\"udp://127.0.0.1:{nmea}\"]\n[output]\nautopilot = \"udp://127.0.0.1:{orders}\"\n"
    );
    std::fs::write(dir.join("mission.toml"), &text).expect("the mission file");
    let m = LiveMission::from_toml(&text, &dir).expect("a mission file");
    let mut boat = std::process::Command::new(env!("CARGO_BIN_EXE_dgpmp2"))
        .arg("boat")
        .arg(dir.join("mission.toml"))
        .args(["--time-scale", &time_scale.to_string(), "--max-time", &(mission_s + 5.0).to_string()])
        .args(["--fix-hz", "10"])
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("dgpmp2 boat starts");
    // the resident memory once the picture is full (a simulated minute in) and at the end
    let memory = watch_memory.then(|| {
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(70.0 / time_scale));
            rss_kib()
        })
    });
    let options = RunOptions { time_scale, max_time_s: Some(mission_s), first_fix_timeout_s: 30.0 };
    let summary = live::runner::run(&m, &options, &mut std::io::sink()).expect("the planner runs");
    let at_end = rss_kib();
    let _ = boat.kill();
    let _ = boat.wait();
    let at_minute = memory.and_then(|h| h.join().ok().flatten());
    let _ = std::fs::remove_dir_all(&dir);
    (summary, at_minute.zip(at_end))
}

fn report(name: &str, s: &RunSummary) {
    let (o50, o99, omax) = quantiles(&s.order_latency_ms);
    let (r50, r99, rmax) = quantiles(&s.replan_latency_ms);
    println!(
        "{name}: {:.0} s, {} orders: fix to order p50 {o50:.2} ms, p99 {o99:.2} ms, max {omax:.2} ms; \
         {} replans p50 {r50:.2} ms, p99 {r99:.2} ms, max {rmax:.2} ms; {} lines ({} dropped), \
         {} AIS positions, {} failed replans",
        s.time_s,
        s.order_latency_ms.len(),
        s.replans,
        s.lines.0,
        s.lines.1,
        s.tracker.positions,
        s.failed_replans,
    );
}

fn main() {
    let which: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    let wants = |w: &str| which.is_empty() || which.iter().any(|a| a == w);
    let reference = timing::median_ms(timing::reference_workload, 21);
    println!("reference workload: {reference:.2} ms");
    if wants("latency") {
        let t = Instant::now();
        let (s, _) = fly(1.0, 30.0, false);
        report("latency, 50 targets, real time", &s);
        println!("  ({:.1} s wall)", t.elapsed().as_secs_f64());
    }
    if wants("soak") {
        let t = Instant::now();
        let (s, memory) = fly(30.0, 3600.0, true);
        report("soak, one simulated hour at 30x", &s);
        if let Some((minute, end)) = memory {
            println!(
                "  resident memory: {minute} KiB after a minute, {end} KiB at the end ({:+} KiB)",
                end as i64 - minute as i64
            );
        }
        println!("  ({:.1} s wall)", t.elapsed().as_secs_f64());
    }
}
