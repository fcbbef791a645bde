//! Merge-and-split's split candidates, written out for the tests that check it from scratch.

use covey::game::GameSettings;

/// The subsets `T` of `removable` (a coalition's non-fixed followers, ascending) that
/// merge-and-split tries to split off a coalition of `size` members: every non-empty subset
/// below `split_exhaustive_below` members, else those of at most `split_max` (1 or 2) followers,
/// in the order it tries them.
pub fn split_candidates(removable: &[usize], size: usize, g: &GameSettings) -> Vec<Vec<usize>> {
    let mut drops: Vec<Vec<usize>> = Vec::new();
    if size < g.split_exhaustive_below {
        for mask in 1u64..(1u64 << removable.len()) {
            drops.push(
                (0..removable.len())
                    .filter(|b| mask >> b & 1 == 1)
                    .map(|b| removable[b])
                    .collect(),
            );
        }
    } else {
        for (a, &x) in removable.iter().enumerate() {
            drops.push(vec![x]);
            if g.split_max >= 2 {
                drops.extend(removable[a + 1..].iter().map(|&y| vec![x, y]));
            }
        }
    }
    drops
}
