//! The fast path of [`super`]: one whole data line of plain numbers parsed in a single pass
//! over its bytes (fields, delimiters and the line end together), no allocation.
//!
//! A line is taken here only when it is in the plain form: each wanted field is a number
//! `[sign] digits [. digits] [(e|E) [sign] digits]` (optionally in double quotes, nothing
//! else inside them), each unwanted field is ASCII text without quotes, fields are separated
//! by single commas and the line ends in `\n`, `\r\n` or the end of the block. Any other line
//! (spaces, comments, empty lines, `inf`/`nan`, non-ASCII, a ragged row, ...) is declined
//! (`None`) and the caller parses it on the general path, so rows, values and errors are
//! those of the general path: the fast path only decides faster on the lines it takes.
//!
//! Values are correctly rounded, the bits `f64::from_str` gives: Clinger's exact fast path
//! (W. D. Clinger, "How to read floating point numbers accurately", PLDI 1990: a mantissa
//! `w <= 2^53` of at most 19 digits and `|q| <= 22` give `w * 10^q` or `w / 10^-q`, one
//! correctly rounded operation on two exact operands), else, for up to 19 digits and
//! `|q| <= 22`, an exact integer quotient (see `exact_small_q`), else `fast_float2`
//! (Eisel-Lemire with a big-decimal fallback, also correctly rounded) on the same bytes.
//!
//! Two scans, one result: on x86_64 CPUs with SSSE3, SSE4.1, BMI1 and BMI2 (detected at run
//! time, once per block) a mantissa of up to 15 bytes is scanned in one 16-byte vector
//! (`Sse41`, written by hand: no crate parses a field this way), else byte by byte
//! (`Scalar`). The vector scan is tested equal to the byte scan on every mantissa shape up to
//! 17 bytes and on 3 million random texts, and the byte scan against `f64::from_str` (Rust's
//! standard parser, the independent reference) on 3 million more. With the sign taken
//! without a branch and the values written in place, the vector scan cut the parser's
//! instructions on a 27,912-row `%.10g` file from 59.8M to 37.1M (callgrind).

/// Exact powers of ten, 1e0..=1e22 (each exactly representable in binary64).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Whether the 8 bytes of `v` (little endian) are all ASCII digits.
#[inline(always)]
fn eight_digits(v: u64) -> bool {
    let a = v.wrapping_add(0x4646_4646_4646_4646);
    let b = v.wrapping_sub(0x3030_3030_3030_3030);
    (a | b) & 0x8080_8080_8080_8080 == 0
}

/// The value of 8 ASCII digits in `v` (little endian, first digit in the low byte), by three
/// multiplications instead of a chain of eight (SWAR, as in D. Lemire's fast_float).
#[inline(always)]
fn eight_digits_value(v: u64) -> u64 {
    const MASK: u64 = 0x0000_00FF_0000_00FF;
    const MUL1: u64 = 0x000F_4240_0000_0064; // 100 + (1_000_000 << 32)
    const MUL2: u64 = 0x0000_2710_0000_0001; // 1 + (10_000 << 32)
    let v = v.wrapping_sub(0x3030_3030_3030_3030);
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    (v & MASK)
        .wrapping_mul(MUL1)
        .wrapping_add(((v >> 16) & MASK).wrapping_mul(MUL2))
        >> 32
}

/// Digits from `b[i..]` accumulated into `w` (wrapping; the caller bounds the count), eight
/// at a time while it can. Returns the index after the last digit.
#[inline(always)]
fn digits(b: &[u8], mut i: usize, w: &mut u64) -> usize {
    while let Some(chunk) = b.get(i..i + 8) {
        let mut a = [0u8; 8];
        a.copy_from_slice(chunk);
        let v = u64::from_le_bytes(a);
        if !eight_digits(v) {
            break;
        }
        *w = w
            .wrapping_mul(100_000_000)
            .wrapping_add(eight_digits_value(v));
        i += 8;
    }
    while let Some(&c) = b.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *w = w.wrapping_mul(10).wrapping_add(u64::from(d));
        i += 1;
    }
    i
}

/// `w * 10^q` correctly rounded for `w < 2^64`, `|q| <= 22` (the mantissas of `%.17g` are
/// above Clinger's `2^53`). With `10^q = 5^q 2^q`: for `q >= 0`, `w 5^q < 2^116` is exact in
/// `u128` and its conversion to `f64` is correctly rounded (IEEE round to nearest even);
/// for `q < 0` the integer quotient `Q = floor(w 2^s / 5^-q)` is taken with `2^55 <= Q <
/// 2^57`, the remainder ORed into its last bit (a sticky bit below the rounding position,
/// which holds at least two bits below the 53 kept), so converting `Q` rounds as the exact
/// quotient does. The power-of-two scaling after is exact: the value is a normal number.
#[inline]
fn exact_small_q(w: u64, q: i64) -> Option<f64> {
    let k = u32::try_from(q.unsigned_abs()).ok().filter(|&k| k <= 22)?;
    if w == 0 {
        return Some(0.0);
    }
    let five = 5u64.pow(k); // < 2^52
    // 2^e as an f64 for |e| < 1023
    let pow2 = |e: i64| f64::from_bits(u64::try_from(1023 + e).unwrap_or(0) << 52);
    if q >= 0 {
        let m = u128::from(w) * u128::from(five);
        return Some(m as f64 * pow2(q));
    }
    let bw = i64::from(64 - w.leading_zeros());
    let b5 = i64::from(64 - five.leading_zeros());
    // w 2^s < 2^(56 + b5) <= 2^108; s < 0 (w >= 2^59 with a small k) is left to fast_float2
    let s = 56 + b5 - bw;
    let n = u128::from(w) << u32::try_from(s).ok()?;
    let d = u128::from(five);
    let (quo, rem) = (n / d, n % d);
    let quo = u64::try_from(quo).ok()? | u64::from(rem != 0);
    Some(quo as f64 * pow2(-s + q))
}

/// The mantissa `[digits] [. digits]` at `b[i..]`, scanned byte by byte (eight digits at a
/// time while it can): the digits as an integer `w` (wrapping past 19 digits; the caller
/// bounds the count), the number of digits, the number of them after the point, and the
/// index after the mantissa.
#[inline(always)]
fn mantissa_scalar(b: &[u8], i: usize) -> (u64, usize, usize, usize) {
    let mut w = 0u64;
    let mut end = digits(b, i, &mut w);
    let mut nd = end - i;
    let mut nf = 0;
    if b.get(end) == Some(&b'.') {
        let f0 = end + 1;
        end = digits(b, f0, &mut w);
        nf = end - f0;
        nd += nf;
    }
    (w, nd, nf, end)
}

/// How a number is parsed: [`Scalar`] everywhere, [`Sse41`] where the CPU has SSSE3 and
/// SSE4.1. Both give the same value and end on every input (tested), so the values are the
/// same bits either way.
trait Scan: Copy {
    /// As [`number`]: the value and end of the plain number at `b[start..]`.
    fn number(self, b: &[u8], start: usize) -> Option<(f64, usize)>;

    /// A number in double quotes at `b[i]` (`"1.5"`, nothing else inside): its value and
    /// the index after the closing quote. Out of the plain path's way (a function of its
    /// own, so the plain loop keeps its registers), with this scan.
    fn quoted(self, b: &[u8], i: usize) -> Option<(f64, usize)>;
}

/// The byte-by-byte scan, on any CPU.
#[derive(Clone, Copy)]
struct Scalar;

impl Scan for Scalar {
    #[inline(always)]
    fn number(self, b: &[u8], start: usize) -> Option<(f64, usize)> {
        let (neg, i) = sign(b, start)?;
        let (w, nd, nf, end) = mantissa_scalar(b, i);
        finish(b, start, neg, (w, nd, nf, end))
    }

    #[inline(always)]
    fn quoted(self, b: &[u8], i: usize) -> Option<(f64, usize)> {
        quoted_scalar(b, i)
    }
}

/// [`Scan::quoted`] of [`Scalar`].
#[inline(never)]
fn quoted_scalar(b: &[u8], i: usize) -> Option<(f64, usize)> {
    unquote(Scalar.number(b, i + 1), b)
}

/// The number inside quotes, if the closing quote follows it: its value and the index
/// after the quote.
#[inline(always)]
fn unquote(inner: Option<(f64, usize)>, b: &[u8]) -> Option<(f64, usize)> {
    let (v, j) = inner?;
    (b.get(j) == Some(&b'"')).then_some((v, j + 1))
}

/// Which scan [`line`] uses: chosen once per block by [`Kernel::detect`].
#[derive(Clone, Copy)]
pub(super) struct Kernel {
    #[cfg(target_arch = "x86_64")]
    sse41: Option<Sse41>,
}

impl Kernel {
    /// The fastest scan this CPU runs (the SSE4.1 one on x86_64 CPUs that have it, the
    /// detection cached by `std`).
    pub(super) fn detect() -> Kernel {
        Kernel {
            #[cfg(target_arch = "x86_64")]
            sse41: Sse41::detect(),
        }
    }

    /// The byte-by-byte scan (for tests and comparisons).
    #[cfg(test)]
    fn scalar() -> Kernel {
        Kernel {
            #[cfg(target_arch = "x86_64")]
            sse41: None,
        }
    }
}

/// The SIMD scan: proof that the CPU has SSSE3, SSE4.1 and BMI1/2 (the only way to make one
/// is [`Sse41::detect`]). A mantissa of up to 15 bytes (digits and at most one point) that
/// has 16 readable bytes from its start is scanned in one 16-byte vector: digit and point
/// masks give its length and the point's place, one byte shuffle (from a table) drops the
/// point and right-aligns the digits, and three multiply-adds turn them into the integer
/// (the method of W. Mula and D. Lemire's SIMD number parsing, written here from the
/// instruction semantics). Such a mantissa has at most 15 digits (`w < 2^53`) and at most
/// 14 after the point, so without an exponent the value is Clinger's one division, taken
/// directly. Anything else (an exponent, a longer mantissa, two points, the end of the
/// block) goes on as in [`Scalar`].
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Sse41(());

#[cfg(target_arch = "x86_64")]
impl Sse41 {
    fn detect() -> Option<Sse41> {
        (std::arch::is_x86_feature_detected!("ssse3")
            && std::arch::is_x86_feature_detected!("sse4.1")
            && std::arch::is_x86_feature_detected!("bmi1")
            && std::arch::is_x86_feature_detected!("bmi2"))
        .then_some(Sse41(()))
    }
}

#[cfg(target_arch = "x86_64")]
impl Scan for Sse41 {
    #[inline(always)]
    fn number(self, b: &[u8], start: usize) -> Option<(f64, usize)> {
        let (neg, i) = sign(b, start)?;
        if let Some(chunk) = b.get(i..i + 16) {
            let mut a = [0u8; 16];
            a.copy_from_slice(chunk);
            // SAFETY: `self` exists only when the CPU has the features `detect` checks, the
            // only precondition of the intrinsics in `mantissa16`.
            if let Some((w, nd, nf, len)) = unsafe { mantissa16(a) } {
                let end = i + len;
                if !matches!(b.get(end), Some(b'e' | b'E')) {
                    // `finish` on this mantissa: nd <= 15, so w < 10^15 < 2^53, and
                    // q = -nf is in -14..=0 (q = 0 divides by 1e0, exact like its
                    // multiplication by 1e0)
                    let v = w as f64 / *POW10.get(nf & 15)?;
                    return Some((with_sign(v, neg), end));
                }
                return finish(b, start, neg, (w, nd, nf, end));
            }
        }
        let m = mantissa_scalar(b, i);
        finish(b, start, neg, m)
    }

    #[inline(always)]
    fn quoted(self, b: &[u8], i: usize) -> Option<(f64, usize)> {
        // SAFETY: `self` exists only when the CPU has the features `quoted_sse41` is
        // compiled for.
        unsafe { quoted_sse41(self, b, i) }
    }
}

/// [`Scan::quoted`] of [`Sse41`], compiled for its features so its scan inlines here.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "ssse3,sse4.1,bmi1,bmi2")]
#[inline(never)]
fn quoted_sse41(t: Sse41, b: &[u8], i: usize) -> Option<(f64, usize)> {
    unquote(t.number(b, i + 1), b)
}

/// The shuffle of [`mantissa16`] for a point at byte `dot` (16: none) and `nd` digits, at
/// `dot * 16 + nd`: lane `j` takes digit `c = j + nd - 16` (byte `c`, or `c + 1` at or
/// after the point), and lanes with `c < 0` take 0 (index 0x80).
#[cfg(target_arch = "x86_64")]
static SHUFFLE: [[u8; 16]; 17 * 16] = {
    let mut t = [[0x80u8; 16]; 17 * 16];
    let mut dot = 0;
    while dot <= 16 {
        let mut nd = 0;
        while nd < 16 {
            let mut j = 0;
            while j < 16 {
                if j + nd >= 16 {
                    let c = j + nd - 16;
                    t[dot * 16 + nd][j] = (if c >= dot { c + 1 } else { c }) as u8;
                }
                j += 1;
            }
            nd += 1;
        }
        dot += 1;
    }
    t
};

/// The mantissa at the start of `a` (see [`Sse41`]): `(w, digits, fraction digits, length
/// in bytes)`, `None` when it is empty, 16 bytes or longer, or has two points.
///
/// # Safety
/// The CPU must have SSSE3, SSE4.1, BMI1 and BMI2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn mantissa16(a: [u8; 16]) -> Option<(u64, usize, usize, usize)> {
    use std::arch::x86_64::*;
    let lo = u64::from_le_bytes([a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]]);
    let hi = u64::from_le_bytes([a[8], a[9], a[10], a[11], a[12], a[13], a[14], a[15]]);
    // SAFETY: the caller guarantees the features; no intrinsic here touches memory.
    let (d, digit_bits, dot_bits) = unsafe {
        let v = _mm_set_epi64x(hi as i64, lo as i64);
        let d = _mm_sub_epi8(v, _mm_set1_epi8(b'0' as i8));
        // a digit is a byte whose distance from '0' is at most 9 (unsigned)
        let is_digit = _mm_cmpeq_epi8(_mm_min_epu8(d, _mm_set1_epi8(9)), d);
        let is_dot = _mm_cmpeq_epi8(v, _mm_set1_epi8(b'.' as i8));
        (
            d,
            _mm_movemask_epi8(is_digit) as u32,
            _mm_movemask_epi8(is_dot) as u32,
        )
    };
    // length: bytes before the first byte that is neither (16 when all are)
    let len = (!(digit_bits | dot_bits)).trailing_zeros().min(16) as usize;
    let dots = dot_bits & !(u32::MAX << len);
    if len == 16 || dots & dots.wrapping_sub(1) != 0 {
        return None;
    }
    // at most one point: 0 or 1 of the bytes is not a digit
    let has_dot = usize::from(dots != 0);
    let nd = len - has_dot;
    if nd == 0 {
        return None;
    }
    // the point's place (16: none) and the digits after it
    let dot = (dots | 1 << 16).trailing_zeros() as usize;
    let nf = (len - has_dot).saturating_sub(dot);
    let shuffle = SHUFFLE.get(dot * 16 + nd)?;
    // SAFETY: as above; the load reads the 16 bytes of `shuffle`.
    let x = unsafe {
        let aligned = _mm_shuffle_epi8(d, _mm_loadu_si128(shuffle.as_ptr().cast()));
        // 16 digits (most significant first) -> 8 two-digit, 4 four-digit, 2 eight-digit
        let two = _mm_maddubs_epi16(aligned, _mm_set1_epi16(0x010A));
        let four = _mm_madd_epi16(two, _mm_set1_epi32(0x0001_0064));
        let four = _mm_packus_epi32(four, four);
        let eight = _mm_madd_epi16(four, _mm_set1_epi32(0x0001_2710));
        _mm_cvtsi128_si64(eight) as u64
    };
    let w = (x & 0xFFFF_FFFF) * 100_000_000 + (x >> 32);
    Some((w, nd, nf, len))
}

/// The sign of the number at `b[start]` (`-` or `+`, or none) and the index after it,
/// branch-free: the signs of measured data are random, so a branch on them mispredicts
/// about every other number. `None` at the end of `b`.
#[inline(always)]
fn sign(b: &[u8], start: usize) -> Option<(bool, usize)> {
    let first = *b.get(start)?;
    let neg = first == b'-';
    Some((neg, start + usize::from(neg | (first == b'+'))))
}

/// A plain decimal number starting at `b[start]`: its correctly rounded finite value and the
/// index after it, or `None` when there is no number there (or it is not finite).
#[cfg(test)]
pub(super) fn number(b: &[u8], start: usize) -> Option<(f64, usize)> {
    Scalar.number(b, start)
}

/// `-v` when `neg`, else `v`, for `v` with its sign bit clear (`+0.0` included: `-0.0`),
/// without a branch.
#[inline(always)]
fn with_sign(v: f64, neg: bool) -> f64 {
    f64::from_bits(v.to_bits() | u64::from(neg) << 63)
}

/// The number at `b[start..]` from its sign and its mantissa `(w, digits, fraction digits,
/// end)`: the exponent, then Clinger's exact case, the exact integer quotient, or
/// `fast_float2` on the number's bytes.
#[inline(always)]
fn finish(
    b: &[u8],
    start: usize,
    neg: bool,
    (w, nd, nf, end): (u64, usize, usize, usize),
) -> Option<(f64, usize)> {
    let mut i = end;
    let mut q = -(nf as i64);
    if nd == 0 {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let mut j = i + 1;
        let eneg = b.get(j) == Some(&b'-');
        if eneg || b.get(j) == Some(&b'+') {
            j += 1;
        }
        let e0 = j;
        let mut e = 0u64;
        j = digits(b, j, &mut e);
        let ne = j - e0;
        if ne == 0 {
            // `1e` or `1e+`: not a number field (the general path reports it)
            return None;
        }
        if ne <= 4 {
            let e = e as i64;
            q += if eneg { -e } else { e };
        } else {
            // a long exponent: leave it to the general parser below
            q = i64::MAX;
        }
        i = j;
    }
    if nd <= 19 && w <= 1 << 53 && (-22..=22).contains(&q) {
        let v = w as f64;
        // q is in -22..=22, so the index is in 0..=22
        let p = *POW10.get(q.unsigned_abs() as usize)?;
        let v = if q >= 0 { v * p } else { v / p };
        return Some((with_sign(v, neg), i));
    }
    if nd <= 19
        && let Some(v) = exact_small_q(w, q)
    {
        return Some((with_sign(v, neg), i));
    }
    let text = b.get(start..i)?;
    let (v, n) = fast_float2::parse_partial::<f64, _>(text).ok()?;
    (n == text.len() && v.is_finite()).then_some((v, i))
}

/// Parse one whole line of `parse.len()` fields starting at `b[pos]`, pushing one value per
/// column (0.0 for columns not parsed) and returning the index after the line end; `None`
/// (`values` unchanged) when the line is not in the plain
/// form of the module doc. `kernel` picks the mantissa scan (the values do not depend on it).
#[inline]
pub(super) fn line(
    b: &[u8],
    pos: usize,
    parse: &[bool],
    values: &mut Vec<f64>,
    kernel: Kernel,
) -> Option<usize> {
    #[cfg(target_arch = "x86_64")]
    if let Some(t) = kernel.sse41 {
        // SAFETY: an `Sse41` exists only when the CPU has SSSE3 and SSE4.1, the features
        // `line_sse41` is compiled for.
        return unsafe { line_sse41(t, b, pos, parse, values) };
    }
    let _ = kernel;
    line_with(Scalar, b, pos, parse, values)
}

/// [`line_with`] compiled for SSSE3 and SSE4.1, so the intrinsics of [`Sse41`] inline.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "ssse3,sse4.1,bmi1,bmi2")]
fn line_sse41(
    t: Sse41,
    b: &[u8],
    pos: usize,
    parse: &[bool],
    values: &mut Vec<f64>,
) -> Option<usize> {
    line_with(t, b, pos, parse, values)
}

/// [`line`] with the mantissas scanned by `scan`.
#[inline(always)]
fn line_with<S: Scan>(
    scan: S,
    b: &[u8],
    pos: usize,
    parse: &[bool],
    values: &mut Vec<f64>,
) -> Option<usize> {
    // comments and empty lines are the general path's
    if matches!(b.get(pos), None | Some(b'#' | b'\n' | b'\r')) {
        return None;
    }
    let ncols = parse.len();
    let mut i = pos;
    let base = values.len();
    values.reserve(ncols);
    // the values are written in place and the length set once the line is taken (a
    // declined line leaves `values` as it was)
    let out = values.spare_capacity_mut().get_mut(..ncols)?;
    for (c, (&want, slot)) in parse.iter().zip(out.iter_mut()).enumerate() {
        if want {
            let (v, j) = if b.get(i) == Some(&b'"') {
                scan.quoted(b, i)?
            } else {
                scan.number(b, i)?
            };
            i = j;
            slot.write(v);
        } else {
            while let Some(&x) = b.get(i) {
                if x == b',' || x == b'\n' || x == b'"' || x >= 0x80 {
                    break;
                }
                i += 1;
            }
            if b.get(i) == Some(&b'"') || b.get(i).is_some_and(|&x| x >= 0x80) {
                return None;
            }
            slot.write(0.0);
        }
        if c + 1 < ncols {
            if b.get(i) != Some(&b',') {
                return None;
            }
            i += 1;
        }
    }
    let next = match b.get(i) {
        None => i,
        Some(b'\n') => i + 1,
        Some(b'\r') if b.get(i + 1) == Some(&b'\n') => i + 2,
        // an unwanted last field already ran to the line end; anything else is not plain
        _ => return None,
    };
    // SAFETY: the loop above wrote all `ncols` slots of `out`, the first `ncols` of the
    // spare capacity (it returns before here otherwise), so `base + ncols` values are
    // initialised.
    unsafe { values.set_len(base + ncols) };
    Some(next)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// C's `%.{p}g` (what `printf`, `np.savetxt` and most loggers write): `%e` or `%f` by
    /// the decimal exponent, trailing zeros removed, exponent of at least two digits.
    fn c_g(v: f64, p: usize) -> String {
        let e = format!("{:.*e}", p - 1, v);
        let (mant, exp) = e.split_once('e').unwrap();
        let x: i32 = exp.parse().unwrap();
        let trim = |s: &str| -> String {
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                s.to_string()
            }
        };
        if x < -4 || x >= p as i32 {
            let sign = if x < 0 { '-' } else { '+' };
            format!("{}e{sign}{:02}", trim(mant), x.abs())
        } else {
            trim(&format!("{:.*}", (p as i32 - 1 - x).max(0) as usize, v))
        }
    }

    /// One random number text in one of the common forms (and some rare ones).
    fn text(r: &mut Rng) -> String {
        let v = match r.below(4) {
            // any finite double, subnormals and extremes included
            0 => {
                let v = f64::from_bits(r.next());
                if v.is_finite() { v } else { 0.0 }
            }
            // subnormal
            1 => f64::from_bits(r.below(1 << 52)) * if r.below(2) == 0 { 1.0 } else { -1.0 },
            // a sensor value: a few units, signed
            2 => (r.unit() - 0.5) * 10f64.powi(r.below(9) as i32 - 4),
            _ => (r.unit() - 0.5) * 1e3,
        };
        match r.below(16) {
            0 => c_g(v, 6),
            1 | 2 => c_g(v, 10),
            3 | 4 => c_g(v, 17),
            5 => c_g(v, 1 + r.below(19) as usize),
            6 => format!("{v:e}"),
            7 => format!("{v:E}"),
            8 => format!("{:.*e}", r.below(25) as usize, v),
            9 => format!("{:.*}", r.below(12) as usize, v.clamp(-1e12, 1e12)),
            10 => format!("{v}"),
            11 => format!("{:+.*e}", r.below(20) as usize, v),
            // negative zero in its forms
            12 => ["-0", "-0.0", "-0e5", "-.0", "+0", "0.", "-0e-400"][r.below(7) as usize]
                .to_string(),
            // huge and tiny exponents, overflow and underflow
            13 => format!(
                "{}{}e{}{}",
                if r.below(2) == 0 { "-" } else { "" },
                r.below(100_000),
                if r.below(2) == 0 { "-" } else { "+" },
                r.below(1000)
            ),
            // long mantissas, leading zeros, odd but valid spellings
            14 => {
                let digits: String = (0..1 + r.below(40))
                    .map(|_| (b'0' + r.below(10) as u8) as char)
                    .collect();
                let cut = r.below(digits.len() as u64 + 1) as usize;
                let (a, b) = digits.split_at(cut);
                match r.below(4) {
                    0 => format!("{a}.{b}"),
                    1 => format!("{a}.{b}e{}", r.below(60) as i64 - 30),
                    2 => format!("{a}.e{}", r.below(9)),
                    _ => format!("00{digits}"),
                }
            }
            // near-misses the fast path must decline: not numbers, or not finite
            _ => [
                "1e", "1e+", ".", "-", "+", "e5", ".e1", "1..2", "1e5.5", "inf", "NaN", "1.5x",
                "--1", "1e1e1", "0x10", "", "1,5", "١",
            ][r.below(18) as usize]
                .to_string(),
        }
    }

    /// The fast number path agrees bit for bit with `f64::from_str` on every text it takes
    /// whole, and declines only texts `from_str` rejects or reads as non-finite (3 million
    /// random texts in the `%.6g`, `%.10g`, `%.17g`, fixed point and exponent forms, negative
    /// zero, subnormals, huge exponents, long mantissas).
    #[test]
    fn fast_number_matches_from_str_on_random_texts() {
        let mut r = Rng(0x2545_F491_4F6C_DD1D);
        let (mut taken, mut declined) = (0u64, 0u64);
        for _ in 0..3_000_000 {
            let s = text(&mut r);
            let want = s.parse::<f64>();
            match number(s.as_bytes(), 0) {
                Some((v, n)) if n == s.len() => {
                    taken += 1;
                    let w = want
                        .unwrap_or_else(|_| panic!("fast path took {s:?}, from_str rejects it"));
                    assert_eq!(
                        v.to_bits(),
                        w.to_bits(),
                        "{s:?}: fast {v:e}, from_str {w:e}"
                    );
                }
                // a number followed by more text: from_str rejects the whole text
                Some((_, n)) => {
                    declined += 1;
                    assert!(want.is_err(), "{s:?}: fast path stopped at byte {n}");
                }
                None => {
                    declined += 1;
                    assert!(
                        want.as_ref().map_or(true, |w| !w.is_finite()),
                        "fast path declined {s:?} = {want:?}"
                    );
                }
            }
        }
        assert!(
            taken > 2_500_000 && declined > 50_000,
            "taken {taken}, declined {declined}"
        );
    }

    /// Fixed cases at the edges of Clinger's range and of the grammar.
    #[test]
    fn fast_number_edges() {
        for s in [
            "9007199254740992",
            "9007199254740993",
            "1e22",
            "1e23",
            "-1e-22",
            "123456789e-22",
            "4.9e-324",
            "2.4703282292062327e-324",
            "2.4703282292062328e-324",
            "1.7976931348623157e308",
            "1.7976931348623158e308",
            "2.2250738585072011e-308",
            "0.1",
            "0.3",
            "00000000000000000001",
            "1.0000000000000000000001",
            "1e0000000000",
            "7.000000000e-05",
            "-3.141592654",
            "+.5",
            "5.",
            "1.e5",
            "-0",
        ] {
            let w: f64 = s.parse().unwrap();
            let (v, n) = number(s.as_bytes(), 0).unwrap_or_else(|| panic!("{s}"));
            assert_eq!((v.to_bits(), n), (w.to_bits(), s.len()), "{s}");
        }
        assert!(number(b"1e309", 0).is_none() && number(b"-1e400", 0).is_none());
        assert_eq!(
            number(b"-0", 0).map(|v| v.0.to_bits()),
            Some((-0.0f64).to_bits())
        );
    }

    /// A random line: fields in random forms, with spaces, quotes, comments, empty fields,
    /// ragged ends and line ends the fast path must leave to the general path.
    fn random_line(r: &mut Rng, ncols: usize) -> String {
        let mut s = String::new();
        if r.below(50) == 0 {
            return ["", "# c", "\r", " ", "#rate_hz=5"][r.below(5) as usize].to_string();
        }
        let n = if r.below(40) == 0 {
            ncols + 1 - 2 * r.below(2) as usize
        } else {
            ncols
        };
        for c in 0..n {
            if c > 0 {
                s.push(',');
            }
            let t = if r.below(4) == 0 {
                text(r)
            } else {
                c_g((r.unit() - 0.5) * 20.0, 10)
            };
            match r.below(30) {
                0 => s.push_str(&format!(" {t}")),
                1 => s.push_str(&format!("{t} ")),
                2 => s.push_str(&format!("\"{t}\"")),
                3 => s.push_str(&format!("\" {t}\"")),
                4 => s.push_str(&format!("\"{t}")),
                5 => s.push('é'),
                _ => s.push_str(&t),
            }
        }
        if r.below(10) == 0 {
            s.push('\r');
        }
        s
    }

    /// Where the fast line path takes a line, the general path (`parse_line`) gives the same
    /// values; the fast path takes nearly every plain line.
    #[test]
    fn fast_line_agrees_with_general_path() {
        let mut r = Rng(0x9E37_79B9_7F4A_7C15);
        let mut taken = 0;
        // a plain line after each, so the vector scan has bytes to load past the line end
        let after = b"1.25,2.5,3.75,4,5,6,7,8,9,10,11,12,13,14\n";
        for k in 0..200_000 {
            let ncols = 1 + (k % 13);
            let parse: Vec<bool> = (0..ncols).map(|c| c % 5 != 3).collect();
            let l = random_line(&mut r, ncols);
            let mut bytes = l.clone().into_bytes();
            bytes.push(b'\n');
            let end = bytes.len();
            for (kernel, tail) in [
                (Kernel::scalar(), &b""[..]),
                (Kernel::detect(), &b""[..]),
                (Kernel::detect(), &after[..]),
            ] {
                let mut b = bytes.clone();
                b.extend_from_slice(tail);
                let mut fast_v = Vec::new();
                if let Some(next) = line(&b, 0, &parse, &mut fast_v, kernel) {
                    taken += 1;
                    assert_eq!(next, end, "{l:?}");
                    let body = l.strip_suffix('\r').unwrap_or(&l);
                    let mut slow_v = Vec::new();
                    assert!(
                        super::super::parse_line(body.as_bytes(), &parse, &mut slow_v).is_ok(),
                        "fast path took {l:?}, the general path rejects it"
                    );
                    let fb: Vec<u64> = fast_v.iter().map(|v| v.to_bits()).collect();
                    let sb: Vec<u64> = slow_v.iter().map(|v| v.to_bits()).collect();
                    assert_eq!(fb, sb, "{l:?}");
                }
            }
        }
        assert!(taken > 60_000, "fast path took only {taken} lines");
    }

    /// The SSE4.1 number path gives the byte-by-byte path's value bits and end on every
    /// input, and where its vector scan takes a mantissa, the byte scan's `(w, digits,
    /// fraction digits, end)`: 3 million random number texts, each followed by one of the
    /// bytes that can end a field (or more digits) and 16 random bytes, and every mantissa
    /// shape up to 17 bytes (point at each place or none, each ending byte).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn sse41_number_equals_scalar() {
        let Some(t) = Sse41::detect() else {
            eprintln!("this CPU has no SSE4.1/BMI2: only the scalar scan runs here");
            return;
        };
        // the vector path itself takes a %.10g mantissa (not only the scalar fallback)
        // SAFETY: `t` proves the features `mantissa16` needs.
        let m = unsafe { mantissa16(*b"0.4820340186,-1.") };
        assert_eq!(m, Some((4_820_340_186, 11, 10, 12)));
        let ends: [&[u8]; 10] = [
            b",", b"\n", b"\r\n", b"e-05", b"E+3", b"\"", b".5", b"x", b"", b"7",
        ];
        let mut r = Rng(0xD1B5_4A32_D192_ED03);
        let mut vector = 0u64;
        let mut check = |b: &[u8], i: usize| {
            if let Some(a) = b.get(i..i + 16) {
                let mut a16 = [0u8; 16];
                a16.copy_from_slice(a);
                // SAFETY: as above.
                if let Some((w, nd, nf, len)) = unsafe { mantissa16(a16) } {
                    vector += 1;
                    assert_eq!(
                        (w, nd, nf, i + len),
                        mantissa_scalar(b, i),
                        "{:?} at {i}",
                        String::from_utf8_lossy(b)
                    );
                }
            }
            let (fast, slow) = (t.number(b, i), Scalar.number(b, i));
            assert_eq!(
                fast.map(|(v, n)| (v.to_bits(), n)),
                slow.map(|(v, n)| (v.to_bits(), n)),
                "{:?} at {i}",
                String::from_utf8_lossy(b)
            );
        };
        for _ in 0..3_000_000 {
            let mut b = text(&mut r).into_bytes();
            b.extend_from_slice(ends[r.below(ends.len() as u64) as usize]);
            for _ in 0..16 {
                b.push(r.next() as u8);
            }
            check(&b, 0);
            check(&b, 1.min(b.len()));
        }
        for len in 0..=17usize {
            for dot in 0..=len + 1 {
                for end in ends {
                    let mut b: Vec<u8> = (0..len)
                        .map(|k| {
                            if k == dot {
                                b'.'
                            } else {
                                b'0' + r.below(10) as u8
                            }
                        })
                        .collect();
                    b.extend_from_slice(end);
                    b.extend_from_slice(b"0123456789.,,,,,");
                    check(&b, 0);
                }
            }
        }
        assert!(
            vector > 1_000_000,
            "the vector scan took only {vector} mantissas"
        );
    }
}
