//! A small SVG line-chart writer for the command: log or linear axes, several series per
//! panel, panels side by side. Plain text output, no fonts or system libraries needed.

use std::fmt::Write as _;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// A solid polyline.
    Line,
    /// A dashed polyline.
    Dashed,
    /// Circles at the points.
    Markers,
    /// A polyline with circles at the points.
    LineMarkers,
}

/// One named set of points.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    pub color: &'static str,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style, color: &'static str) -> Self {
        Self {
            name: name.into(),
            points,
            style,
            color,
        }
    }
}

/// One chart panel.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
}

pub const COLORS: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

const W: f64 = 560.0;
const H: f64 = 420.0;
const LEFT: f64 = 78.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 58.0;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
}

impl Axis {
    fn new(values: impl Iterator<Item = f64>, log: bool) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            let v = if log {
                if v > 0.0 { v.log10() } else { continue }
            } else {
                v
            };
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        if hi - lo < 1e-12 * lo.abs().max(1e-300) {
            let pad = if log { 0.5 } else { 0.5 * lo.abs().max(1e-300) };
            (lo, hi) = (lo - pad, hi + pad);
        }
        if log {
            (lo, hi) = (lo.floor(), hi.ceil());
        } else {
            let pad = 0.04 * (hi - lo);
            (lo, hi) = (lo - pad, hi + pad);
        }
        Self { lo, hi, log }
    }

    /// Position in [0, 1] of a data value, None where it cannot be drawn.
    fn frac(&self, v: f64) -> Option<f64> {
        let v = if self.log {
            if v > 0.0 { v.log10() } else { return None }
        } else {
            v
        };
        v.is_finite().then(|| (v - self.lo) / (self.hi - self.lo))
    }

    /// Tick positions (data values) and labels.
    fn ticks(&self) -> Vec<(f64, String)> {
        if self.log {
            let span = (self.hi - self.lo).round() as i64;
            let every = (span / 8 + 1).max(1);
            (self.lo as i64..=self.hi as i64)
                .filter(|e| (e - self.lo as i64) % every == 0)
                .map(|e| (10f64.powi(e as i32), format!("1e{e}")))
                .collect()
        } else {
            let raw = (self.hi - self.lo) / 6.0;
            let mag = 10f64.powf(raw.log10().floor());
            let step = [1.0, 2.0, 5.0, 10.0]
                .iter()
                .map(|m| m * mag)
                .find(|s| *s >= raw)
                .unwrap_or(10.0 * mag);
            let mut t = (self.lo / step).ceil() * step;
            let mut out = Vec::new();
            while t <= self.hi + 1e-9 * step {
                // Snap to the tick grid (and turn -0 into 0) before printing.
                let t_grid = (t / step).round() * step + 0.0;
                let label = if (1e-2..1e4).contains(&step) {
                    format!("{t_grid}")
                } else {
                    format!("{t:.1e}")
                };
                let label = if label.len() > 8 {
                    format!("{t:.2e}")
                } else {
                    label
                };
                out.push((t, label));
                t += step;
            }
            out
        }
    }
}

fn panel_svg(out: &mut String, p: &Panel, ox: f64) {
    let xa = Axis::new(
        p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)),
        p.log_x,
    );
    let ya = Axis::new(
        p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1)),
        p.log_y,
    );
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let px = |f: f64| ox + LEFT + f * pw;
    let py = |f: f64| TOP + (1.0 - f) * ph;
    let _ = writeln!(
        out,
        r#"<text x="{}" y="22" font-size="15" text-anchor="middle" font-family="sans-serif">{}</text>"#,
        ox + LEFT + pw / 2.0,
        escape(&p.title)
    );
    let _ = writeln!(
        out,
        r##"<rect x="{}" y="{TOP}" width="{pw}" height="{ph}" fill="none" stroke="#333"/>"##,
        ox + LEFT
    );
    for (v, label) in xa.ticks() {
        if let Some(f) = xa.frac(v) {
            let x = px(f);
            let _ = writeln!(
                out,
                r##"<line x1="{x}" y1="{TOP}" x2="{x}" y2="{}" stroke="#ddd"/>"##,
                TOP + ph
            );
            let _ = writeln!(
                out,
                r#"<text x="{x}" y="{}" font-size="11" text-anchor="middle" font-family="sans-serif">{label}</text>"#,
                TOP + ph + 16.0
            );
        }
    }
    for (v, label) in ya.ticks() {
        if let Some(f) = ya.frac(v) {
            let y = py(f);
            let _ = writeln!(
                out,
                r##"<line x1="{}" y1="{y}" x2="{}" y2="{y}" stroke="#ddd"/>"##,
                ox + LEFT,
                ox + LEFT + pw
            );
            let _ = writeln!(
                out,
                r#"<text x="{}" y="{}" font-size="11" text-anchor="end" font-family="sans-serif">{label}</text>"#,
                ox + LEFT - 5.0,
                y + 4.0
            );
        }
    }
    let _ = writeln!(
        out,
        r#"<text x="{}" y="{}" font-size="13" text-anchor="middle" font-family="sans-serif">{}</text>"#,
        ox + LEFT + pw / 2.0,
        H - 14.0,
        escape(&p.x_label)
    );
    let _ = writeln!(
        out,
        r#"<text x="{}" y="{}" font-size="13" text-anchor="middle" font-family="sans-serif" transform="rotate(-90 {} {})">{}</text>"#,
        ox + 16.0,
        TOP + ph / 2.0,
        ox + 16.0,
        TOP + ph / 2.0,
        escape(&p.y_label)
    );
    for s in &p.series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter_map(|&(x, y)| {
                Some((
                    px(xa.frac(x)?.clamp(-0.02, 1.02)),
                    py(ya.frac(y)?.clamp(-0.02, 1.02)),
                ))
            })
            .collect();
        if matches!(s.style, Style::Line | Style::Dashed | Style::LineMarkers) && pts.len() > 1 {
            let dash = if s.style == Style::Dashed {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            };
            let mut path = String::new();
            for (x, y) in &pts {
                let _ = write!(path, "{x:.2},{y:.2} ");
            }
            let _ = writeln!(
                out,
                r#"<polyline points="{path}" fill="none" stroke="{}" stroke-width="1.8"{dash}/>"#,
                s.color
            );
        }
        if matches!(s.style, Style::Markers | Style::LineMarkers) {
            for (x, y) in &pts {
                let _ = writeln!(
                    out,
                    r#"<circle cx="{x:.2}" cy="{y:.2}" r="3" fill="none" stroke="{}" stroke-width="1.4"/>"#,
                    s.color
                );
            }
        }
    }
    for (k, s) in p.series.iter().enumerate() {
        let y = TOP + 14.0 + 15.0 * k as f64;
        let x = ox + LEFT + 10.0;
        let dash = if s.style == Style::Dashed {
            r#" stroke-dasharray="6 4""#
        } else {
            ""
        };
        let _ = writeln!(
            out,
            r#"<line x1="{x}" y1="{y}" x2="{}" y2="{y}" stroke="{}" stroke-width="2"{dash}/>"#,
            x + 22.0,
            s.color
        );
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" font-size="11" font-family="sans-serif">{}</text>"#,
            x + 27.0,
            y + 4.0,
            escape(&s.name)
        );
    }
}

/// Renders panels side by side into one SVG document.
pub fn render(panels: &[Panel]) -> String {
    let width = W * panels.len() as f64;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{H}" viewBox="0 0 {width} {H}">"#
    );
    let _ = writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#);
    for (i, p) in panels.iter().enumerate() {
        panel_svg(&mut out, p, W * i as f64);
    }
    out.push_str("</svg>\n");
    out
}
