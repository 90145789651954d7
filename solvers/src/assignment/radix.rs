//! A radix heap: a monotone priority queue for integer keys (every key pushed is at least the last one
//! popped), as in Dijkstra's algorithm. Bucket `i > 0` holds keys whose highest bit differing from the
//! last popped key is bit `i − 1`; a pop refills bucket 0 from the first non-empty bucket. Pushes are O(1)
//! and each key moves down at most 64 buckets, so pops are amortised O(log C) for keys spanning C.

pub(super) struct RadixHeap {
    last: u64,
    len: usize,
    buckets: Vec<Vec<(u64, u32)>>,
}

impl RadixHeap {
    pub fn new() -> Self {
        Self { last: 0, len: 0, buckets: vec![Vec::new(); 65] }
    }

    fn bucket(&self, key: u64) -> usize {
        (64 - (key ^ self.last).leading_zeros()) as usize
    }

    pub fn push(&mut self, key: u64, item: u32) {
        debug_assert!(key >= self.last, "radix heap key {key} below {}", self.last);
        let b = self.bucket(key);
        self.buckets[b].push((key, item));
        self.len += 1;
    }

    pub fn pop(&mut self) -> Option<(u64, u32)> {
        if self.len == 0 {
            return None;
        }
        if self.buckets[0].is_empty() {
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
        self.buckets[0].pop()
    }

    pub fn clear(&mut self) {
        if self.len > 0 {
            self.buckets.iter_mut().for_each(Vec::clear);
        }
        self.last = 0;
        self.len = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::RadixHeap;
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    /// Same pop order (by key) as a binary heap under monotone pushes, across clears, with wide keys.
    #[test]
    fn agrees_with_binary_heap() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut radix = RadixHeap::new();
        for round in 0..50 {
            let mut reference = BinaryHeap::new();
            let mut floor = 0u64;
            for step in 0..2000u32 {
                if next() % 3 == 0 {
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
}
