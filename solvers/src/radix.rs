//! A radix heap: a monotone priority queue for integer keys (every key pushed is at least the last one
//! popped), as in Dijkstra's algorithm. Bucket `i > 0` holds keys whose highest bit differing from the
//! last popped key is bit `i − 1`; a pop refills bucket 0 from the first non-empty bucket. Pushes are O(1)
//! and each key moves down at most 64 buckets, so pops are amortised O(log C) for keys spanning C.
//!
//! Equal keys come out last in, first out ([`RadixHeap::new`], the assignment searches) or first in, first
//! out ([`RadixHeap::first_in_first_out`], the matching solver's events: its trees then grow breadth-first).

pub(crate) struct RadixHeap<T> {
    last: u64,
    len: usize,
    buckets: Vec<Vec<(u64, T)>>,
    /// First in, first out among equal keys: entries of bucket 0 before `head` are taken out already.
    fifo: bool,
    head: usize,
}

impl<T: Copy> RadixHeap<T> {
    /// An empty heap; equal keys come out last in, first out.
    pub fn new() -> Self {
        Self { last: 0, len: 0, buckets: std::iter::repeat_with(Vec::new).take(65).collect(), fifo: false, head: 0 }
    }

    /// An empty heap; equal keys come out in the order they went in.
    pub fn first_in_first_out() -> Self {
        Self { fifo: true, ..Self::new() }
    }

    fn bucket(&self, key: u64) -> usize {
        (64 - (key ^ self.last).leading_zeros()) as usize
    }

    pub fn push(&mut self, key: u64, item: T) {
        debug_assert!(key >= self.last, "radix heap key {key} below {}", self.last);
        let b = self.bucket(key);
        self.buckets[b].push((key, item));
        self.len += 1;
    }

    pub fn pop(&mut self) -> Option<(u64, T)> {
        if self.len == 0 {
            return None;
        }
        if self.head == self.buckets[0].len() {
            self.buckets[0].clear();
            self.head = 0;
            let i = self.buckets.iter().position(|b| !b.is_empty()).expect("len > 0");
            let mut moved = std::mem::take(&mut self.buckets[i]);
            self.last = moved.iter().map(|e| e.0).min().expect("non-empty");
            for &(key, item) in &moved {
                let b = self.bucket(key);
                self.buckets[b].push((key, item));
            }
            moved.clear();
            self.buckets[i] = moved;
        }
        self.len -= 1;
        if self.fifo {
            self.head += 1;
            Some(self.buckets[0][self.head - 1])
        } else {
            self.buckets[0].pop()
        }
    }

    pub fn clear(&mut self) {
        if self.len > 0 {
            self.buckets.iter_mut().for_each(Vec::clear);
        }
        // Taken-out entries may remain before `head`.
        self.buckets[0].clear();
        self.last = 0;
        self.len = 0;
        self.head = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::RadixHeap;
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    /// Same pop order (by key) as a binary heap under monotone pushes, across clears, with wide keys.
    #[test]
    fn agrees_with_binary_heap() {
        let mut next = xorshift(0x9e37_79b9_7f4a_7c15);
        let mut radix = RadixHeap::new();
        for round in 0..50 {
            let mut reference = BinaryHeap::new();
            let mut floor = 0u64;
            for step in 0..2000u32 {
                if next().is_multiple_of(3) {
                    let got = radix.pop().map(|e| e.0);
                    assert_eq!(got, reference.pop().map(|Reverse(k)| k), "round {round} step {step}");
                    floor = got.unwrap_or(floor);
                } else {
                    let spread = 1u64 << (next() % if round % 2 == 0 { 8 } else { 60 });
                    let key = floor + next() % spread;
                    radix.push(key, step);
                    reference.push(Reverse(key));
                }
            }
            radix.clear();
        }
    }

    /// Equal keys in push order, under monotone pushes interleaved with pops and narrow or wide keys, across
    /// clears of a heap not taken out to the end.
    #[test]
    fn first_in_first_out_among_equal_keys() {
        let mut next = xorshift(0x2545_f491_4f6c_dd1d);
        let mut radix = RadixHeap::first_in_first_out();
        for spread in [1u64, 3, 1000, 1 << 40] {
            radix.clear();
            // (key, push number): the expected order sorts by both.
            let mut reference = BinaryHeap::new();
            let mut floor = 0u64;
            for step in 0..4000u32 {
                if next().is_multiple_of(3) {
                    let got = radix.pop();
                    assert_eq!(got, reference.pop().map(|Reverse(e)| e), "spread {spread} step {step}");
                    floor = got.map_or(floor, |e| e.0);
                } else {
                    let key = floor + next() % spread;
                    radix.push(key, step);
                    reference.push(Reverse((key, step)));
                }
            }
        }
    }
}
