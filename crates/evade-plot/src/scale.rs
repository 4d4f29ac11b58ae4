//! Ranges, ticks, number formatting and the data-to-pixel mapping.

/// A running min/max over finite values.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Extent {
    pub lo: f64,
    pub hi: f64,
}

impl Extent {
    pub fn empty() -> Extent {
        Extent {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.lo > self.hi
    }

    pub fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }

    pub fn add_range(&mut self, r: Option<(f64, f64)>) {
        if let Some((a, b)) = r {
            self.add(a);
            self.add(b);
        }
    }

    /// The range, padded by `frac` of its span on each side; a flat or empty
    /// extent becomes a unit-sized window around its value (or `[0, 1]`).
    pub fn padded(&self, frac: f64) -> (f64, f64) {
        if self.is_empty() {
            return (0.0, 1.0);
        }
        let span = self.hi - self.lo;
        if !(span.is_finite()) {
            return (f64::MIN / 4.0, f64::MAX / 4.0);
        }
        let (lo, hi) = if span <= self.lo.abs().max(self.hi.abs()) * 1e-12 || span == 0.0 {
            let mid = 0.5 * (self.lo + self.hi);
            let half = if mid == 0.0 { 1.0 } else { mid.abs() * 0.1 };
            (mid - half, mid + half)
        } else {
            (self.lo - span * frac, self.hi + span * frac)
        };
        sanitize_range(lo, hi)
    }
}

/// Orders a user-given range and makes it non-empty and finite.
pub(crate) fn sanitize_range(a: f64, b: f64) -> (f64, f64) {
    let (mut lo, mut hi) = if a <= b { (a, b) } else { (b, a) };
    if !lo.is_finite() || !hi.is_finite() {
        let mut e = Extent::empty();
        e.add(lo);
        e.add(hi);
        if e.is_empty() {
            return (0.0, 1.0);
        }
        lo = e.lo;
        hi = e.hi;
    }
    if hi - lo <= hi.abs().max(lo.abs()) * 1e-12 || hi == lo {
        let mid = 0.5 * (lo + hi);
        let half = if mid == 0.0 { 1.0 } else { mid.abs() * 0.1 };
        return (mid - half, mid + half);
    }
    (lo, hi)
}

/// "Nice" tick values inside `[lo, hi]`, about `target` of them, and the step.
pub(crate) fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let target = target.max(2) as f64;
    let span = hi - lo;
    if !(span.is_finite()) || span <= 0.0 {
        return (vec![lo], 1.0);
    }
    let raw = span / target;
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let step = if norm < 1.5 {
        1.0
    } else if norm < 2.25 {
        2.0
    } else if norm < 3.5 {
        2.5
    } else if norm < 7.5 {
        5.0
    } else {
        10.0
    } * mag;
    let first = (lo / step - 1e-9).ceil();
    let mut ticks = Vec::new();
    let mut k = first;
    while ticks.len() < 100 {
        let v = k * step;
        if v > hi + step * 1e-9 {
            break;
        }
        // Snap values that should be zero.
        ticks.push(if v.abs() < step * 1e-9 { 0.0 } else { v });
        k += 1.0;
    }
    (ticks, step)
}

/// Formats tick values consistently for a given step.
pub(crate) fn tick_formatter(ticks: &[f64], step: f64) -> impl Fn(f64) -> String {
    let max_abs = ticks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let sci = max_abs >= 1e6 || (max_abs > 0.0 && max_abs < 1e-3);
    let decimals = if step > 0.0 && step.is_finite() {
        let d = -(step.log10().floor()) as i64;
        // 2.5 × 10^k needs one more digit than 10^k.
        let extra = if ((step / 10f64.powi(-d as i32)) - 2.5).abs() < 1e-6 {
            1
        } else {
            0
        };
        (d + extra).clamp(0, 12) as usize
    } else {
        0
    };
    move |v: f64| {
        if sci {
            format_sci(v, 2)
        } else {
            let s = format!("{:.*}", decimals, v);
            strip_neg_zero(s)
        }
    }
}

fn strip_neg_zero(s: String) -> String {
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s.replace('-', "\u{2212}")
    }
}

fn format_sci(v: f64, sig: usize) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let s = format!("{:.*e}", sig.saturating_sub(1), v);
    // "1.5e3" -> "1.5e3", keep compact; use a real minus sign.
    s.replace('-', "\u{2212}")
}

/// Formats a value with `sig` significant digits, compactly.
pub(crate) fn format_sig(v: f64, sig: usize) -> String {
    if v.is_nan() {
        return "n/a".into();
    }
    if v.is_infinite() {
        return if v > 0.0 {
            "\u{221e}"
        } else {
            "\u{2212}\u{221e}"
        }
        .into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let sig = sig.max(1);
    let mag = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        return format_sci(v, sig);
    }
    let decimals = (sig as i32 - 1 - mag).max(0) as usize;
    strip_neg_zero(format!("{:.*}", decimals, v))
}

/// A rectangle in canvas pixels: `x0 <= x < x1`, `y0 <= y < y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PixelRect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

impl PixelRect {
    pub fn width(&self) -> i32 {
        (self.x1 - self.x0).max(0)
    }

    pub fn height(&self) -> i32 {
        (self.y1 - self.y0).max(0)
    }
}

/// The internal data-to-pixel mapping of a panel, in canvas pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Mapping {
    pub plot: PixelRect,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
}

impl Mapping {
    pub fn x_scale(&self) -> f64 {
        self.plot.width() as f64 / (self.x_range.1 - self.x_range.0)
    }

    pub fn y_scale(&self) -> f64 {
        self.plot.height() as f64 / (self.y_range.1 - self.y_range.0)
    }

    /// The canvas pixel of a data point (fractional; y grows downwards).
    pub fn to_pixel(self, x: f64, y: f64) -> (f64, f64) {
        (
            self.plot.x0 as f64 + (x - self.x_range.0) * self.x_scale(),
            self.plot.y1 as f64 - (y - self.y_range.0) * self.y_scale(),
        )
    }
}

/// The mapping of a 2D panel from data units to output pixels of the whole
/// figure (fractional pixels; y grows downwards).
///
/// The plot area spans `left..right` × `top..bottom`; data `x_range.0` maps
/// to `left` and `x_range.1` to `right`, `y_range.0` to `bottom` and
/// `y_range.1` to `top`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Left edge of the plot area.
    pub left: f64,
    /// Top edge of the plot area.
    pub top: f64,
    /// Right edge of the plot area.
    pub right: f64,
    /// Bottom edge of the plot area.
    pub bottom: f64,
    /// The data range along x.
    pub x_range: (f64, f64),
    /// The data range along y.
    pub y_range: (f64, f64),
}

impl Frame {
    pub(crate) fn from_mapping(m: &Mapping, offset: (i32, i32), ss: f64) -> Frame {
        Frame {
            left: (m.plot.x0 + offset.0) as f64 / ss,
            top: (m.plot.y0 + offset.1) as f64 / ss,
            right: (m.plot.x1 + offset.0) as f64 / ss,
            bottom: (m.plot.y1 + offset.1) as f64 / ss,
            x_range: m.x_range,
            y_range: m.y_range,
        }
    }

    /// Output pixels per data unit along x.
    pub fn x_scale(&self) -> f64 {
        (self.right - self.left) / (self.x_range.1 - self.x_range.0)
    }

    /// Output pixels per data unit along y.
    pub fn y_scale(&self) -> f64 {
        (self.bottom - self.top) / (self.y_range.1 - self.y_range.0)
    }

    /// The output pixel of a data point.
    pub fn to_pixel(self, x: f64, y: f64) -> (f64, f64) {
        (
            self.left + (x - self.x_range.0) * self.x_scale(),
            self.bottom - (y - self.y_range.0) * self.y_scale(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice() {
        let (t, s) = nice_ticks(0.0, 30.0, 6);
        assert_eq!(s, 5.0);
        assert_eq!(t, vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]);
        let (t, _) = nice_ticks(-1.0, 1.0, 4);
        assert!(t.contains(&0.0));
    }

    #[test]
    fn formatting() {
        let (t, s) = nice_ticks(0.0, 1.0, 4);
        let f = tick_formatter(&t, s);
        assert_eq!(f(0.25), "0.25");
        assert_eq!(format_sig(1234.7, 3), "1235");
        assert_eq!(format_sig(0.012345, 3), "0.0123");
        assert_eq!(format_sig(-2.0, 3), "\u{2212}2.00");
        assert_eq!(format_sig(f64::INFINITY, 3), "\u{221e}");
    }

    #[test]
    fn degenerate_ranges_are_padded() {
        let mut e = Extent::empty();
        assert_eq!(e.padded(0.05), (0.0, 1.0));
        e.add(5.0);
        let (lo, hi) = e.padded(0.05);
        assert!(lo < 5.0 && hi > 5.0);
        e.add(f64::NAN);
        e.add(f64::INFINITY);
        assert_eq!(e.hi, 5.0);
        assert_eq!(sanitize_range(3.0, 3.0), (2.7, 3.3));
        assert_eq!(sanitize_range(f64::NAN, f64::NAN), (0.0, 1.0));
    }
}
