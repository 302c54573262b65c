//! Rhubarb mouth cues for the page's mouth-shape panel: read from Rhubarb's TSV layout
//! (`time<TAB>shape` per line, what `triseme synth --format rhubarb` writes) and embedded as a
//! JSON data block.

use crate::ViewError;

/// Rhubarb's nine mouth shapes, in its order.
pub const SHAPES: [char; 9] = ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H', 'X'];

/// One mouth cue: `shape` from `start` (seconds) until the next cue's start (the last one holds
/// to the end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MouthCue {
    /// Start time in seconds.
    pub start: f64,
    /// One of [`SHAPES`].
    pub shape: char,
}

/// Reads Rhubarb's TSV layout: one `time<TAB>shape` line per cue (blank lines ignored), times
/// finite, at least 0 and not decreasing, shapes among [`SHAPES`]. `origin` names the text in
/// errors, which give the line and the offending value.
pub fn parse_rhubarb_tsv(text: &str, origin: &str) -> Result<Vec<MouthCue>, ViewError> {
    let fail = |line: usize, detail: String| ViewError::Cues { origin: format!("{origin}:{line}"), detail };
    let mut cues: Vec<MouthCue> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim_end_matches('\r');
        if line.trim().is_empty() {
            continue;
        }
        let Some((time, shape)) = line.split_once('\t') else {
            return Err(fail(i + 1, format!("expected \"time<TAB>shape\", found {line:?}")));
        };
        let start: f64 = time
            .trim()
            .parse()
            .map_err(|_| fail(i + 1, format!("time {:?} is not a number", time.trim())))?;
        if !(start.is_finite() && start >= 0.0) {
            return Err(fail(i + 1, format!("time {start} is not a time in seconds (finite, at least 0)")));
        }
        if let Some(prev) = cues.last()
            && start < prev.start
        {
            return Err(fail(i + 1, format!("time {start} is before the previous cue's {}", prev.start)));
        }
        let shape = shape.trim();
        let letter = match shape.chars().collect::<Vec<_>>()[..] {
            [c] if SHAPES.contains(&c) => c,
            _ => {
                return Err(fail(
                    i + 1,
                    format!("mouth shape {shape:?} is not one of Rhubarb's A, B, C, D, E, F, G, H, X"),
                ));
            }
        };
        cues.push(MouthCue { start, shape: letter });
    }
    if cues.is_empty() {
        return Err(ViewError::Cues { origin: origin.to_owned(), detail: "no mouth cue".to_owned() });
    }
    Ok(cues)
}

/// The cues as the page's JSON data block: `[[start, "A"], …]` (numbers and letters only, so
/// the text cannot end its `<script>` element early).
pub(crate) fn cues_json(cues: &[MouthCue]) -> String {
    let items: Vec<String> = cues.iter().map(|c| format!("[{},\"{}\"]", c.start, c.shape)).collect();
    format!("[{}]", items.join(","))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_rhubarb_tsv_and_names_the_bad_line() {
        let cues = parse_rhubarb_tsv("0.00\tX\n0.05\tA\r\n\n0.27\tD\n", "cues.tsv").unwrap();
        assert_eq!(
            cues,
            vec![
                MouthCue { start: 0.0, shape: 'X' },
                MouthCue { start: 0.05, shape: 'A' },
                MouthCue { start: 0.27, shape: 'D' }
            ]
        );
        assert_eq!(cues_json(&cues), "[[0,\"X\"],[0.05,\"A\"],[0.27,\"D\"]]");
        let e = |t: &str| parse_rhubarb_tsv(t, "c.tsv").unwrap_err().to_string();
        assert_eq!(
            e("0.1 A\n"),
            "c.tsv:1: not Rhubarb mouth cues: expected \"time<TAB>shape\", found \"0.1 A\""
        );
        assert_eq!(
            e("0\tA\n0.1\tQ\n"),
            "c.tsv:2: not Rhubarb mouth cues: mouth shape \"Q\" is not one of Rhubarb's A, B, C, D, E, F, G, H, X"
        );
        assert_eq!(
            e("0.5\tA\n0.2\tB\n"),
            "c.tsv:2: not Rhubarb mouth cues: time 0.2 is before the previous cue's 0.5"
        );
        assert_eq!(e("soon\tA\n"), "c.tsv:1: not Rhubarb mouth cues: time \"soon\" is not a number");
        assert_eq!(
            e("-1\tA\n"),
            "c.tsv:1: not Rhubarb mouth cues: time -1 is not a time in seconds (finite, at least 0)"
        );
        assert_eq!(e("\n"), "c.tsv: not Rhubarb mouth cues: no mouth cue");
    }
}
