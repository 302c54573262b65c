//! Digits in text read as English number words (`9` → "nine", `42` → "forty two", `2008` →
//! "two thousand eight"), so `--text "bin blue at f 9 now"` speaks like "... f nine now". A
//! run with a leading zero (`007`) or longer than twelve digits is read digit by digit. The
//! words are then looked up in the dictionary like any other.

const ONES: [&str; 20] = [
    "zero",
    "one",
    "two",
    "three",
    "four",
    "five",
    "six",
    "seven",
    "eight",
    "nine",
    "ten",
    "eleven",
    "twelve",
    "thirteen",
    "fourteen",
    "fifteen",
    "sixteen",
    "seventeen",
    "eighteen",
    "nineteen",
];
const TENS: [&str; 10] =
    ["", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"];
const SCALES: [(u64, &str); 3] = [(1_000_000_000, "billion"), (1_000_000, "million"), (1_000, "thousand")];

/// The number words of `written` when it is a run of ASCII digits, else `None`.
pub(crate) fn number_words(written: &str) -> Option<Vec<&'static str>> {
    if written.is_empty() || !written.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    if (written.len() > 1 && written.starts_with('0')) || written.len() > 12 {
        return Some(written.bytes().map(|b| ONES[usize::from(b - b'0')]).collect());
    }
    let n: u64 = written.parse().ok()?;
    if n == 0 {
        return Some(vec!["zero"]);
    }
    let mut out = Vec::new();
    let mut rest = n;
    for (scale, name) in SCALES {
        if rest >= scale {
            below_thousand(rest / scale, &mut out);
            out.push(name);
            rest %= scale;
        }
    }
    below_thousand(rest, &mut out);
    Some(out)
}

/// Words of `n` in 1..1000 (nothing for 0).
fn below_thousand(n: u64, out: &mut Vec<&'static str>) {
    let (hundreds, rest) = (n / 100, (n % 100) as usize);
    if hundreds > 0 {
        out.push(ONES[hundreds as usize]);
        out.push("hundred");
    }
    if rest >= 20 {
        out.push(TENS[rest / 10]);
        if rest % 10 > 0 {
            out.push(ONES[rest % 10]);
        }
    } else if rest > 0 {
        out.push(ONES[rest]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn say(s: &str) -> Option<String> {
        number_words(s).map(|w| w.join(" "))
    }

    #[test]
    fn reads_cardinals_and_digit_strings() {
        assert_eq!(say("9").as_deref(), Some("nine"));
        assert_eq!(say("0").as_deref(), Some("zero"));
        assert_eq!(say("13").as_deref(), Some("thirteen"));
        assert_eq!(say("40").as_deref(), Some("forty"));
        assert_eq!(say("42").as_deref(), Some("forty two"));
        assert_eq!(say("100").as_deref(), Some("one hundred"));
        assert_eq!(say("2008").as_deref(), Some("two thousand eight"));
        assert_eq!(say("1000001").as_deref(), Some("one million one"));
        assert_eq!(say("999999999999").as_deref().map(|s| s.split(' ').count()), Some(19));
        assert_eq!(say("007").as_deref(), Some("zero zero seven"));
        assert_eq!(say("1234567890123").map(|s| s.split(' ').count()), Some(13));
        for not in ["", "9a", "x9", "3.5", "-1", "٣"] {
            assert_eq!(say(not), None, "{not:?}");
        }
    }
}
