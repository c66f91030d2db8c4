//! The one SVG canvas of every picture fixel draws: a [`Frame`] maps world
//! coordinates (y up) to pixels (y down), a [`Canvas`] writes the document.
//!
//! Written by hand rather than with the `svg` crate: that crate stores path
//! numbers as `f32` and formats attributes itself, so coordinates of large
//! parts would lose digits and the pictures could not state their precision;
//! the few elements fixel draws need nothing more than this.

use crate::geom::{P2, Polygon};
use std::fmt::{self, Write};

/// A world-to-pixel map: `px = px0 + (x − x0)·sx`, `py = py0 − (y − y0)·sy`
/// (world y up, SVG y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    x0: f64,
    y0: f64,
    sx: f64,
    sy: f64,
    px0: f64,
    py0: f64,
}

impl Frame {
    /// World x range `[x0, x1]` onto pixels `[left, right]` and world y range
    /// `[y0, y1]` onto `[bottom, top]` (independent scales: a chart).
    pub fn axes(x: [f64; 2], y: [f64; 2], left: f64, right: f64, bottom: f64, top: f64) -> Frame {
        Frame {
            x0: x[0],
            y0: y[0],
            sx: (right - left) / (x[1] - x[0]).max(1e-300),
            sy: (bottom - top) / (y[1] - y[0]).max(1e-300),
            px0: left,
            py0: bottom,
        }
    }

    /// Equal scales: the box `lo..hi` with a margin of `margin` × its larger
    /// side on every side, drawn so that its larger padded side is `size`
    /// pixels. Returns the frame and the canvas width and height.
    pub fn fit(lo: P2, hi: P2, margin: f64, size: f64) -> (Frame, f64, f64) {
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-300);
        let pad = margin * span;
        let s = size / (span + 2.0 * pad);
        let frame = Frame {
            x0: lo[0] - pad,
            y0: hi[1] + pad,
            sx: s,
            sy: s,
            px0: 0.0,
            py0: 0.0,
        };
        let w = (hi[0] - lo[0] + 2.0 * pad) * s;
        let h = (hi[1] - lo[1] + 2.0 * pad) * s;
        (frame, w, h)
    }

    /// Equal scales: the box `lo..hi` as large as it fits in a `w × h` pixel
    /// canvas with `pad` pixels on every side, its lower-left corner at
    /// (`pad`, `h − pad`).
    pub fn fit_in(lo: P2, hi: P2, w: f64, h: f64, pad: f64) -> Frame {
        let s = ((w - 2.0 * pad) / (hi[0] - lo[0]).max(1e-12))
            .min((h - 2.0 * pad) / (hi[1] - lo[1]).max(1e-12));
        Frame {
            x0: lo[0],
            y0: lo[1],
            sx: s,
            sy: s,
            px0: pad,
            py0: h - pad,
        }
    }

    /// Pixel x of world x.
    pub fn x(&self, x: f64) -> f64 {
        self.px0 + (x - self.x0) * self.sx
    }

    /// Pixel y of world y.
    pub fn y(&self, y: f64) -> f64 {
        self.py0 - (y - self.y0) * self.sy
    }

    /// Pixel point of a world point.
    pub fn at(&self, p: P2) -> (f64, f64) {
        (self.x(p[0]), self.y(p[1]))
    }

    /// A world length in pixels (along x).
    pub fn len(&self, l: f64) -> f64 {
        l * self.sx
    }

    /// A polygon with holes as one path (even-odd fill).
    pub fn polygon_with_holes(&self, poly: &Polygon, fill: &str, stroke: &str) -> String {
        let mut d = String::new();
        for ring in std::iter::once(&poly.outer).chain(&poly.holes) {
            for (i, p) in ring.iter().enumerate() {
                let (x, y) = self.at(*p);
                let _ = write!(d, "{}{x:.3},{y:.3} ", if i == 0 { "M" } else { "L" });
            }
            d.push_str("Z ");
        }
        format!(
            "<path d='{}' fill='{fill}' fill-rule='evenodd' stroke='{stroke}' stroke-width='1'/>",
            d.trim_end()
        )
    }

    /// `x,y x,y …` of world points, two decimals: the `points` of a polygon or polyline.
    pub fn points(&self, pts: impl IntoIterator<Item = P2>) -> String {
        let mut s = String::new();
        for (k, p) in pts.into_iter().enumerate() {
            let (x, y) = self.at(p);
            let _ = write!(s, "{}{x:.2},{y:.2}", if k == 0 { "" } else { " " });
        }
        s
    }
}

/// An SVG document of a fixed pixel size on a white background; elements are
/// written into it with `write!` and [`Canvas::finish`] closes it.
#[derive(Clone, Debug)]
pub struct Canvas {
    text: String,
}

impl Canvas {
    /// A `w × h` pixel document with a white background.
    pub fn new(w: f64, h: f64) -> Canvas {
        Canvas {
            text: format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.2} {h:.2}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
            ),
        }
    }

    /// The finished document.
    pub fn finish(mut self) -> String {
        self.text.push_str("</svg>\n");
        self.text
    }
}

impl Write for Canvas {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.text.push_str(s);
        Ok(())
    }
}

/// `s` with the five XML special characters escaped (for text from input files).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The frames put the world box's corners where their docs say.
    #[test]
    fn frames_map_the_corners() {
        let (lo, hi) = ([1.0, 2.0], [5.0, 4.0]);
        let (f, w, h) = Frame::fit(lo, hi, 0.25, 600.0);
        // span 4, pad 1: the padded box is 6 × 4 → 600 × 400 px.
        assert!((w - 600.0).abs() < 1e-9 && (h - 400.0).abs() < 1e-9);
        assert_eq!(f.at([0.0, 5.0]), (0.0, 0.0));
        assert!((f.x(6.0) - 600.0).abs() < 1e-9 && (f.y(1.0) - 400.0).abs() < 1e-9);
        let g = Frame::fit_in(lo, hi, 500.0, 500.0, 50.0);
        assert_eq!(g.at(lo), (50.0, 450.0));
        assert!((g.x(5.0) - 450.0).abs() < 1e-9 && (g.y(4.0) - 250.0).abs() < 1e-9);
        let c = Frame::axes([0.0, 10.0], [0.0, 2.0], 70.0, 700.0, 390.0, 30.0);
        assert_eq!(c.at([0.0, 0.0]), (70.0, 390.0));
        assert!((c.x(10.0) - 700.0).abs() < 1e-9 && (c.y(2.0) - 30.0).abs() < 1e-9);
        assert_eq!(f.points([[0.0, 5.0], [1.0, 5.0]]), "0.00,0.00 100.00,0.00");
    }

    #[test]
    fn canvas_is_one_document_and_text_is_escaped() {
        let mut c = Canvas::new(10.0, 20.0);
        let _ = write!(c, "<text>{}</text>", escape("a<b & 'c'"));
        let s = c.finish();
        assert!(s.starts_with("<svg ") && s.ends_with("</svg>\n"));
        assert_eq!(s.matches("<svg").count(), 1);
        assert!(s.contains("<text>a&lt;b &amp; &apos;c&apos;</text>"));
    }
}
