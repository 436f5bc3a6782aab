//! Timing and CSV helpers of the work-precision study.

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

/// Median wall time in s of `reps` runs of `f`, its result passed through `black_box`.
pub fn median_time<R>(reps: usize, mut f: impl FnMut() -> R) -> f64 {
    let mut times: Vec<f64> = (0..reps.max(1))
        .map(|_| {
            let start = Instant::now();
            black_box(f());
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// A CSV table built in memory and written at once.
pub struct Csv {
    text: String,
}

impl Csv {
    pub fn new(header: &str) -> Self {
        Self {
            text: format!("{header}\n"),
        }
    }
    pub fn row(&mut self, cells: &[String]) {
        let _ = writeln!(self.text, "{}", cells.join(","));
    }
    pub fn write(&self, path: &Path) -> anyhow::Result<()> {
        crate::paths::write_atomic(path, self.text.as_bytes())
    }
}

/// `format!("{:e}")` with 6 significant digits, for CSV cells.
pub fn e(x: f64) -> String {
    format!("{x:.6e}")
}

/// Stacks SVG documents (each from `chart::render`) vertically into one.
pub fn stack(rows: &[String]) -> String {
    let mut y = 0.0;
    let mut width: f64 = 0.0;
    let mut body = String::new();
    for svg in rows {
        let attr = |name: &str| -> f64 {
            let key = format!("{name}=\"");
            svg.find(&key)
                .and_then(|i| {
                    let rest = &svg[i + key.len()..];
                    rest[..rest.find('"')?].parse().ok()
                })
                .unwrap_or(0.0)
        };
        let (w, h) = (attr("width"), attr("height"));
        body.push_str(&svg.replacen("<svg ", &format!("<svg x=\"0\" y=\"{y}\" "), 1));
        y += h;
        width = width.max(w);
    }
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{y}\" viewBox=\"0 0 {width} {y}\">\n{body}</svg>\n"
    )
}
