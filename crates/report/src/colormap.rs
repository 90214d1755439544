//! Colours: the perceptual viridis map (matplotlib's, from a 17-entry table) for values, and a
//! colour-blind-safe qualitative palette (Okabe and Ito) for curves.

use plotters::style::RGBColor;

/// Viridis: (index in matplotlib's 256-entry table, colour) at entries 0, 16, ..., 240, 255.
const VIRIDIS: [(u8, [u8; 3]); 17] = [
    (0, [68, 1, 84]),
    (16, [72, 24, 106]),
    (32, [71, 45, 123]),
    (48, [66, 64, 134]),
    (64, [59, 82, 139]),
    (80, [51, 99, 141]),
    (96, [44, 114, 142]),
    (112, [38, 130, 142]),
    (128, [33, 145, 140]),
    (144, [31, 160, 136]),
    (160, [40, 174, 128]),
    (176, [63, 188, 115]),
    (192, [94, 201, 98]),
    (208, [132, 212, 75]),
    (224, [173, 220, 48]),
    (240, [216, 226, 25]),
    (255, [253, 231, 37]),
];

/// Viridis at `t` in [0, 1] (clamped; NaN gives the low end), linearly interpolated.
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let at = |i: usize| f64::from(VIRIDIS[i].0) / 255.0;
    let i = (1..VIRIDIS.len()).find(|&i| at(i) >= t).unwrap_or(VIRIDIS.len() - 1);
    let ((p0, c0), (p1, c1)) = ((at(i - 1), VIRIDIS[i - 1].1), (at(i), VIRIDIS[i].1));
    let f = (t - p0) / (p1 - p0);
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    RGBColor(mix(c0[0], c1[0]), mix(c0[1], c1[1]), mix(c0[2], c1[2]))
}

/// Okabe-Ito qualitative colours (black, which would hide error bars, last).
const CATEGORY: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
];

/// The `i`-th curve colour, cycling after eight.
pub fn category(i: usize) -> RGBColor {
    CATEGORY[i % CATEGORY.len()]
}

/// A linear map of values in `[lo, hi]` onto viridis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// Value drawn in viridis' darkest colour, in the data's unit.
    pub lo: f64,
    /// Value drawn in viridis' brightest colour, in the data's unit.
    pub hi: f64,
}

impl Scale {
    /// The colour of `v`; values outside the range take the nearest end. `v` must be finite.
    pub fn colour(&self, v: f64) -> RGBColor {
        viridis((v - self.lo) / (self.hi - self.lo))
    }
}

/// Black or white, whichever reads better on `c` (by its relative luminance).
pub(crate) fn text_on(c: RGBColor) -> RGBColor {
    let lum = 0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2);
    if lum > 140.0 {
        RGBColor(0, 0, 0)
    } else {
        RGBColor(255, 255, 255)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_hits_matplotlib_entries_and_clamps() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(128.0 / 255.0), RGBColor(33, 145, 140));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // Halfway between entries 0 and 16: the mean of the two.
        assert_eq!(viridis(8.0 / 255.0), RGBColor(70, 13, 95));
    }

    #[test]
    fn viridis_brightens_monotonically() {
        let lum = |c: RGBColor| 0.2126 * f64::from(c.0) + 0.7152 * f64::from(c.1) + 0.0722 * f64::from(c.2);
        let l: Vec<f64> = (0..=100).map(|i| lum(viridis(f64::from(i) / 100.0))).collect();
        assert!(l.windows(2).all(|w| w[1] >= w[0]), "{l:?}");
    }

    #[test]
    fn scale_and_text_colour() {
        let s = Scale { lo: 10.0, hi: 20.0 };
        assert_eq!(s.colour(10.0), viridis(0.0));
        assert_eq!(s.colour(25.0), viridis(1.0));
        assert_eq!(text_on(viridis(0.0)), RGBColor(255, 255, 255));
        assert_eq!(text_on(viridis(1.0)), RGBColor(0, 0, 0));
        assert_eq!(category(8), category(0));
        assert_ne!(category(0), category(1));
    }
}
