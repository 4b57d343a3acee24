//! The machine a report's timings come from.

use serde::Serialize;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Machine {
    /// CPU model (`/proc/cpuinfo`), or "unknown".
    pub cpu: String,
    /// Hardware threads available to this process.
    pub threads: usize,
    /// Worker threads of the rayon pool the measurements ran on.
    pub rayon_threads: usize,
    pub os: String,
    /// Whether the binary was built with optimizations (timings of a debug build mean little).
    pub optimized: bool,
    /// `/proc/loadavg`'s 1-minute load when the measurement started: other work on a shared
    /// machine inflates the timings, and this says how much was running.
    pub load_average: Option<f64>,
}

impl Machine {
    pub fn this() -> Machine {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split(':').nth(1))
                    .map(|x| x.trim().to_string())
            })
            .unwrap_or_else(|| "unknown".into());
        let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease")
            .map(|s| format!(" {}", s.trim()))
            .unwrap_or_default();
        Machine {
            cpu,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            rayon_threads: rayon::current_num_threads(),
            os: format!("{}{kernel}", std::env::consts::OS),
            optimized: !cfg!(debug_assertions),
            load_average: std::fs::read_to_string("/proc/loadavg")
                .ok()
                .and_then(|s| s.split_whitespace().next()?.parse().ok()),
        }
    }

    /// One line for the report's header.
    pub fn describe(&self) -> String {
        format!(
            "{}, {} hardware threads ({} used), {}, load average {} at the start{}",
            self.cpu,
            self.threads,
            self.rayon_threads,
            self.os,
            self.load_average
                .map_or("unknown".into(), |l| format!("{l:.2}")),
            if self.optimized {
                ""
            } else {
                ", unoptimized build (timings not meaningful)"
            }
        )
    }
}
