//! Row-major multi-indices over a shape (the last axis varies fastest): the one decoding of
//! flat grid positions, used by mode tracking, the sweep grid and the workstation's cursor.

/// The flat position of `index` in `shape`, row-major. `index` must lie inside `shape`.
#[must_use]
pub fn flat_index(index: &[usize], shape: &[usize]) -> usize {
    index.iter().zip(shape).fold(0, |acc, (&i, &n)| acc * n + i)
}

/// The multi-index of flat position `flat` in `shape`, row-major (the inverse of
/// [`flat_index`] for `flat` below the product of `shape`). An axis of length 0 counts as 1.
#[must_use]
pub fn multi_index(mut flat: usize, shape: &[usize]) -> Vec<usize> {
    let mut index = vec![0; shape.len()];
    for (slot, &n) in index.iter_mut().zip(shape).rev() {
        let n = n.max(1);
        *slot = flat % n;
        flat /= n;
    }
    index
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_and_multi_indices_are_inverse_row_major() {
        let shape = [3, 1, 4, 2];
        let mut expected = 0;
        for a in 0..3 {
            for d in 0..4 {
                for e in 0..2 {
                    let index = [a, 0, d, e];
                    assert_eq!(flat_index(&index, &shape), expected);
                    assert_eq!(multi_index(expected, &shape), index);
                    expected += 1;
                }
            }
        }
        assert_eq!(multi_index(5, &[]), Vec::<usize>::new());
    }
}
