//! Axis tick placement ("nice" 1-2-5 steps, decades on log axes) and number
//! formatting for tick labels.

/// `m * 10^e` as the f64 nearest to that decimal number (so `0.1 * 3` comes
/// out as `0.3`, not `0.30000000000000004`).
fn decimal(m: i64, e: i32) -> f64 {
    format!("{m}e{e}").parse().unwrap_or(f64::NAN)
}

/// A "nice" step (1, 2 or 5 times a power of ten) that divides `span` into
/// about `target` intervals. Returns NaN for a non-finite or non-positive
/// span.
pub fn nice_step(span: f64, target: usize) -> f64 {
    match nice_step_parts(span, target) {
        (0, _) => f64::NAN,
        (m, e) => decimal(m, e),
    }
}

fn nice_step_parts(span: f64, target: usize) -> (i64, i32) {
    if !(span.is_finite() && span > 0.0) {
        return (0, 0);
    }
    let raw = span / target.clamp(1, 100) as f64;
    let mut e = raw.log10().floor() as i32;
    let norm = raw / 10f64.powi(e);
    let m = if norm < 1.5 {
        1
    } else if norm < 3.0 {
        2
    } else if norm < 7.0 {
        5
    } else {
        e += 1;
        1
    };
    (m, e)
}

/// Tick positions at multiples of a nice step (see [`nice_step`]) inside
/// `[min, max]`, aiming at about `target` intervals.
///
/// Returns an empty vector when the range is not finite or `min >= max`.
///
/// ```
/// use sph_io::image::nice_ticks;
/// assert_eq!(nice_ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
/// assert_eq!(nice_ticks(0.013, 0.057, 5), vec![0.02, 0.03, 0.04, 0.05]);
/// ```
pub fn nice_ticks(min: f64, max: f64, target: usize) -> Vec<f64> {
    nice_ticks_with_step(min, max, target).0
}

/// Ticks and the step between them.
pub(crate) fn nice_ticks_with_step(min: f64, max: f64, target: usize) -> (Vec<f64>, f64) {
    if !(min.is_finite() && max.is_finite() && min < max) {
        return (Vec::new(), f64::NAN);
    }
    let (m, e) = nice_step_parts(max - min, target);
    let step = decimal(m, e);
    if step.is_nan() || step <= 0.0 {
        return (Vec::new(), f64::NAN);
    }
    let tol = 1e-9 * step;
    let k0 = ((min - tol) / step).ceil();
    let k1 = ((max + tol) / step).floor();
    if !(k0.abs() < 1e15 && k1.abs() < 1e15) || k1 - k0 > 1000.0 {
        return (Vec::new(), f64::NAN);
    }
    let ticks = (k0 as i64..=k1 as i64)
        .map(|k| decimal(k * m, e))
        .map(|v| if v == 0.0 { 0.0 } else { v })
        .collect();
    (ticks, step)
}

/// Major ticks for a logarithmic axis over `[min, max]` (both `> 0`):
/// the decades `10^k` inside the range (every 2nd, 3rd, ... decade when
/// there would be more than 10). Ranges that contain fewer than two decades
/// get 1-2-5 ticks, then 1..9 ticks, then linear nice ticks.
///
/// Returns an empty vector for invalid ranges.
///
/// ```
/// use sph_io::image::log_ticks;
/// assert_eq!(log_ticks(1e-3, 1e1), vec![1e-3, 1e-2, 1e-1, 1.0, 10.0]);
/// assert_eq!(log_ticks(2.0, 30.0), vec![2.0, 5.0, 10.0, 20.0]);
/// ```
pub fn log_ticks(min: f64, max: f64) -> Vec<f64> {
    log_ticks_max(min, max, 10).0
}

/// Log ticks with at most `max_count` decades; also returns whether the
/// ticks are (possibly decimated) decades and the decade stride.
pub(crate) fn log_ticks_max(min: f64, max: f64, max_count: usize) -> (Vec<f64>, LogTickKind) {
    if !(min > 0.0 && max > min && max.is_finite()) {
        return (Vec::new(), LogTickKind::Linear);
    }
    let max_count = max_count.clamp(2, 1000);
    let (a, b) = (min.log10(), max.log10());
    let k0 = (a - 1e-9).ceil() as i32;
    let k1 = (b + 1e-9).floor() as i32;
    let n = i64::from(k1) - i64::from(k0) + 1;
    let lo = min * (1.0 - 1e-9);
    let hi = max * (1.0 + 1e-9);
    let with_mantissas = |mantissas: &[i64]| -> Vec<f64> {
        let mut ticks = Vec::new();
        for k in (a.floor() as i32)..=(b.ceil() as i32) {
            for &m in mantissas {
                let v = decimal(m, k);
                if v >= lo && v <= hi {
                    ticks.push(v);
                }
            }
        }
        ticks
    };
    if n == 2 {
        // Only two decades: label 1-2-5 as well when there is room.
        let t = with_mantissas(&[1, 2, 5]);
        if t.len() > 2 && t.len() <= max_count {
            return (t, LogTickKind::Mantissas);
        }
    }
    if n >= 2 {
        let max_count = max_count as i64;
        let stride = ((n + max_count - 1) / max_count).max(1) as i32;
        let mut ks: Vec<i32> = (k0..=k1).filter(|k| k.rem_euclid(stride) == 0).collect();
        if ks.len() < 2 {
            ks = (k0..=k1).step_by(stride as usize).collect();
        }
        let ticks = ks.into_iter().map(|k| decimal(1, k)).collect();
        return (ticks, LogTickKind::Decades { stride });
    }
    // Less than two decades: 1-2-5, then 1..9, then linear ticks, taking
    // the first with at least three ticks (or, failing that, two).
    let candidates = [
        (with_mantissas(&[1, 2, 5]), LogTickKind::Mantissas),
        (
            with_mantissas(&[1, 2, 3, 4, 5, 6, 7, 8, 9]),
            LogTickKind::Mantissas,
        ),
        (nice_ticks(min, max, 3), LogTickKind::Linear),
    ];
    for need in [3, 2] {
        if let Some((t, kind)) = candidates
            .iter()
            .find(|(t, _)| t.len() >= need && t.len() <= max_count.max(3))
        {
            return (t.clone(), *kind);
        }
    }
    (nice_ticks(min, max, 2), LogTickKind::Linear)
}

/// What kind of ticks [`log_ticks_max`] produced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LogTickKind {
    /// Powers of ten, every `stride`-th decade.
    Decades { stride: i32 },
    /// 1-2-5 or 1..9 times powers of ten.
    Mantissas,
    /// Linear nice ticks (very narrow range).
    Linear,
}

/// Minor ticks for a log axis: 2..9 times each decade when the majors are
/// every decade, the skipped decades when they are decimated, and the
/// remaining 1..9 multiples when the majors are 1-2-5 multiples.
pub(crate) fn log_minor_ticks(min: f64, max: f64, kind: LogTickKind, majors: &[f64]) -> Vec<f64> {
    if !(min > 0.0 && max > min && max.is_finite()) {
        return Vec::new();
    }
    let (a, b) = (min.log10().floor() as i32, max.log10().ceil() as i32);
    let inside = |v: f64| v >= min * (1.0 - 1e-9) && v <= max * (1.0 + 1e-9);
    let mut out = Vec::new();
    match kind {
        LogTickKind::Decades { stride: 1 } => {
            for k in a..=b {
                for m in 2..=9 {
                    let v = decimal(m, k);
                    if inside(v) {
                        out.push(v);
                    }
                }
            }
        }
        LogTickKind::Decades { stride } => {
            for k in a..=b {
                let v = decimal(1, k);
                if k.rem_euclid(stride) != 0 && inside(v) {
                    out.push(v);
                }
            }
        }
        LogTickKind::Mantissas => {
            for k in a..=b {
                for m in 1..=9 {
                    let v = decimal(m, k);
                    if inside(v) && !majors.contains(&v) {
                        out.push(v);
                    }
                }
            }
        }
        LogTickKind::Linear => {}
    }
    out
}

/// Labels for the ticks of one linear axis, `step` apart: all in scientific
/// notation when the largest magnitude is at least 1e5 or the step is below
/// 1e-4, otherwise with as many decimals as the step needs.
pub(crate) fn format_ticks(values: &[f64], step: f64) -> Vec<String> {
    let biggest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let sci = biggest >= 1e5 || step < 1e-4;
    values.iter().map(|&v| format_tick(v, step, sci)).collect()
}

/// Formats one tick value for an axis whose ticks are `step` apart, in
/// scientific notation when `sci`.
pub(crate) fn format_tick(v: f64, step: f64, sci: bool) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let step = if step > 0.0 && step.is_finite() {
        step
    } else if v != 0.0 {
        v.abs()
    } else {
        1.0
    };
    let step_exp = step.log10().floor() as i32;
    if sci {
        if v.abs() < step * 1e-9 {
            return "0".to_string();
        }
        let v_exp = v.abs().log10().floor() as i32;
        let digits = (v_exp - step_exp).max(0) as usize;
        return format_exp(v, digits);
    }
    let decimals = (-step_exp).max(0) as usize;
    // `0.0` rather than `-0.0` for values that round to zero.
    let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
    format!("{v:.decimals$}")
}

/// `v` in scientific notation with `digits` mantissa decimals, trailing
/// zeros of the mantissa removed: `1.5e-5`, `2e3`.
fn format_exp(v: f64, digits: usize) -> String {
    let s = format!("{v:.digits$e}");
    match s.split_once('e') {
        Some((mant, exp)) if mant.contains('.') => {
            let mant = mant.trim_end_matches('0').trim_end_matches('.');
            format!("{mant}e{exp}")
        }
        _ => s,
    }
}

/// Formats `v` with about `sig` significant digits (colour-bar limits,
/// log-axis labels): `1000`, `0.0123`, `1.235e6`.
pub(crate) fn format_sig(v: f64, sig: usize) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let sig = sig.clamp(1, 15);
    let e = v.abs().log10().floor() as i32;
    if (-3..6).contains(&e) {
        let decimals = (sig as i32 - 1 - e).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format_exp(v, sig - 1)
    }
}

/// Label for a power of ten on a log axis: plain for 0.01 .. 1000 when
/// `plain`, otherwise `1e-5`.
pub(crate) fn format_decade(v: f64, plain: bool) -> String {
    if plain {
        format_sig(v, 1)
    } else {
        format!("1e{}", v.log10().round() as i32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks_for_common_ranges() {
        assert_eq!(nice_ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
        assert_eq!(nice_ticks(0.013, 0.057, 5), vec![0.02, 0.03, 0.04, 0.05]);
        assert_eq!(nice_ticks(0.0, 0.5, 5), vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.5]);
        assert_eq!(nice_ticks(-1.0, 1.0, 4), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(
            nice_ticks(0.0, 100.0, 5),
            vec![0.0, 20.0, 40.0, 60.0, 80.0, 100.0]
        );
        assert_eq!(
            nice_ticks(990.0, 1010.0, 4),
            vec![990.0, 995.0, 1000.0, 1005.0, 1010.0]
        );
        assert_eq!(nice_ticks(0.0, 0.3, 3), vec![0.0, 0.1, 0.2, 0.3]);
        assert_eq!(nice_step(0.7, 5), 0.1);
        assert_eq!(nice_step(25.0, 5), 5.0);
        assert_eq!(nice_step(1.2e-6, 6), 2e-7);
    }

    #[test]
    fn nice_ticks_invalid_ranges_are_empty() {
        assert!(nice_ticks(1.0, 1.0, 5).is_empty());
        assert!(nice_ticks(2.0, 1.0, 5).is_empty());
        assert!(nice_ticks(f64::NAN, 1.0, 5).is_empty());
        assert!(nice_ticks(0.0, f64::INFINITY, 5).is_empty());
        assert!(nice_step(0.0, 5).is_nan());
        // A tiny span far from zero: no absurd tick counts, no panic.
        let t = nice_ticks(1e20, 1e20 + 1e5, 5);
        assert!(t.len() <= 1000);
    }

    #[test]
    fn log_ticks_decades_and_fallbacks() {
        assert_eq!(log_ticks(1e-3, 1e1), vec![1e-3, 1e-2, 1e-1, 1.0, 10.0]);
        assert_eq!(log_ticks(0.5e-3, 2e1), vec![1e-3, 1e-2, 1e-1, 1.0, 10.0]);
        assert_eq!(log_ticks(2.0, 30.0), vec![2.0, 5.0, 10.0, 20.0]);
        assert_eq!(log_ticks(2.0, 4.5), vec![2.0, 3.0, 4.0]);
        assert_eq!(log_ticks(2.1, 2.4), vec![2.1, 2.2, 2.3, 2.4]);
        // Twenty decades: thinned to at most ten labels, on even exponents.
        let t = log_ticks(1e-10, 1e10);
        assert!(t.len() <= 11 && t.len() >= 2, "{t:?}");
        assert!(t.contains(&1.0));
        assert!(log_ticks(0.0, 1.0).is_empty());
        assert!(log_ticks(-1.0, 1.0).is_empty());
        assert!(log_ticks(1.0, f64::NAN).is_empty());
    }

    #[test]
    fn log_minor_ticks_fill_decades() {
        let (_, kind) = log_ticks_max(1.0, 100.0, 10);
        let minor = log_minor_ticks(1.0, 100.0, kind, &[1.0, 10.0, 100.0]);
        assert_eq!(minor.len(), 16);
        assert_eq!(minor[0], 2.0);
        assert_eq!(minor[15], 90.0);
        // Two decades: 1-2-5 labels, the other multiples as minor ticks.
        let (major, kind) = log_ticks_max(0.45, 36.0, 10);
        assert_eq!(major, vec![0.5, 1.0, 2.0, 5.0, 10.0, 20.0]);
        let minor = log_minor_ticks(0.45, 36.0, kind, &major);
        assert!(minor.contains(&3.0) && minor.contains(&0.9) && !minor.contains(&2.0));
        // ... but only decades when there is no room for them.
        let (major, _) = log_ticks_max(0.45, 36.0, 4);
        assert_eq!(major, vec![1.0, 10.0]);
        // Huge counts do not overflow.
        assert_eq!(log_ticks_max(1e-3, 1e1, usize::MAX).0.len(), 5);
    }

    #[test]
    fn tick_labels() {
        assert_eq!(format_tick(0.2, 0.2, false), "0.2");
        assert_eq!(format_tick(1.0, 0.2, false), "1.0");
        assert_eq!(format_tick(0.05, 0.01, false), "0.05");
        assert_eq!(format_tick(20.0, 5.0, false), "20");
        assert_eq!(format_tick(0.0, 0.1, false), "0.0");
        assert_eq!(format_tick(0.0, 5.0, false), "0");
        assert_eq!(format_tick(-1e-17, 0.05, false), "0.00");
        assert_eq!(format_tick(0.0, 1e-5, true), "0");
        assert_eq!(format_tick(1.5e-5, 5e-6, true), "1.5e-5");
        assert_eq!(format_tick(2e6, 1e6, true), "2e6");
        assert_eq!(
            format_ticks(&[0.0, 2e5, 4e5, 6e5], 2e5),
            vec!["0", "2e5", "4e5", "6e5"]
        );
        assert_eq!(
            format_ticks(&[0.0, 2e4, 4e4], 2e4),
            vec!["0", "20000", "40000"]
        );
        assert_eq!(
            format_ticks(&[0.0, 5e-5, 1e-4, 1.5e-4], 5e-5),
            vec!["0", "5e-5", "1e-4", "1.5e-4"]
        );
        assert_eq!(format_sig(1000.0, 4), "1000");
        assert_eq!(format_sig(0.012345, 3), "0.0123");
        assert_eq!(format_sig(1234567.0, 4), "1.235e6");
        assert_eq!(format_sig(-2.5e-7, 3), "-2.5e-7");
        assert_eq!(format_decade(1e-2, true), "0.01");
        assert_eq!(format_decade(1e3, true), "1000");
        assert_eq!(format_decade(1e-5, false), "1e-5");
    }
}
