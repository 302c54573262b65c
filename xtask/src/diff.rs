//! A small line diff with unified-style output, for golden-file checks.

/// Lines of context around each change.
const CONTEXT: usize = 3;
/// Above this many `old × new` line pairs the diff falls back to naming the first difference.
const MAX_CELLS: usize = 4_000_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    Same(usize, usize),
    Delete(usize),
    Insert(usize),
}

/// A unified-style diff from `old` to `new` (`---`/`+++` headers named `old_name`/`new_name`,
/// `@@ -a,b +c,d @@` hunks with three lines of context). Empty when the texts are equal.
pub fn unified(old: &str, new: &str, old_name: &str, new_name: &str) -> String {
    if old == new {
        return String::new();
    }
    let a: Vec<&str> = old.lines().collect();
    let b: Vec<&str> = new.lines().collect();
    let mut out = format!("--- {old_name}\n+++ {new_name}\n");
    if a == b {
        out.push_str("(the texts differ only in line endings or the final newline)\n");
        return out;
    }
    if a.len().saturating_mul(b.len()) > MAX_CELLS {
        let i = a.iter().zip(&b).position(|(x, y)| x != y).unwrap_or(a.len().min(b.len()));
        out.push_str(&format!(
            "(too large to diff: {} vs {} lines; first difference at line {})\n",
            a.len(),
            b.len(),
            i + 1
        ));
        return out;
    }
    let ops = edit_script(&a, &b);
    // Hunks: runs of changes with up to 2·CONTEXT unchanged lines between them.
    let changes: Vec<usize> =
        ops.iter().enumerate().filter(|(_, o)| !matches!(o, Op::Same(..))).map(|(i, _)| i).collect();
    let mut k = 0;
    while k < changes.len() {
        let start = changes[k].saturating_sub(CONTEXT);
        let mut end = changes[k];
        while k + 1 < changes.len() && changes[k + 1] - end <= 2 * CONTEXT + 1 {
            k += 1;
            end = changes[k];
        }
        let end = (end + CONTEXT + 1).min(ops.len());
        let (mut a0, mut b0) = position(&ops, start);
        let (a1, b1) = position(&ops, end);
        let (na, nb) = (a1 - a0, b1 - b0);
        // Unified diffs number an empty range from the line before it.
        if na == 0 {
            a0 = a0.saturating_sub(1);
        } else {
            a0 += 1;
        }
        if nb == 0 {
            b0 = b0.saturating_sub(1);
        } else {
            b0 += 1;
        }
        out.push_str(&format!("@@ -{a0},{na} +{b0},{nb} @@\n"));
        for op in &ops[start..end] {
            match *op {
                Op::Same(i, _) => out.push_str(&format!(" {}\n", a[i])),
                Op::Delete(i) => out.push_str(&format!("-{}\n", a[i])),
                Op::Insert(j) => out.push_str(&format!("+{}\n", b[j])),
            }
        }
        k += 1;
    }
    out
}

/// Lines of `old` and `new` consumed before `ops[index]`.
fn position(ops: &[Op], index: usize) -> (usize, usize) {
    ops[..index].iter().fold((0, 0), |(i, j), op| match op {
        Op::Same(..) => (i + 1, j + 1),
        Op::Delete(_) => (i + 1, j),
        Op::Insert(_) => (i, j + 1),
    })
}

/// A shortest edit script via the longest common subsequence (dynamic programming).
fn edit_script(a: &[&str], b: &[&str]) -> Vec<Op> {
    let (n, m) = (a.len(), b.len());
    // lcs[i][j]: LCS length of a[i..] and b[j..].
    let mut lcs = vec![0u32; (n + 1) * (m + 1)];
    let at = |i: usize, j: usize| i * (m + 1) + j;
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            lcs[at(i, j)] = if a[i] == b[j] {
                lcs[at(i + 1, j + 1)] + 1
            } else {
                lcs[at(i + 1, j)].max(lcs[at(i, j + 1)])
            };
        }
    }
    let (mut i, mut j) = (0, 0);
    let mut ops = Vec::with_capacity(n + m);
    while i < n || j < m {
        if i < n && j < m && a[i] == b[j] {
            ops.push(Op::Same(i, j));
            i += 1;
            j += 1;
        } else if j < m && (i == n || lcs[at(i, j + 1)] >= lcs[at(i + 1, j)]) {
            ops.push(Op::Insert(j));
            j += 1;
        } else {
            ops.push(Op::Delete(i));
            i += 1;
        }
    }
    // Print deletions before insertions within a change, as diff tools do.
    let mut k = 0;
    while k < ops.len() {
        let run_end = ops[k..].iter().position(|o| matches!(o, Op::Same(..))).map_or(ops.len(), |p| k + p);
        ops[k..run_end].sort_by_key(|o| matches!(o, Op::Insert(_)));
        k = run_end + 1;
    }
    ops
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_texts_have_no_diff() {
        assert_eq!(unified("a\nb\n", "a\nb\n", "old", "new"), "");
    }

    #[test]
    fn one_changed_line_in_the_middle() {
        let old = "1\n2\n3\n4\n5\n6\n7\n8\n9\n";
        let new = "1\n2\n3\n4\nfive\n6\n7\n8\n9\n";
        assert_eq!(
            unified(old, new, "old", "new"),
            "--- old\n+++ new\n@@ -2,7 +2,7 @@\n 2\n 3\n 4\n-5\n+five\n 6\n 7\n 8\n"
        );
    }

    #[test]
    fn distant_changes_make_two_hunks_and_insertions_count() {
        let old: String = (1..=20).map(|i| format!("{i}\n")).collect();
        let new = old.replacen("2\n", "2\nnew\n", 1).replacen("19\n", "", 1);
        let d = unified(&old, &new, "o", "n");
        assert_eq!(d.matches("@@ -").count(), 2, "{d}");
        assert!(d.contains("@@ -1,5 +1,6 @@\n 1\n 2\n+new\n 3\n"), "{d}");
        assert!(d.contains("-19\n"), "{d}");
    }

    #[test]
    fn line_ending_only_difference_is_named() {
        assert!(unified("a\n", "a", "o", "n").contains("line endings or the final newline"));
    }
}
