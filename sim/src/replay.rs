//! Recorded NMEA streams timed for a replay: each line's time comes from its tag block's `c:` field
//! (UNIX seconds; the replay starts at the first valid one), and a line without one comes a second
//! after the line before it.
//!
//! A `c:` that is not a number, not finite, or outside 1970–2100 is not a time: that line is counted
//! in [`ReplayStats::bad_time`] and left out, never allowed to shift the rest of the stream (a first
//! `c:inf` used to put every other line at −∞ or NaN and replay nothing).

/// What [`timed_lines`] found.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReplayStats {
    /// Non-empty lines read.
    pub lines: usize,
    /// Lines timed by their tag block.
    pub tagged: usize,
    /// Lines left out because their tag block's time is not a valid time.
    pub bad_time: usize,
}

/// Latest tag time accepted, UNIX seconds (2100-01-01).
pub const MAX_TAG_TIME_S: f64 = 4_102_444_800.0;

/// `(replay time s, line)` of every line of `text` whose time is valid, in time order, and what was
/// found.
///
/// ```
/// use sim::replay::timed_lines;
/// let text = "\\c:1700000000*5C\\!AIVDM,1,1,,B,A,0*00\n\\c:inf*00\\!AIVDM,1,1,,B,B,0*00\n!AIVDM,1,1,,B,C,0*00\n";
/// let (lines, stats) = timed_lines(text);
/// assert_eq!(lines.iter().map(|l| l.0).collect::<Vec<_>>(), vec![0.0, 1.0]);
/// assert_eq!((stats.lines, stats.tagged, stats.bad_time), (3, 1, 1));
/// ```
pub fn timed_lines(text: &str) -> (Vec<(f64, String)>, ReplayStats) {
    let mut stats = ReplayStats::default();
    let (mut out, mut first, mut last) = (Vec::new(), None::<f64>, -1.0f64);
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        stats.lines += 1;
        let tag = line
            .strip_prefix('\\')
            .and_then(|rest| rest.split_once('\\'))
            .and_then(|(tag, _)| tag.split(['*', ',']).find_map(|f| f.strip_prefix("c:")));
        let t = match tag {
            Some(c) => match c.trim().parse::<f64>() {
                Ok(c) if (0.0..=MAX_TAG_TIME_S).contains(&c) => {
                    stats.tagged += 1;
                    c - *first.get_or_insert(c)
                }
                _ => {
                    stats.bad_time += 1;
                    continue;
                }
            },
            None => last + 1.0,
        };
        last = t.max(last);
        out.push((t, line.to_string()));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    (out, stats)
}
