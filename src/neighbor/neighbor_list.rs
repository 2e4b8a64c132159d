//! Compact (compressed-row) neighbour lists.

/// Neighbours of every particle in compressed-row form.
///
/// Row `i` is `indices[offsets[i]..offsets[i + 1]]`, sorted ascending. Each unordered
/// pair appears twice (once in each row), so a symmetric formulation can visit it once
/// by taking only `j > i`. Indices are `u32`: 4 bytes a neighbour, enough for four
/// billion particles.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct NeighborList {
    offsets: Vec<usize>,
    indices: Vec<u32>,
}

impl NeighborList {
    /// An empty list (no particles).
    pub fn new() -> Self {
        Self {
            offsets: vec![0],
            indices: Vec::new(),
        }
    }

    /// Number of rows (particles).
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// `true` when the list has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The neighbours of particle `i`, ascending.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    #[inline(always)]
    pub fn neighbors(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Total number of entries (each unordered pair counts twice).
    pub fn entry_count(&self) -> usize {
        self.indices.len()
    }

    /// Number of unordered pairs.
    pub fn pair_count(&self) -> usize {
        self.indices.len() / 2
    }

    /// Row offsets (`len() + 1` entries).
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// All neighbour indices, row after row.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// Empties the list, keeping its memory, ready to be filled row by row with
    /// [`push_neighbor`](Self::push_neighbor) and [`end_row`](Self::end_row).
    pub fn clear(&mut self) {
        self.offsets.clear();
        self.offsets.push(0);
        self.indices.clear();
    }

    /// Appends `j` to the row being filled. Callers keep each row ascending.
    #[inline(always)]
    pub fn push_neighbor(&mut self, j: u32) {
        self.indices.push(j);
    }

    /// Closes the row being filled.
    #[inline(always)]
    pub fn end_row(&mut self) {
        self.offsets.push(self.indices.len());
    }

    /// Sorts every row ascending (for searches that find neighbours out of order).
    pub fn sort_rows(&mut self) {
        for i in 0..self.len() {
            let (start, end) = (self.offsets[i], self.offsets[i + 1]);
            self.indices[start..end].sort_unstable();
        }
    }
}
