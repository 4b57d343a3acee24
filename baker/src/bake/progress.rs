//! Progress bar with ETA for long bakes (indicatif; drawn only when stderr is a terminal, so
//! CI logs and pipes stay clean).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// One bar over the materials of a bake.
pub struct Progress(Option<ProgressBar>);

impl Progress {
    pub fn new(enabled: bool, materials: usize) -> Progress {
        if !enabled {
            return Progress(None);
        }
        let bar =
            ProgressBar::with_draw_target(Some(materials as u64), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} materials, ETA {eta}: {msg}",
        ) {
            bar.set_style(style);
        }
        bar.enable_steady_tick(std::time::Duration::from_millis(200));
        Progress(Some(bar))
    }
    pub fn start(&self, name: &str) {
        if let Some(b) = &self.0 {
            b.set_message(name.to_string());
        }
    }
    pub fn finish_one(&self) {
        if let Some(b) = &self.0 {
            b.inc(1);
        }
    }
    pub fn done(&self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}
