//! The recorded time series of a run ([`Trace`]) and its column layout ([`Layout`]).
//!
//! Rows are recorded every `record_every` samples (10 ms by default) into one flat
//! buffer preallocated to the rows recorded (never to the horizon;
//! [`crate::budget::trace_rows`]), so recording allocates nothing during a run. Columns: time,
//! the metrics of [`crate::metrics`], the leader path, then per agent position, velocity,
//! path estimate and pseudo position (when the law has them), and held input.

/// Axis names used in column headers: `x, y, z` for n ≤ 3, else `a1, a2, …`.
pub fn axis_name(n: usize, a: usize) -> String {
    if n <= 3 {
        ["x", "y", "z"][a].to_string()
    } else {
        format!("a{}", a + 1)
    }
}

/// Where each quantity sits in a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Position dimension n.
    pub n: usize,
    /// Number of agents N.
    pub agents: usize,
    /// Whether path estimates and pseudo positions are recorded.
    pub estimates: bool,
}

impl Layout {
    /// Column of the time.
    pub const TIME: usize = 0;
    /// Column of the observer error `max_i |r_i − r_0|` (NaN without estimates).
    pub const OBSERVER_ERROR: usize = 1;
    /// Column of the spread of `ζ_i − p_i` (NaN without estimates).
    pub const ZETA_SPREAD: usize = 2;
    /// Column of the spread of `e_i`.
    pub const ERROR_SPREAD: usize = 3;
    /// Column of the formation error.
    pub const FORMATION_ERROR: usize = 4;
    /// Column of the absolute tracking error `max_i |e_i|` (→ |c| for the proposed
    /// scheme, → 0 for the comparison law).
    pub const TRACKING_ERROR: usize = 5;
    const FIXED: usize = 6;

    /// Column of axis `a` of the common offset `c = mean(ζ_i − p_i)`.
    pub fn common_offset(&self, a: usize) -> usize {
        Self::FIXED + a
    }

    /// Column of axis `a` of the common tracking error `e_c = mean(e_i)`.
    pub fn common_error(&self, a: usize) -> usize {
        Self::FIXED + self.n + a
    }

    /// Column of axis `a` of the leader path `r_0`.
    pub fn path(&self, a: usize) -> usize {
        Self::FIXED + 2 * self.n + a
    }

    fn agent_base(&self, i: usize) -> usize {
        Self::FIXED + 3 * self.n + i * self.per_agent()
    }

    fn per_agent(&self) -> usize {
        if self.estimates {
            5 * self.n
        } else {
            3 * self.n
        }
    }

    /// Column of `p_i` (agent i 0-based), axis a.
    pub fn position(&self, i: usize, a: usize) -> usize {
        self.agent_base(i) + a
    }

    /// Column of `v_i`, axis a.
    pub fn velocity(&self, i: usize, a: usize) -> usize {
        self.agent_base(i) + self.n + a
    }

    /// Column of the held input `u_i`, axis a.
    pub fn control(&self, i: usize, a: usize) -> usize {
        self.agent_base(i) + 2 * self.n + a
    }

    /// Column of `r_i`, axis a (`None` without estimates).
    pub fn path_estimate(&self, i: usize, a: usize) -> Option<usize> {
        self.estimates.then(|| self.agent_base(i) + 3 * self.n + a)
    }

    /// Column of `ζ_i`, axis a (`None` without estimates).
    pub fn pseudo_position(&self, i: usize, a: usize) -> Option<usize> {
        self.estimates.then(|| self.agent_base(i) + 4 * self.n + a)
    }

    /// Number of columns.
    pub fn width(&self) -> usize {
        Self::FIXED + 3 * self.n + self.agents * self.per_agent()
    }

    /// The column headers.
    pub fn headers(&self) -> Vec<String> {
        let n = self.n;
        let mut h = vec![
            "t".to_string(),
            "observer_error".into(),
            "zeta_spread".into(),
            "error_spread".into(),
            "formation_error".into(),
            "tracking_error".into(),
        ];
        for prefix in ["c", "e_c", "r0"] {
            h.extend((0..n).map(|a| format!("{prefix}_{}", axis_name(n, a))));
        }
        for i in 1..=self.agents {
            let mut group =
                |name: &str| h.extend((0..n).map(|a| format!("{name}{i}_{}", axis_name(n, a))));
            group("p");
            group("v");
            group("u");
            if self.estimates {
                group("r");
                group("zeta");
            }
        }
        h
    }
}

/// A recorded run: rows of [`Layout::width`] numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    layout: Layout,
    data: Vec<f64>,
}

impl Trace {
    /// An empty trace with room for `rows` rows (no reallocation up to that).
    pub fn with_capacity(layout: Layout, rows: usize) -> Self {
        Self {
            layout,
            data: Vec::with_capacity(rows * layout.width()),
        }
    }

    /// Bytes reserved for rows (what the run's budget estimates).
    pub fn capacity_bytes(&self) -> usize {
        self.data.capacity() * std::mem::size_of::<f64>()
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.len() / self.layout.width().max(1)
    }

    /// Row `r`.
    pub fn row(&self, r: usize) -> &[f64] {
        let w = self.layout.width();
        &self.data[r * w..(r + 1) * w]
    }

    /// Appends a zeroed row and returns it for filling (no reallocation within the
    /// capacity given at construction).
    pub fn push_row(&mut self) -> &mut [f64] {
        let w = self.layout.width();
        let start = self.data.len();
        self.data.resize(start + w, 0.0);
        &mut self.data[start..]
    }

    /// The values of column `c`, row by row.
    pub fn column(&self, c: usize) -> impl Iterator<Item = f64> + '_ {
        let w = self.layout.width();
        self.data.iter().skip(c).step_by(w.max(1)).copied()
    }

    /// The values of column `c` as a vector.
    pub fn column_vec(&self, c: usize) -> Vec<f64> {
        self.column(c).collect()
    }

    /// The recorded times.
    pub fn times(&self) -> Vec<f64> {
        self.column_vec(Layout::TIME)
    }

    /// The last row, if any.
    pub fn last(&self) -> Option<&[f64]> {
        self.rows().checked_sub(1).map(|r| self.row(r))
    }
}
